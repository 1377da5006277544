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
 *
 * It also calibrates from a plane-strain biaxial test at constant lateral
 * stress (axial 1, in-plane lateral 2, out-of-plane 3 with eps3 = 0), where
 * the out-of-plane stress at failure is a fifth unknown found together with
 * C1..C4 (calibrate_biaxial()).
 */

#include <array>
#include <string>
#include <vector>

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

/// What a plane-strain biaxial test at constant lateral stress gives
/// (axial 1, in-plane lateral 2, out of plane 3 with eps3 = 0).
struct BiaxialQuantities
{
  /// Initial slope of the sigma1-eps1 curve over the (absolute) lateral
  /// stress, E_i/|sigma_c| [-].
  double stiffness_ratio = 200.0;
  /// Peak friction angle phi from sigma1/sigma2 at failure [degrees], in (0, 90).
  double friction_angle = 35.0;
  /// Plane-strain dilatancy angle at failure, sin psi = eps_v_rate/|eps1_rate -
  /// eps2_rate| [degrees], in (-90, 90).
  double dilatancy_angle = 10.0;
  /// Initial in-plane Poisson ratio nu_i = -eps2_rate/eps1_rate [-], in [0, 1).
  double poisson_ratio = 0.2;
};

/// One solution of the biaxial conditions.
struct BiaxialSolution
{
  HypoplasticConstants constants;
  /// Out-of-plane over lateral stress at failure, sigma33/sigma2 [-].
  double out_of_plane_ratio = 0;
  /// C1 < 0 (positive stiffness) and a compressive out-of-plane stress.
  bool physical = false;
  /// The plane-strain path from the isotropic state becomes stationary at
  /// this failure state (checked by integrating eq. 3.27).
  bool reaches_failure = false;
  /// Why the solution is not admissible (empty when it is).
  std::string problem;
};

/// All solutions of the biaxial conditions, and the admissible ones.
struct BiaxialCalibration
{
  std::vector<BiaxialSolution> solutions;
  /// Indices into solutions of those that are physical and reach failure.
  std::vector<std::size_t> admissible;
};

/// Returns an empty string when @p q is admissible, otherwise a message
/// naming the offending quantity and the admissible range.
std::string check_biaxial_quantities(const BiaxialQuantities& q);

/// In-plane lateral strain rate ratio at failure from the plane-strain
/// dilatancy angle: nu_f = -eps2_rate/eps1_rate = (1 + sin psi)/(1 - sin psi).
double plane_strain_failure_poisson_ratio(double dilatancy_angle_degrees);

/**
 * Solve the five biaxial conditions (start: axial slope and constant
 * lateral stress; failure: stationary sigma1, sigma2 and sigma33) for
 * C1..C4 and sigma33/sigma2 at failure. The four homogeneous conditions
 * are singular only for particular sigma33/sigma2: every root in
 * (0, 50 R_f] is returned, with its admissibility. Throws
 * std::invalid_argument naming the quantity if @p q is not admissible.
 */
BiaxialCalibration calibrate_biaxial(const BiaxialQuantities& q);

/// The unique admissible solution of calibrate_biaxial(); throws
/// std::invalid_argument saying that there is none, or several (listing them).
BiaxialSolution calibrate_biaxial_unique(const BiaxialQuantities& q);

/// Residuals of the five biaxial conditions (axial start slope, lateral
/// start, failure sigma1, sigma2, sigma33), by inserting the test's states
/// into eq. 3.27, scaled by the stiffness ratio. Used by the tests.
std::array<double, 5> biaxial_calibration_residuals(const BiaxialQuantities& q,
                                                    const HypoplasticConstants& c,
                                                    double out_of_plane_ratio);

/// Rate of eq. 3.27 for principal (diagonal) T and D, 3D; compression
/// negative. Exposed for the admissibility report and the tests.
std::array<double, 3> principal_rate(const HypoplasticConstants& c,
                                     const std::array<double, 3>& T,
                                     const std::array<double, 3>& D);

} // namespace cosserat::material
