#include "dem/engine/fixes.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace cosserat::dem
{
double servo_speed(double area, double stress_error, double stiffness, double damping,
                   double dt, double& integral, const ServoGains& g)
{
  double v = g.max_velocity;
  if (stiffness > 0)
  {
    // Eq. 2.14 with the gain from the current contact stiffness, plus an
    // integral part that learns the speed a dilating sample needs. Without
    // the dashpots b the gain was too high where b/dt exceeds k (small
    // steps): the wall chattered at its speed limit, two steps per period,
    // 8 % off its stress.
    const double proportional =
        g.alpha * area * stress_error / (stiffness * dt + damping);
    integral = std::clamp(integral + g.integral_gain * proportional, -g.max_velocity,
                          g.max_velocity);
    v = proportional + integral;
  }
  return std::clamp(v, -g.max_velocity, g.max_velocity);
}

template <int dim>
void ServoFix<dim>::apply(Simulation<dim>& s, unsigned int k, double target, double area,
                          const ServoGains& g)
{
  auto& wl = s.walls()[k];
  const double sigma = -dot(wl.force, wl.normal) / area;
  const double v = servo_speed(area, target - sigma, wl.stiffness, wl.damping,
                               s.time_step(), wl.servo_integral, g);
  const Vec<dim> tangential = wl.velocity - dot(wl.velocity, wl.normal) * wl.normal;
  wl.velocity = tangential + v * wl.normal;
}

template <int dim>
void ServoFix<dim>::initial_integrate(Simulation<dim>& sim)
{
  for (const auto& t : targets)
    apply(sim, t.wall, stress, t.area(sim), gains);
}

template <int dim>
void StressBoundaryFix<dim>::apply(Simulation<dim>& sim, double pressure,
                                   BoundaryForce law, double lo, double hi)
{
  auto fe = sim.external_forces();
  if (law == BoundaryForce::tributary_area)
  {
    const auto f = tributary_boundary_forces(sim, pressure, lo, hi);
    for (std::size_t i = 0; i < sim.n_particles(); ++i)
    {
      fe[i] = Vec<dim>{};
      fe[i][0] = f[i];
    }
    return;
  }
  const auto side = find_boundary_balls(sim);
  const auto r = sim.radii();
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    const double load =
        dim == 3 ? pressure * M_PI * r[i] * r[i] : pressure * 2 * r[i]; // eq. 2.15
    fe[i] = Vec<dim>{};
    fe[i][0] = -side[i] * load;
  }
}

template <int dim>
void StressBoundaryFix<dim>::initial_integrate(Simulation<dim>& sim)
{
  const BoxWalls<dim> box{sim};
  constexpr int a = BoxWalls<dim>::axial;
  apply(sim, pressure, law, box.lo(a), box.hi(a));
}

template <int dim>
void RadiusExpansionFix<dim>::expand(Simulation<dim>& sim)
{
  sim.scale_radii(growth);
  // Damp the energy released by the new overlaps.
  for (auto& vv : sim.velocities())
    vv = Vec<dim>{};
}

template <int dim>
void RadiusExpansionFix<dim>::start(Simulation<dim>& sim)
{
  stage = 1;
  steps_in_stage = 0;
  expand(sim);
}

template <int dim>
void RadiusExpansionFix<dim>::end_of_step(Simulation<dim>& sim)
{
  if (stage == 0 || stage > stages || ++steps_in_stage < steps_per_stage)
    return;
  if (progress)
    progress(stage, stages);
  steps_in_stage = 0;
  if (++stage <= stages)
    expand(sim);
}

template <int dim>
std::vector<int> find_boundary_balls(const Simulation<dim>& sim)
{
  const std::size_t n = sim.n_particles();
  std::vector<double> lo(n, 1e300), hi(n, -1e300);
  for (const auto& c : sim.contacts())
  {
    const double off = c.point[0] - sim.positions()[c.i][0];
    lo[c.i] = std::min(lo[c.i], off);
    hi[c.i] = std::max(hi[c.i], off);
    if (c.j >= 0)
    {
      const double offj = c.point[0] - sim.positions()[c.j][0];
      lo[c.j] = std::min(lo[c.j], offj);
      hi[c.j] = std::max(hi[c.j], offj);
    }
  }
  double centre = 0;
  for (const auto& x : sim.positions())
    centre += x[0];
  centre /= std::max<std::size_t>(n, 1);
  std::vector<int> side(n, 0);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double tol = 1e-3 * sim.radii()[i];
    if (sim.positions()[i][0] > centre && hi[i] <= tol)
      side[i] = 1; // nothing touches its outer half
    else if (sim.positions()[i][0] < centre && lo[i] >= -tol)
      side[i] = -1;
  }
  // Rattlers inside the sample also have all their contacts on one side;
  // keep only balls that no other ball shadows on the way out along x.
  double r_max = 0;
  for (double r : sim.radii())
    r_max = std::max(r_max, r);
  const double bin = 2 * r_max;
  Vec<dim> tlo;
  for (int d = 1; d < dim; ++d)
    tlo[d] = 1e300;
  for (const auto& x : sim.positions())
    for (int d = 1; d < dim; ++d)
      tlo[d] = std::min(tlo[d], x[d]);
  auto key = [&](long a, long b) { return a * 1000003L + b; };
  auto bin_of = [&](const Vec<dim>& x, int d)
  { return static_cast<long>(std::floor((x[d] - tlo[d]) / bin)); };
  std::unordered_map<long, std::vector<std::uint32_t>> bins;
  for (std::size_t i = 0; i < n; ++i)
    bins[key(bin_of(sim.positions()[i], 1), dim == 3 ? bin_of(sim.positions()[i], 2) : 0)]
        .push_back(static_cast<std::uint32_t>(i));
  for (std::size_t i = 0; i < n; ++i)
  {
    if (side[i] == 0)
      continue;
    const long b1 = bin_of(sim.positions()[i], 1),
               b2 = dim == 3 ? bin_of(sim.positions()[i], 2) : 0;
    bool shadowed = false;
    for (long d1 = -1; d1 <= 1 && !shadowed; ++d1)
      for (long d2 = (dim == 3 ? -1 : 0); d2 <= (dim == 3 ? 1 : 0) && !shadowed; ++d2)
      {
        const auto it = bins.find(key(b1 + d1, b2 + d2));
        if (it == bins.end())
          continue;
        for (std::uint32_t j : it->second)
        {
          if (j == i || side[i] * (sim.positions()[j][0] - sim.positions()[i][0]) <= 0)
            continue;
          double t2 = 0;
          for (int d = 1; d < dim; ++d)
            t2 += (sim.positions()[j][d] - sim.positions()[i][d]) *
                  (sim.positions()[j][d] - sim.positions()[i][d]);
          const double reach = 0.5 * (sim.radii()[i] + sim.radii()[j]);
          if (t2 < reach * reach)
          {
            shadowed = true;
            break;
          }
        }
      }
    if (shadowed)
      side[i] = 0;
  }
  return side;
}

