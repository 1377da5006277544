#pragma once
/**
 * @file
 * Parameter file of `cosserat-dem FILE.prm` (deal.II ParameterHandler).
 *
 *   set Dimension = 2
 *   set Test      = biaxial        # biaxial | biaxial stress boundary | simple shear |
 * free motion set Threads   = 2 subsection Contact ... end     # contact law, SI units
 *   subsection Sample ... end      # radius expansion or a particle CSV
 *   subsection Loading ... end     # confining stress [kPa], rates, servo
 *   subsection Free motion ... end # end time, gravity, optional box
 *   subsection Output ... end      # directory, intervals, plots, averaging
 *   subsection Calibration ... end # the DEM -> continuum link
 *
 * Every entry has a pattern, a unit and a help text; see docs/dem.md.
 */

#include "common/input_error.h"
#include "dem/engine/experiments.h"
#include "dem/engine/particle_io.h"

#include <deal.II/base/parameter_handler.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace cosserat::dem
{
/// Bad input (exit 2): the message names the entry and the file.
using cosserat::InputError;

/// Which test a run performs.
enum class TestKind
{
  biaxial,
  biaxial_stress_boundary,
  simple_shear,
  free_motion,
  periodic_shear
};

/// A planar wall of a free-motion run.
struct PlanarWallInput
{
  std::array<double, 3> point{}; ///< a point of the plane [m]
  std::array<double, 3>
      normal{}; ///< normal towards the particles (normalised by the engine)
  std::array<double, 3> velocity{}; ///< constant velocity [m/s]
};

/// Controls of the free-motion run (particles from a CSV file).
struct FreeMotionParameters
{
  std::vector<PlanarWallInput> walls; ///< planar walls (besides the box)
  double end_time = 1e-3;             ///< [s]
  std::array<double, 3> gravity{};    ///< [m/s^2]
  bool box = false;                   ///< walls around [lower, upper]
  std::array<double, 3> lower{}, upper{};
  double time_step = 0; ///< [s], 0 = safety * critical
  unsigned int snapshots = 10;
};

/// Output controls.
struct OutputParameters
{
  std::string directory = "results/dem_{Test}";
  /// Replace an earlier run in the directory (see common/run_directory.h).
  bool overwrite = false;
  /// Checkpoint at step counts that are multiples of this (0 = off) [-].
  unsigned long long checkpoint_steps = 0;
  /// Checkpoint after this much wall time since the last one (0 = off) [min].
  double checkpoint_minutes = 30;
  bool plots = true;
  bool vtu = true;
  bool averaging_study = true;
  /// Grid spacing for mapping averages, in mean diameters (0 = off).
  double grid_spacing = 4.0;
  /// Averaging circle/sphere diameter on the grid, in mean diameters.
  double grid_averaging_diameter = 4.0;
  /// Pore-ratio and rotation maps for the FE model: grid spacing and cell
  /// side, in mean diameters (spacing 0 = off).
  double map_spacing = 2.0;
  double map_cell = 4.0;
  /// Write the prepared sample and the axial loading as a LAMMPS run.
  bool lammps_export = false;
};

/// The DEM -> continuum link.
struct CalibrationParameters
{
  bool enabled = true;
  /// Initial part of the curve used for E_i and nu_i: deviator up to this fraction of the
  /// peak [-].
  double initial_fraction = 0.3;
  /// > 0: E_i and nu_i over axial strains [0, this] instead [-].
  double initial_strain_range = 0;
  /// Half width of the window around the peak for the dilation rate, in axial strain [-].
  double dilatancy_window = 0.005;
  /// Internal length of the written material section [mm].
  double internal_length = 1.0;
  /// Void ratio used for the material-point prediction (< 0: the DEM pore ratio) [-].
  double void_ratio = -1.0;
};

/// Everything a run reads.
struct RunParameters
{
  int dimension = 2;
  TestKind test = TestKind::biaxial;
  std::string test_name = "biaxial";
  unsigned int threads = 2;
  ContactParameters contact;
  ExperimentParameters experiment;
  std::string particle_file; ///< free motion: particles from CSV
  /// Free motion: largest overlap in the particle file, fraction of the
  /// smaller radius [-].
  double max_file_overlap = default_max_file_overlap;
  double time_step_safety = default_time_step_safety;
  FreeMotionParameters free_motion;
  OutputParameters output;
  CalibrationParameters calibration;
};

/// Declare all entries.
void declare_run_parameters(dealii::ParameterHandler& prm);
/// Read the entries into a RunParameters; throws InputError naming the entry and @p file.
RunParameters parse_run_parameters(dealii::ParameterHandler& prm,
                                   const std::string& file);
/// Read and validate a parameter file, then apply the command-line overrides
/// ("Subsection/Entry=value"); throws InputError naming the entry and the file.
/// Unknown entries and subsections, an empty file and a directory are refused.
RunParameters read_run_parameters(const std::string& file, dealii::ParameterHandler& prm,
                                  const std::vector<std::string>& overrides = {});
} // namespace cosserat::dem
