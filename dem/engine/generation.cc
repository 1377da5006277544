#include "dem/engine/generation.h"

#include "dem/engine/fixes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>

namespace cosserat::dem
{
template <int dim>
void add_box_walls(Simulation<dim>& sim, const Vec<dim>& lo, const Vec<dim>& hi)
{
  for (int d = 0; d < dim; ++d)
  {
    Wall<dim> a, b;
    a.point[d] = lo[d];
    a.normal[d] = 1.0;
    b.point[d] = hi[d];
    b.normal[d] = -1.0;
    for (int e = 0; e < dim; ++e)
      if (e != d)
      {
        a.point[e] = b.point[e] = 0.5 * (lo[e] + hi[e]);
      }
    a.pivot = a.point;
    b.pivot = b.point;
    sim.add_wall(a);
    sim.add_wall(b);
  }
}

template <int dim>
Vec<dim> box_size_for(double solid_volume, double pore_ratio, const Vec<dim>& aspect)
{
  const double volume = solid_volume * (1.0 + pore_ratio);
  double prod = 1;
  for (int d = 0; d < dim; ++d)
    prod *= aspect[d];
  const double l0 = std::pow(volume / prod, 1.0 / dim);
  Vec<dim> s;
  for (int d = 0; d < dim; ++d)
    s[d] = l0 * aspect[d];
  return s;
}

template <int dim>
unsigned int relax(Simulation<dim>& sim, double unbalanced_threshold,
                   double kinetic_threshold, unsigned int max_steps, bool* reached,
                   const std::function<void()>& poll)
{
  unsigned int done = 0;
  const unsigned int chunk = 100;
  if (reached)
    *reached = false;
  while (done < max_steps)
  {
    sim.step(chunk);
    done += chunk;
    if (poll)
      poll();
    const double ke = sim.kinetic_energy();
    const double ee = sim.elastic_energy();
    if (sim.unbalanced_force_ratio() < unbalanced_threshold && ee > 0 &&
        ke < kinetic_threshold * ee)
    {
      if (reached)
        *reached = true;
      break;
    }
  }
  return done;
}

template <int dim>
GenerationResult
generate_by_radius_expansion(Simulation<dim>& sim, const Vec<dim>& lo, const Vec<dim>& hi,
                             const GenerationParameters& g,
                             const std::function<void(const std::string&)>& progress,
                             const std::function<void()>& poll)
{
  SeededRandom rng(g.seed);
  const double r_min = 2.0 * g.mean_radius / (1.0 + g.radius_ratio);
  const double r_max = g.radius_ratio * r_min;
  std::vector<double> radii(g.n_particles);
  double solid = 0;
  for (auto& rr : radii)
  {
    rr = rng.uniform(r_min, r_max);
    solid += ball_volume<dim>(rr);
  }
  double box_volume = 1;
  for (int d = 0; d < dim; ++d)
    box_volume *= hi[d] - lo[d];
  // Radii scaled so that the solid volume gives the pore ratio.
  const double s_final = std::pow(box_volume / (1.0 + g.pore_ratio) / solid, 1.0 / dim);
  const double s0 = g.initial_scale * s_final;
  // Random sequential insertion at the small radii, rejecting overlaps (a
  // deep initial overlap would throw particles out at the first step). A
  // hash grid keeps the check local; after many failed tries a position is
  // accepted anyway.
  const double cell = 2 * r_max * s0;
  std::array<long, 3> nc{1, 1, 1};
  for (int d = 0; d < dim; ++d)
    nc[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / cell));
  std::vector<std::vector<std::uint32_t>> grid(nc[0] * nc[1] * nc[2]);
  auto cell_index = [&](const Vec<dim>& p, std::array<long, 3>& c)
  {
    for (int d = 0; d < dim; ++d)
      c[d] = std::clamp(static_cast<long>((p[d] - lo[d]) / cell), 0L, nc[d] - 1);
    return (c[2] * nc[1] + c[1]) * nc[0] + c[0];
  };
  std::vector<Vec<dim>> placed;
  std::vector<double> placed_r;
  for (auto rr : radii)
  {
    const double ri = rr * s0;
    Vec<dim> p;
    for (int attempt = 0; attempt < 1000; ++attempt)
    {
      // Periodic axes: anywhere in the period, overlaps with the nearest
      // images (none across the boundary).
      for (int d = 0; d < dim; ++d)
        p[d] = sim.periodic(d) ? rng.uniform(lo[d], hi[d])
                               : rng.uniform(lo[d] + ri, hi[d] - ri);
      std::array<long, 3> c{0, 0, 0};
      cell_index(p, c);
      bool free = true;
      for (long dz = (dim == 3 ? -1 : 0); dz <= (dim == 3 ? 1 : 0) && free; ++dz)
        for (long dy = -1; dy <= 1 && free; ++dy)
          for (long dx = -1; dx <= 1 && free; ++dx)
          {
            std::array<long, 3> q{{c[0] + dx, c[1] + dy, c[2] + dz}};
            bool inside = true;
            for (int d = 0; d < dim; ++d)
              if (sim.periodic(d))
                q[d] = (q[d] + nc[d]) % nc[d];
              else if (q[d] < 0 || q[d] >= nc[d])
                inside = false;
            if (!inside)
              continue;
            for (std::uint32_t k : grid[(q[2] * nc[1] + q[1]) * nc[0] + q[0]])
            {
              Vec<dim> dd = placed[k] - p;
              for (int d = 0; d < dim; ++d)
                if (sim.periodic(d))
                  dd[d] -= sim.period(d) * std::round(dd[d] / sim.period(d));
              if (norm(dd) < placed_r[k] + ri)
              {
                free = false;
                break;
              }
            }
          }
      if (free)
        break;
    }
    std::array<long, 3> c{0, 0, 0};
    grid[cell_index(p, c)].push_back(static_cast<std::uint32_t>(placed.size()));
    placed.push_back(p);
    placed_r.push_back(ri);
    sim.add_particle(p, ri);
  }
  sim.sort_spatially();
  // The lightest particles set the step: take it at the final radii, then
  // hold it (the expansion only makes particles heavier). A larger radius
  // gives a larger mass and a longer critical step.
  sim.scale_radii(s_final / s0);
  // Hertz: the stiffness grows with the overlap; the expansion stages make
  // overlaps of a few per cent of the radius, so take the step there.
  sim.set_time_step(g.time_step_safety * sim.critical_time_step(0.05 * r_min * s_final));
  sim.scale_radii(s0 / s_final);
  // Expansion: the radii grow geometrically from s0 to s_final, stage by
  // stage (the fix), the particles stopped at each growth.
  const double growth = std::pow(s_final / s0, 1.0 / g.expansion_stages);
  auto expansion = std::make_shared<RadiusExpansionFix<dim>>(
      growth, g.expansion_stages, g.steps_per_stage,
      [&](unsigned int k, unsigned int n)
      {
        if (progress)
          progress("radius expansion " + std::to_string(k) + "/" + std::to_string(n));
      });
  expansion->start(sim);
  sim.add_fix(expansion);
  const unsigned long long expansion_steps =
      static_cast<unsigned long long>(g.expansion_stages) * g.steps_per_stage;
  for (unsigned long long done = 0; done < expansion_steps; done += 100)
  {
    sim.step(static_cast<unsigned int>(
        std::min<unsigned long long>(100, expansion_steps - done)));
    if (poll)
      poll();
  }
  sim.remove_fix(expansion->name());
  GenerationResult res{};
  bool ok = false;
  res.relaxation_steps =
      relax(sim, g.unbalanced_force_threshold, g.kinetic_energy_threshold,
            g.max_relaxation_steps, &ok, poll);
  res.relaxed = ok;
  double solid_now = 0;
  for (auto rr : sim.radii())
    solid_now += ball_volume<dim>(rr);
  res.pore_ratio = box_volume / solid_now - 1.0;
  res.unbalanced_ratio = sim.unbalanced_force_ratio();
  res.kinetic_energy = sim.kinetic_energy();
  return res;
}

