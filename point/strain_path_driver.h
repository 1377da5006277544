#pragma once
/**
 * @file
 * Element-test driver: one material point driven along a loading programme
 * with mixed strain/stress control.
 *
 * Control components (conjugate pairs, their products sum to the stress
 * power T:dE + m.dk):
 *
 *   index  strain            conjugate stress
 *   0      eps11             sig11 = T11
 *   1      eps22             sig22 = T22
 *   2      eps33             sig33 = T33
 *   3      gamma12 = E12+E21 tau12  = (T12+T21)/2
 *   4      rot12   = E12-E21 skew12 = (T12-T21)/2
 *   5      kappa1  = k1      m31    = M31
 *   6      kappa2  = k2      m32    = M32
 *
 * rot12 is the rotation of the Cosserat rotation relative to the continuum
 * (times -2); holding skew12 = 0 leaves the Cosserat rotation free, as in a
 * homogeneous test with zero body couple.
 */

#include "material/material_point.h"

#include <array>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cosserat::point
{
using material::n_generalized;

/// Number of control components.
inline constexpr unsigned int n_controls = n_generalized;

/// Names of the strain-like control components, e.g. "eps11".
const std::array<std::string, n_controls>& strain_control_names();
/// Names of the stress-like control components, e.g. "sig22".
const std::array<std::string, n_controls>& stress_control_names();

/// Control strains from a generalized strain (E, k).
std::array<double, n_controls> to_control_strain(const material::StrainIncrement& e);
/// Generalized strain from control strains.
material::StrainIncrement from_control_strain(const std::array<double, n_controls>& x);
/// Control stresses of a state.
std::array<double, n_controls> to_control_stress(const material::State& s);

/// One stage of a loading programme. Each component is either strain or
/// stress controlled; targets are absolute values at the end of the stage,
/// reached linearly over its increments.
struct Stage
{
  std::array<bool, n_controls> stress_controlled{};
  std::array<double, n_controls> target{};
  unsigned int n_increments = 100;
  std::string label;
};

/// A complete loading programme.
struct LoadingProgramme
{
  material::State initial_state;
  std::vector<Stage> stages;
};

/// Response at the end of one increment.
struct ResponseRow
{
  unsigned int step = 0;
  unsigned int stage = 0;
  /// Total control strains (index order above).
  std::array<double, n_controls> strain{};
  material::State state;
  unsigned int substeps = 0;
  unsigned int iterations = 0;
};

/// Derived quantities of a response row, in the project's conventions
/// (compression negative, strains as fractions, stresses in kPa).
struct DerivedQuantities
{
  double eps_axial;    ///< eps11
  double eps_vol;      ///< eps11 + eps22 + eps33
  double sigma_1;      ///< most compressive principal stress of sym(T)
  double sigma_3;      ///< least compressive principal stress of sym(T)
  double p;            ///< trT/3 (negative in compression)
  double q;            ///< sqrt(3/2) |dev sym T|
  double stress_ratio; ///< sigma_1/sigma_3
};
DerivedQuantities derived_quantities(const ResponseRow& row);

/// Thrown when a programme cannot be followed (the material point fails
/// even after cutting the increment, or mixed control does not converge).
struct StrainPathError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// Called after each increment with (increments done, increments in total).
using ProgressCallback = std::function<void(unsigned int, unsigned int)>;

/**
 * Drive @p law along @p programme. Stress-controlled components are found
 * by Newton iteration with the law's consistent tangent; an increment the
 * law refuses is cut into smaller pieces (up to a limit) before giving up
 * with an StrainPathError. The first row is the initial state.
 */
std::vector<ResponseRow> run_strain_path(const material::MaterialLaw& law,
                                         const LoadingProgramme& programme,
                                         const ProgressCallback& progress = {});

/// A run that may end early, with the rows done until then.
struct StrainPathResult
{
  std::vector<ResponseRow> rows; ///< the initial state and every converged increment
  /// Why the run ended before the end of the programme ("" if it did not):
  /// the law gave up (the message of StrainPathError), or @p stop said so.
  std::string stop_reason;
  bool interrupted = false; ///< ended because @p stop returned true
};

/// As run_strain_path(), but keeps the rows when the law gives up, and asks
/// @p stop after every increment whether to end there (e.g. on SIGINT).
StrainPathResult follow_strain_path(const material::MaterialLaw& law,
                                    const LoadingProgramme& programme,
                                    const ProgressCallback& progress,
                                    const std::function<bool()>& stop);

/// Kinds of standard element tests.
enum class TestType
{
  triaxial_compression,
  triaxial_extension,
  biaxial,     ///< plane strain (eps33 = 0), constant sig22
  oedometric,  ///< eps22 = eps33 = 0
  isotropic,   ///< sig11 = sig22 = sig33 ramped to the targets
  simple_shear ///< gamma12 controlled, eps11 = eps33 = 0, constant sig22, skew12 = 0
};

/**
 * Standard programme: initial isotropic stress @p confining_stress (< 0),
 * then one stage per entry of @p targets (axial strains eps11 for the
 * axial tests, shear strains gamma12 for simple shear, isotropic stresses
 * for the isotropic test), each split into increments of at most
 * @p max_increment (strain) or into @p max_increment * |sigma_c| kPa steps
 * (isotropic stress). Consecutive targets give loading-unloading.
 */
LoadingProgramme standard_programme(TestType type, double confining_stress,
                                    double initial_void_ratio,
                                    const std::vector<double>& targets,
                                    double max_increment);

} // namespace cosserat::point