template <int dim>
std::vector<double> tributary_boundary_forces(const Simulation<dim>& sim, double pressure,
                                              double axial_lo, double axial_hi)
{
  const std::size_t n = sim.n_particles();
  std::vector<double> f(n, 0.0);
  if (n == 0)
    return f;
  double d_mean = 0, centre = 0;
  for (std::size_t i = 0; i < n; ++i)
  {
    d_mean += 2 * sim.radii()[i];
    centre += sim.positions()[i][0];
  }
  d_mean /= n;
  centre /= n;
  constexpr int a = dim - 1;
  // Strips (2D) or tiles (3D) of the side, about half a diameter wide.
  const double h = 0.5 * d_mean;
  const long na = std::max(1L, static_cast<long>(std::ceil((axial_hi - axial_lo) / h)));
  const double ha = (axial_hi - axial_lo) / na;
  double ylo = 0, yhi = 0;
  long ny = 1;
  double hy = 1.0; // 2D: unit thickness
  if constexpr (dim == 3)
  {
    ylo = 1e300;
    yhi = -1e300;
    for (const auto& x : sim.positions())
    {
      ylo = std::min(ylo, x[1]);
      yhi = std::max(yhi, x[1]);
    }
    ny = std::max(1L, static_cast<long>(std::ceil((yhi - ylo) / h)));
    hy = (yhi - ylo) / ny;
  }
  for (int s : {1, -1})
  {
    // The outermost ball over each tile carries the pressure on that tile.
    std::vector<long> owner(na * ny, -1);
    std::vector<double> reach(na * ny, -1e300);
    for (std::size_t i = 0; i < n; ++i)
    {
      if (s * (sim.positions()[i][0] - centre) <= 0)
        continue;
      const double out = s * sim.positions()[i][0] + sim.radii()[i];
      const long a0 =
          std::max(0L, static_cast<long>(std::floor(
                           (sim.positions()[i][a] - sim.radii()[i] - axial_lo) / ha)));
      const long a1 = std::min(
          na - 1, static_cast<long>(std::floor(
                      (sim.positions()[i][a] + sim.radii()[i] - axial_lo) / ha)));
      long y0 = 0, y1 = 0;
      if constexpr (dim == 3)
      {
        y0 = std::max(0L, static_cast<long>(std::floor(
                              (sim.positions()[i][1] - sim.radii()[i] - ylo) / hy)));
        y1 = std::min(ny - 1, static_cast<long>(std::floor(
                                  (sim.positions()[i][1] + sim.radii()[i] - ylo) / hy)));
      }
      for (long ia = a0; ia <= a1; ++ia)
        for (long iy = y0; iy <= y1; ++iy)
        {
          // Only tiles whose centre the ball covers across the side.
          const double ca = axial_lo + (ia + 0.5) * ha;
          double t2 = (ca - sim.positions()[i][a]) * (ca - sim.positions()[i][a]);
          if constexpr (dim == 3)
          {
            const double cy = ylo + (iy + 0.5) * hy;
            t2 += (cy - sim.positions()[i][1]) * (cy - sim.positions()[i][1]);
          }
          if (t2 > sim.radii()[i] * sim.radii()[i])
            continue;
          const long k = ia * ny + iy;
          if (out > reach[k])
          {
            reach[k] = out;
            owner[k] = static_cast<long>(i);
          }
        }
    }
    for (long k = 0; k < na * ny; ++k)
      if (owner[k] >= 0)
        f[owner[k]] -= s * pressure * ha * hy;
  }
  return f;
}

template class ServoFix<2>;
template class ServoFix<3>;
template class StressBoundaryFix<2>;
template class StressBoundaryFix<3>;
template class RadiusExpansionFix<2>;
template class RadiusExpansionFix<3>;
template std::vector<double> tributary_boundary_forces(const Simulation<2>&, double,
                                                       double, double);
template std::vector<double> tributary_boundary_forces(const Simulation<3>&, double,
                                                       double, double);
template std::vector<int> find_boundary_balls(const Simulation<2>&);
template std::vector<int> find_boundary_balls(const Simulation<3>&);
} // namespace cosserat::dem
