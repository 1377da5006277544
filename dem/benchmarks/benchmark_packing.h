#pragma once
// The dense packing that benchmarks/dem_benchmark.cc and the paired engine
// benchmark (paired_engine_driver.cc) step: its contact law and generation
// parameters, in one place. Only types every engine revision has, so the
// paired benchmark still compiles against older engines.
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"

namespace cosserat::dem::benchmark_packing
{
/// Linear (k_n = 1e7 N/m) or Hertz (E = 1 GPa) contacts with friction 0.5
/// and local damping 0.7; @p rolling adds rolling and torsion resistance.
inline ContactParameters contact(NormalLaw law, bool rolling = false)
{
  ContactParameters p;
  p.normal_law = law;
  p.normal_stiffness = 1e7;
  p.youngs_modulus = 1e9;
  p.friction = 0.5;
  p.local_damping = 0.7;
  if (rolling)
  {
    p.rolling_stiffness_ratio = 0.5;
    p.rolling_friction = 0.1;
    p.torsion_stiffness_ratio = 0.5;
    p.torsion_friction = 0.1;
  }
  return p;
}

/// @p n particles of mean radius 0.5 mm, dense: pore ratio 0.2 (2D) or 0.6
/// (3D), below the loosest jammed packing; seed 1.
template <int dim>
GenerationParameters generation(unsigned int n)
{
  GenerationParameters g;
  g.n_particles = n;
  g.mean_radius = 0.5e-3;
  g.pore_ratio = dim == 2 ? 0.2 : 0.6;
  g.expansion_stages = 10;
  g.steps_per_stage = 100;
  g.max_relaxation_steps = 2000;
  g.seed = 1;
  return g;
}
} // namespace cosserat::dem::benchmark_packing
