#pragma once
/**
 * @file
 * Computes: the averaging and the maps of seed §2.3 as observers of a run,
 * in the manner of LAMMPS's computes. A compute is told of every snapshot of
 * a test ("generated", "isotropic", "axial" or "shear" with a number,
 * "final") and of the end of the run ("end"), and writes its results into
 * the run's directory. Its own state (e.g. how many files it wrote) is
 * saved with write_restart() for checkpoints.
 */

#include "dem/engine/simulation.h"

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::dem
{
template <int dim>
class Compute
{
public:
  virtual ~Compute() = default;
  virtual std::string name() const = 0;
  /// Told of @p event with the simulation's state; returns a line for the
  /// log ("" when it did nothing).
  virtual std::string observe(const Simulation<dim>& sim, const std::string& event) = 0;
  virtual void write_restart(std::ostream&) const {}
  virtual void read_restart(std::istream&) {}
};

/// The particles' mean diameter and bounding box (centre +- radius).
template <int dim>
struct SampleExtent
{
  Vec<dim> lo{}, hi{};
  double mean_diameter = 0;
};
template <int dim>
SampleExtent<dim> sample_extent(const Simulation<dim>& sim);

/**
 * At "isotropic": the pore-ratio map of the prepared sample
 * (pore_ratio_map.csv, field_maps.h), on a grid of @p spacing with cells of
 * @p cell [m].
 */
template <int dim>
std::shared_ptr<Compute<dim>> pore_ratio_map_compute(const std::string& dir,
                                                     double spacing, double cell);

/// At every loading snapshot and "final": the particle rotations since the
/// prepared sample on a grid (rotation_map_NNNN.csv, field_maps.h).
template <int dim>
std::shared_ptr<Compute<dim>> rotation_map_compute(const std::string& dir, double spacing,
                                                   double cell);

/**
 * At "end": stress (eq. 2.16), best-fit velocity gradient (eqs. 2.18-2.20)
 * and rotation (eqs. 2.21-2.24) averaged on a grid of @p spacing mean
 * diameters over the sample, averaging diameter @p diameter mean diameters
 * (grid_averages.csv, .vtu).
 */
template <int dim>
std::shared_ptr<Compute<dim>> grid_average_compute(const std::string& dir, double spacing,
                                                   double diameter);

/// At "end": the stress asymmetry study of Table 2.1 (stress_asymmetry.csv).
template <int dim>
std::shared_ptr<Compute<dim>> stress_asymmetry_compute(const std::string& dir);

/**
 * Periodic shear: the profiles across the layer (the DEM counterpart of the
 * FE problem's profile.csv). At "shear start" it keeps the particles'
 * unwrapped positions; at every "shear" snapshot (profile_NNNN.csv) and at
 * "final" (profile.csv) it writes, in bins of @p bin mean diameters along
 * the axial axis from the lowest particle centre: y [mm], the mean
 * displacement u1 (along x) and u2 (axial) since the shear start [mm], the
 * mean rotation omega (in-plane, counter-clockwise in the x-y plane of the
 * FE model: 2D about z, 3D minus about y) [rad], the mean velocity v1 now
 * and v1_mean = u1 over the time since the shear start [m/s], the solid
 * fraction, the number of particles of each bin and the share of them on
 * the rough layers.
 */
template <int dim>
std::shared_ptr<Compute<dim>> shear_profile_compute(const std::string& dir, double bin);

/// The restart data of the computes, by name (for checkpoints).
template <int dim>
std::string save_computes(const std::vector<std::shared_ptr<Compute<dim>>>& computes);
/// Give each compute the data save_computes() kept under its name (a
/// compute not there, e.g. switched on at a restart, starts afresh).
template <int dim>
void restore_computes(const std::vector<std::shared_ptr<Compute<dim>>>& computes,
                      const std::string& data);

/// Tell every compute of @p event; returns their log lines.
template <int dim>
std::vector<std::string>
notify(const std::vector<std::shared_ptr<Compute<dim>>>& computes,
       const Simulation<dim>& sim, const std::string& event);
} // namespace cosserat::dem
