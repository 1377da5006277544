#pragma once
/**
 * @file
 * Admissibility report of a set of constants C1..C4 of eq. 3.27: what the
 * law does, from the isotropic state, in the three element tests a user
 * calibrates from, before the constants are used in a boundary-value problem.
 *
 * Paths (compression negative, axial 1, lateral 2, out of plane 3), each
 * driven by the axial strain at constant lateral stress:
 *  - triaxial compression: eps1_rate < 0, sigma2 = sigma3 constant;
 *  - triaxial extension:   eps1_rate > 0, sigma2 = sigma3 constant;
 *  - plane-strain biaxial: eps1_rate < 0, eps3 = 0, sigma2 constant,
 *    sigma3 free.
 *
 * The law is homogeneous of degree one in T, so the stress ratios along a
 * path do not depend on the lateral stress; the paths are integrated with
 * classical RK4 in the axial strain, the lateral strain rate found at every
 * stage from the constant-lateral-stress condition. A state counts as
 * stationary when the stress rate vanishes: detected along the path and
 * refined by Newton's method on the stationary conditions themselves.
 *
 * Plain C++ (no deal.II), part of cosserat_material_core.
 */

#include "material/calibration.h"

#include <array>
#include <string>

namespace cosserat::material
{
/// The element tests of the report.
enum class LoadingPath
{
  triaxial_compression,
  triaxial_extension,
  plane_strain_biaxial
};

/// Human-readable name of a path, e.g. "plane-strain biaxial".
std::string path_name(LoadingPath path);

/// Integration limits of the report.
struct AdmissibilityOptions
{
  /// Largest axial strain magnitude integrated before giving up [-].
  double maximum_axial_strain = 0.5;
  /// RK4 step in the axial strain [-].
  double step = 2e-4;
  /// A stress ratio beyond this counts as unbounded [-].
  double maximum_stress_ratio = 1e6;
};

/// What eq. 3.27 does along one path from the isotropic state.
struct PathResponse
{
  LoadingPath path = LoadingPath::triaxial_compression;
  /// Initial slope sigma1_rate/eps1_rate over |sigma_c| [-].
  double initial_stiffness_ratio = 0;
  /// Initial lateral ratio -eps2_rate/eps1_rate (in plane for the biaxial) [-].
  double initial_poisson_ratio = 0;
  /// Whether a stationary state was reached within the strain limit.
  bool stationary = false;
  /// The strain limit used [-].
  double maximum_axial_strain = 0;
  /// Axial strain magnitude where the state became stationary, or where the
  /// integration stopped [-].
  double axial_strain = 0;
  /// sigma_axial/sigma_lateral at the stationary state (or at the stop) [-].
  double axial_over_lateral = 0;
  /// sigma33/sigma22 at the stationary state (1 for the triaxial paths) [-].
  double out_of_plane_over_lateral = 1;
  /// Largest over smallest principal stress magnitude [-].
  double stress_ratio = 0;
  /// Mobilised friction angle asin((R - 1)/(R + 1)) of stress_ratio [deg].
  double friction_angle = 0;
  /// eps_v_rate/|eps1_rate| at the stationary state, dilation positive [-].
  double dilatancy_rate = 0;
  /// Dilatancy angle: tan psi = eps_v_rate/|eps1_rate| for the triaxial
  /// paths (eq. 3.37), sin psi = eps_v_rate/|eps1_rate - eps2_rate| in plane
  /// strain [deg].
  double dilatancy_angle = 0;
  /// Why no stationary state was found (empty when one was).
  std::string stop_reason;
};

/**
 * Integrate @p path from the isotropic state with the constants @p c.
 * Never throws for finite constants: a path that cannot be followed
 * (unbounded ratio, tensile stress, no lateral strain rate satisfying the
 * condition) ends with stationary = false and a stop_reason.
 */
PathResponse integrate_path(const HypoplasticConstants& c, LoadingPath path,
                            const AdmissibilityOptions& options = {});

/// The three paths of the report.
struct AdmissibilityReport
{
  HypoplasticConstants constants;
  std::array<PathResponse, 3> paths; ///< in the order of LoadingPath
};

/// Integrate all three paths.
AdmissibilityReport check_admissibility(const HypoplasticConstants& c,
                                        const AdmissibilityOptions& options = {});

/// The element test a set of constants was calibrated for.
enum class CalibrationTest
{
  none,     ///< constants given directly
  triaxial, ///< eq. 3.43
  biaxial   ///< calibrate_biaxial()
};

/// Mobilised plane-strain friction angle may differ from the calibrated
/// one by this much before admissibility_summary() warns [deg].
inline constexpr double friction_angle_margin = 5.0;

/// Multi-line report, one block per path, for the command-line tools.
std::string format_admissibility_report(const AdmissibilityReport& report);

/**
 * One-line summary of the admissibility report of @p constants, e.g. for a
 * program's start-up, and a warning flag. @p warning is set when the
 * plane-strain biaxial path (the one of plane-strain boundary-value
 * problems) has no stationary state, or, for calibrated constants
 * (@p calibrated_test != none), when its mobilised friction angle differs
 * from @p calibrated_friction_angle [deg] by more than
 * friction_angle_margin. The line then ends with the reason.
 */
std::string admissibility_summary(const HypoplasticConstants& constants, bool& warning,
                                  CalibrationTest calibrated_test = CalibrationTest::none,
                                  double calibrated_friction_angle = 0.0);

} // namespace cosserat::material
