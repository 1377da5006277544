#pragma once
/**
 * @file
 * Fields of a DEM sample on a regular grid in the frame of the FE model:
 * the local pore ratio of the prepared sample and the mean particle rotation,
 * written as CSV (x, y in mm from the lower-left corner of the sample) for the
 * FE code to read and interpolate bilinearly.
 *
 * In-plane axes: x = axis 0 (lateral), y = axis dim-1 (axial); in 3D the
 * plane-strain depth (axis 1) is averaged through.
 */

#include "dem/engine/particle_snapshot.h"

#include <string>
#include <vector>

namespace cosserat::dem
{
/// Values on nx x ny grid points x_i = x0 + i hx, y_j = y0 + j hy [m]; value
/// index j * nx + i.
struct PlaneGrid
{
  std::size_t nx = 0, ny = 0;
  double x0 = 0, y0 = 0, hx = 0, hy = 0;
  std::vector<double> values;
};

/// The in-plane rectangle of a sample: the bounding box of the particles
/// (centre +- radius) along axes 0 and dim-1 [m].
template <int dim>
void sample_rectangle(const ParticleSnapshot<dim>& sim, double& x_lo, double& x_hi,
                      double& y_lo, double& y_hi);

/**
 * Local pore ratio e = V_void/V_solid on a regular grid over the sample
 * rectangle, corners included (about @p spacing apart, adjusted so that the
 * grid ends on the sides). At each grid point, the cell of side @p cell_size
 * centred on it and clipped to the sample (3D: through the whole depth) is
 * sampled with a raster of points r_min/20 (3D: r_min/10) apart; the solid fraction phi
 * is the share of raster points inside a particle and e = (1 - phi)/phi.
 */
template <int dim>
PlaneGrid pore_ratio_map(const ParticleSnapshot<dim>& sim, double spacing,
                         double cell_size);

/**
 * Mean particle rotation on the same kind of grid: the volume-weighted mean
 * of Simulation::rotation over the particles whose centres lie in the cell
 * (the in-plane rotation, positive counter-clockwise in the FE (x, y) plane:
 * 2D the z rotation, 3D minus the rotation about axis 1); 0 in an empty cell.
 */
template <int dim>
PlaneGrid rotation_map(const ParticleSnapshot<dim>& sim, double spacing,
                       double cell_size);

/// Write @p g as CSV "x,y,<name>" with x, y in mm from the lower-left grid
/// point (the sample's lower-left corner), x fastest.
void write_plane_grid_csv(const std::string& path, const PlaneGrid& g,
                          const std::string& name);
// The same from the engine's current state (a snapshot of it).
template <int dim>
void sample_rectangle(const Simulation<dim>& sim, double& x_lo, double& x_hi,
                      double& y_lo, double& y_hi)
{
  sample_rectangle<dim>(snapshot_of(sim), x_lo, x_hi, y_lo, y_hi);
}
template <int dim>
PlaneGrid pore_ratio_map(const Simulation<dim>& sim, double spacing, double cell_size)
{
  return pore_ratio_map<dim>(snapshot_of(sim), spacing, cell_size);
}
template <int dim>
PlaneGrid rotation_map(const Simulation<dim>& sim, double spacing, double cell_size)
{
  return rotation_map<dim>(snapshot_of(sim), spacing, cell_size);
}
} // namespace cosserat::dem
