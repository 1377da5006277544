#include "dem/engine/field_maps.h"

#include "common/atomic_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace cosserat::dem
{
template <int dim>
void sample_rectangle(const ParticleSnapshot<dim>& sim, double& x_lo, double& x_hi,
                      double& y_lo, double& y_hi)
{
  constexpr int a = dim - 1;
  x_lo = y_lo = 1e300;
  x_hi = y_hi = -1e300;
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    x_lo = std::min(x_lo, sim.positions()[i][0] - sim.radii()[i]);
    x_hi = std::max(x_hi, sim.positions()[i][0] + sim.radii()[i]);
    y_lo = std::min(y_lo, sim.positions()[i][a] - sim.radii()[i]);
    y_hi = std::max(y_hi, sim.positions()[i][a] + sim.radii()[i]);
  }
}

namespace
{
/// Grid over [lo, hi]: n points about @p spacing apart, ends included.
void grid_axis(double lo, double hi, double spacing, std::size_t& n, double& h)
{
  n = std::max<std::size_t>(
      2, static_cast<std::size_t>(std::lround((hi - lo) / spacing)) + 1);
  h = (hi - lo) / (n - 1);
}

template <int dim>
PlaneGrid empty_grid(const ParticleSnapshot<dim>& sim, double spacing)
{
  if (sim.n_particles() == 0 || !(spacing > 0))
    throw std::invalid_argument("a field map needs particles and a spacing > 0");
  PlaneGrid g;
  double x_hi, y_hi;
  sample_rectangle<dim>(sim, g.x0, x_hi, g.y0, y_hi);
  grid_axis(g.x0, x_hi, spacing, g.nx, g.hx);
  grid_axis(g.y0, y_hi, spacing, g.ny, g.hy);
  g.values.assign(g.nx * g.ny, 0.0);
  return g;
}

/// Index range [b, e) of raster lines with centre lo + (k + 1/2) s inside [a, b].
void raster_range(double lo, double s, std::size_t n, double a, double b, std::size_t& kb,
                  std::size_t& ke)
{
  const double fb = std::ceil((a - lo) / s - 0.5),
               fe = std::floor((b - lo) / s - 0.5) + 1;
  kb = static_cast<std::size_t>(std::clamp(fb, 0.0, static_cast<double>(n)));
  ke = static_cast<std::size_t>(std::clamp(fe, 0.0, static_cast<double>(n)));
}
} // namespace

template <int dim>
PlaneGrid pore_ratio_map(const ParticleSnapshot<dim>& sim, double spacing,
                         double cell_size)
{
  constexpr int a = dim - 1;
  PlaneGrid g = empty_grid<dim>(sim, spacing);
  const double x_hi = g.x0 + (g.nx - 1) * g.hx, y_hi = g.y0 + (g.ny - 1) * g.hy;
  // Depth (3D): the extent of the particles along axis 1.
  double z_lo = 0, z_hi = 0;
  if constexpr (dim == 3)
  {
    z_lo = 1e300;
    z_hi = -1e300;
    for (std::size_t i = 0; i < sim.n_particles(); ++i)
    {
      z_lo = std::min(z_lo, sim.positions()[i][1] - sim.radii()[i]);
      z_hi = std::max(z_hi, sim.positions()[i][1] + sim.radii()[i]);
    }
  }
  const double r_min = *std::min_element(sim.radii().begin(), sim.radii().end());
  const double s = std::min(r_min / (dim == 2 ? 20 : 10), cell_size / 20);
  const std::size_t mx = static_cast<std::size_t>(std::ceil((x_hi - g.x0) / s));
  const std::size_t my = static_cast<std::size_t>(std::ceil((y_hi - g.y0) / s));
  const std::size_t mz =
      dim == 3 ? static_cast<std::size_t>(std::ceil((z_hi - z_lo) / s)) : 1;
  // Column counts of solid raster points: solid[j * mx + i] = points of the
  // (x_i, y_j) column (through the depth) inside a particle.
  std::vector<unsigned int> solid(mx * my, 0);
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    const double r = sim.radii()[i], cx = sim.positions()[i][0],
                 cy = sim.positions()[i][a];
    std::size_t ib, ie, jb, je;
    raster_range(g.x0, s, mx, cx - r, cx + r, ib, ie);
    raster_range(g.y0, s, my, cy - r, cy + r, jb, je);
    for (std::size_t j = jb; j < je; ++j)
      for (std::size_t k = ib; k < ie; ++k)
      {
        const double dx = g.x0 + (k + 0.5) * s - cx, dy = g.y0 + (j + 0.5) * s - cy;
        const double d2 = dx * dx + dy * dy;
        if (d2 > r * r)
          continue;
        if constexpr (dim == 2)
          ++solid[j * mx + k];
        else
        {
          // Raster points along the depth inside the sphere's chord.
          const double half = std::sqrt(r * r - d2), cz = sim.positions()[i][1];
          std::size_t zb, ze;
          raster_range(z_lo, s, mz, cz - half, cz + half, zb, ze);
          solid[j * mx + k] += static_cast<unsigned int>(ze - zb);
        }
      }
  }
  // Overlapping particles count a point twice: cap at the column's points.
  for (auto& c : solid)
    c = std::min<unsigned int>(c, static_cast<unsigned int>(mz));
  for (std::size_t gj = 0; gj < g.ny; ++gj)
    for (std::size_t gi = 0; gi < g.nx; ++gi)
    {
      const double px = g.x0 + gi * g.hx, py = g.y0 + gj * g.hy;
      std::size_t ib, ie, jb, je;
      raster_range(g.x0, s, mx, std::max(g.x0, px - 0.5 * cell_size),
                   std::min(x_hi, px + 0.5 * cell_size), ib, ie);
      raster_range(g.y0, s, my, std::max(g.y0, py - 0.5 * cell_size),
                   std::min(y_hi, py + 0.5 * cell_size), jb, je);
      double in = 0, all = 0;
      for (std::size_t j = jb; j < je; ++j)
        for (std::size_t k = ib; k < ie; ++k)
        {
          in += solid[j * mx + k];
          all += mz;
        }
      const double phi = all > 0 ? in / all : 0.0;
      g.values[gj * g.nx + gi] = phi > 0 ? (1 - phi) / phi : 1e300;
    }
  return g;
}

