#pragma once
/**
 * @file
 * Calibration of the hypoplastic constants C1..C4 of eq. 3.27 from a
 * triaxial compression test at constant cell pressure (seed §3.3, eq. 3.43).
 *
 * The four conditions are derived from eq. 3.27 itself with compression
 * negative (sigma_c < 0) and nu = -eps3_rate/eps1_rate:
 *  - start, isotropic stress sigma_c: sigma1_rate / eps1_rate = E_i and
 *    sigma3_rate = 0 with eps3_rate = -nu_i eps1_rate;
 *  - failure, sigma1/sigma3 = R_f = (1+sin phi)/(1-sin phi): zero stress
 *    rate with eps3_rate = -nu_f eps1_rate, nu_f = (1+tan psi)/2.
 * See docs/theory.md for the resulting 4x4 system.
 */

#include <array>
#include <string>

namespace cosserat::material
{
/// What a triaxial compression test gives.
struct TriaxialQuantities
{
  /// Initial Young's modulus over the (absolute) cell pressure, E_i/|sigma_c| [-].
  double stiffness_ratio = 200.0;
  /// Peak friction angle phi [degrees], in (0, 90).
  double friction_angle = 35.0;
  /// Dilatancy angle psi at failure [degrees], in (-90, 90).
  double dilatancy_angle = 10.0;
  /// Initial Poisson ratio nu_i [-], in [0, 0.5).
  double poisson_ratio = 0.2;
};

/// The four dimensionless constants of eq. 3.27 (and 4.28-4.31).
struct HypoplasticConstants
{
  double C1 = 0, C2 = 0, C3 = 0, C4 = 0;
};

/// Returns an empty string when @p q is admissible, otherwise a message
/// naming the offending quantity and the admissible range.
std::string check_triaxial_quantities(const TriaxialQuantities& q);

/// Solve the four calibration conditions. Throws std::invalid_argument with
/// a message naming the quantity if @p q is not admissible.
HypoplasticConstants calibrate(const TriaxialQuantities& q);

/// Residuals of the four conditions (E_i/sigma_c condition, lateral start
/// condition, axial and lateral failure conditions), evaluated by inserting
/// the test's states into the rate law 3.27 (not the matrix of calibrate()),
/// each scaled by the stiffness ratio. Used by the tests.
std::array<double, 4> calibration_residuals(const TriaxialQuantities& q,
                                            const HypoplasticConstants& c);

/// Stress ratio at failure R_f = (1 + sin phi)/(1 - sin phi).
double failure_stress_ratio(double friction_angle_degrees);

} // namespace cosserat::material
