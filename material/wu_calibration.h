#pragma once
/**
 * @file
 * Calibration of the constants C1..C4 of the Wu law, eq. 3.24 / 4.38, from
 * the four quantities of a triaxial compression test at constant cell
 * pressure (the quantities of eq. 3.43, TriaxialQuantities).
 *
 * The four conditions come from eq. 3.24 itself, as those of calibrate()
 * come from eq. 3.27 (compression negative, sigma_c < 0, eps1_rate < 0,
 * nu = -eps3_rate/eps1_rate):
 *  - start, isotropic stress sigma_c: sigma1_rate/eps1_rate = E_i and
 *    sigma3_rate = 0 with eps3_rate = -nu_i eps1_rate;
 *  - failure, sigma1/sigma3 = R_f = (1+sin phi)/(1-sin phi) (eq. 3.38): zero
 *    stress rate with eps3_rate = -nu_f eps1_rate, nu_f = (1+tan psi)/2
 *    (eq. 3.37).
 * At the isotropic start T* = 0, so C4 enters only the failure conditions;
 * the system is solved in closed form (docs/theory.md, law (d)).
 */

#include "material/calibration.h"
#include "material/wu_law.h"

namespace cosserat::material
{
/// Solve the four conditions for C1..C4 of eq. 3.24. Throws
/// std::invalid_argument naming the quantity and its admissible range if
/// @p q is not admissible (check_triaxial_quantities()), or saying that the
/// conditions are singular for @p q.
WuConstants calibrate_wu(const TriaxialQuantities& q);

/// Where the drained triaxial compression path (sigma2 = sigma3 held,
/// eps1_rate < 0) from the isotropic state becomes stationary under eq. 3.24.
struct WuTriaxialLimit
{
  /// Whether a stationary state was found below the largest ratio searched.
  bool found = false;
  /// sigma1/sigma3 there [-].
  double stress_ratio = 0;
  /// nu = -eps3_rate/eps1_rate there [-].
  double lateral_ratio = 0;
  /// Dilatancy angle there, tan psi = eps_v_rate/|eps1_rate| [degrees].
  double dilatancy_angle = 0;
};

/**
 * The first stationary state of the triaxial path, from the rate law alone:
 * for growing R = sigma1/sigma3 the lateral strain rate is solved from
 * sigma3_rate = 0 (continued from the isotropic start), and the first R at
 * which sigma1_rate stops growing in compression is bisected. The four
 * calibration conditions make the calibrated failure state stationary, but
 * for some quantities (e.g. nu_i = 0.2, phi = 35 deg) the path meets an
 * earlier stationary state and never reaches it (docs/theory.md, law (d)).
 * found = false if no state is met up to @p max_ratio or the lateral rate
 * cannot be followed.
 */
WuTriaxialLimit wu_triaxial_limit(const WuConstants& c, double max_ratio = 50.0);

/// Determinant of the 2x2 system for (C2, C3) that the four conditions
/// reduce to, divided by its scale (zero: the conditions are singular).
/// Exposed for the tests.
double wu_calibration_determinant(const TriaxialQuantities& q);

} // namespace cosserat::material