template <int dim>
PlaneGrid rotation_map(const ParticleSnapshot<dim>& sim, double spacing, double cell_size)
{
  constexpr int a = dim - 1;
  PlaneGrid g = empty_grid<dim>(sim, spacing);
  std::vector<double> weight(g.values.size(), 0.0);
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    double theta;
    if constexpr (dim == 2)
      theta = sim.rotations()[i];
    else
      theta = -sim.rotations()[i][1]; // about e_x x e_z = -e_y
    const double vol = ball_volume<dim>(sim.radii()[i]);
    const double cx = sim.positions()[i][0], cy = sim.positions()[i][a];
    // Grid points whose cell contains the centre.
    const double half = 0.5 * cell_size;
    const long ib = static_cast<long>(std::ceil((cx - half - g.x0) / g.hx));
    const long ie = static_cast<long>(std::floor((cx + half - g.x0) / g.hx));
    const long jb = static_cast<long>(std::ceil((cy - half - g.y0) / g.hy));
    const long je = static_cast<long>(std::floor((cy + half - g.y0) / g.hy));
    for (long j = std::max(0L, jb); j <= std::min<long>(je, g.ny - 1); ++j)
      for (long k = std::max(0L, ib); k <= std::min<long>(ie, g.nx - 1); ++k)
      {
        g.values[j * g.nx + k] += vol * theta;
        weight[j * g.nx + k] += vol;
      }
  }
  for (std::size_t k = 0; k < g.values.size(); ++k)
    g.values[k] = weight[k] > 0 ? g.values[k] / weight[k] : 0.0;
  return g;
}

void write_plane_grid_csv(const std::string& path, const PlaneGrid& g,
                          const std::string& name)
{
  AtomicFile out(path);
  out << "x,y," << name << '\n' << std::setprecision(9);
  for (std::size_t j = 0; j < g.ny; ++j)
    for (std::size_t i = 0; i < g.nx; ++i)
      out << 1e3 * i * g.hx << ',' << 1e3 * j * g.hy << ',' << g.values[j * g.nx + i]
          << '\n';
  out.commit();
}

template void sample_rectangle(const ParticleSnapshot<2>&, double&, double&, double&,
                               double&);
template void sample_rectangle(const ParticleSnapshot<3>&, double&, double&, double&,
                               double&);
template PlaneGrid pore_ratio_map(const ParticleSnapshot<2>&, double, double);
template PlaneGrid pore_ratio_map(const ParticleSnapshot<3>&, double, double);
template PlaneGrid rotation_map(const ParticleSnapshot<2>&, double, double);
template PlaneGrid rotation_map(const ParticleSnapshot<3>&, double, double);
} // namespace cosserat::dem