template <int dim>
double drawn_solid_volume(const GenerationParameters& g)
{
  SeededRandom rng(g.seed);
  const double r_min = 2.0 * g.mean_radius / (1.0 + g.radius_ratio);
  const double r_max = g.radius_ratio * r_min;
  double solid = 0;
  for (unsigned int i = 0; i < g.n_particles; ++i)
    solid += ball_volume<dim>(rng.uniform(r_min, r_max));
  return solid;
}

template <int dim>
GenerationResult generate_in_box(Simulation<dim>& sim, const GenerationParameters& g,
                                 const Vec<dim>& aspect)
{
  const Vec<dim> size =
      box_size_for<dim>(drawn_solid_volume<dim>(g), g.pore_ratio, aspect);
  add_box_walls<dim>(sim, Vec<dim>{}, size);
  return generate_by_radius_expansion<dim>(sim, Vec<dim>{}, size, g);
}

template double drawn_solid_volume<2>(const GenerationParameters&);
template double drawn_solid_volume<3>(const GenerationParameters&);
template GenerationResult generate_in_box(Simulation<2>&, const GenerationParameters&,
                                          const Vec<2>&);
template GenerationResult generate_in_box(Simulation<3>&, const GenerationParameters&,
                                          const Vec<3>&);
template void add_box_walls(Simulation<2>&, const Vec<2>&, const Vec<2>&);
template void add_box_walls(Simulation<3>&, const Vec<3>&, const Vec<3>&);
template Vec<2> box_size_for(double, double, const Vec<2>&);
template Vec<3> box_size_for(double, double, const Vec<3>&);
template unsigned int relax(Simulation<2>&, double, double, unsigned int, bool*,
                            const std::function<void()>&);
template unsigned int relax(Simulation<3>&, double, double, unsigned int, bool*,
                            const std::function<void()>&);
template GenerationResult generate_by_radius_expansion(
    Simulation<2>&, const Vec<2>&, const Vec<2>&, const GenerationParameters&,
    const std::function<void(const std::string&)>&, const std::function<void()>&);
template GenerationResult generate_by_radius_expansion(
    Simulation<3>&, const Vec<3>&, const Vec<3>&, const GenerationParameters&,
    const std::function<void(const std::string&)>&, const std::function<void()>&);
} // namespace cosserat::dem
