#pragma once
/**
 * @file
 * Sample generation by radius expansion (seed §2.2.1) in a box of walls.
 */

#include "dem/engine/simulation.h"

#include <cstdint>
#include <functional>

namespace cosserat::dem
{
/// Radius expansion controls.
struct GenerationParameters
{
  unsigned int n_particles = 2000;
  /// Mean radius of the final sample [m].
  double mean_radius = 0.5e-3;
  /// Largest over smallest radius (radii uniformly distributed) [-].
  double radius_ratio = 1.5;
  /// Pore ratio e = V_void / V_solid reached by the expansion [-].
  double pore_ratio = 0.67;
  /// Radii at insertion over the final radii [-].
  double initial_scale = 0.5;
  /// Number of expansion stages and steps per stage.
  unsigned int expansion_stages = 20;
  unsigned int steps_per_stage = 200;
  /// Relaxation ends when the unbalanced force ratio and the kinetic over
  /// elastic energy both fall below these values, or after max steps.
  double unbalanced_force_threshold = 1e-2;
  double kinetic_energy_threshold = 1e-2;
  unsigned int max_relaxation_steps = 20000;
  /// Time step over the critical time step (2.12) of the final sample [-].
  double time_step_safety = default_time_step_safety;
  /// Seed of the random generator (positions and radii).
  std::uint64_t seed = 12345;
};

/// What the generation produced.
struct GenerationResult
{
  double pore_ratio;       ///< pore ratio of the box after expansion [-]
  double unbalanced_ratio; ///< at the end of the relaxation [-]
  double kinetic_energy;   ///< at the end of the relaxation [J]
  unsigned int relaxation_steps;
  bool relaxed; ///< thresholds met (otherwise max steps reached)
};

/// Box of 2*dim walls, wall 2d at lo[d] (normal +e_d), 2d+1 at hi[d] (normal -e_d).
template <int dim>
void add_box_walls(Simulation<dim>& sim, const Vec<dim>& lo, const Vec<dim>& hi);

/// Box extents for n particles of the given radii at pore ratio e with
/// aspect ratios @p aspect (extent of axis d over extent of axis 0).
template <int dim>
Vec<dim> box_size_for(double solid_volume, double pore_ratio, const Vec<dim>& aspect);

/// Solid volume of the radii generate_by_radius_expansion() draws for @p g
/// (the same random sequence, before the scaling) [m^3; 2D: per metre].
template <int dim>
double drawn_solid_volume(const GenerationParameters& g);

/**
 * A box of walls from the origin, of the given aspect ratios and of the size
 * that gives @p g.pore_ratio with drawn_solid_volume(), filled by radius
 * expansion (the dense samples of the tests and benchmarks).
 */
template <int dim>
GenerationResult generate_in_box(Simulation<dim>& sim, const GenerationParameters& g,
                                 const Vec<dim>& aspect);

/**
 * Fill the box [lo, hi] (walls already added) by radius expansion. Radii
 * are drawn from the seeded generator, then scaled so the solid volume
 * gives the pore ratio @p g.pore_ratio in the box.
 * @param progress called with a short status text now and then (may be empty)
 * @param poll called every 100 steps or so (may be empty; may throw to stop)
 */
template <int dim>
GenerationResult
generate_by_radius_expansion(Simulation<dim>& sim, const Vec<dim>& lo, const Vec<dim>& hi,
                             const GenerationParameters& g,
                             const std::function<void(const std::string&)>& progress = {},
                             const std::function<void()>& poll = {});

/// Relax until the unbalanced force ratio and kinetic/elastic energy fall
/// below the thresholds; returns the steps done. @p poll (if any) is called
/// after every 100 steps.
template <int dim>
unsigned int relax(Simulation<dim>& sim, double unbalanced_threshold,
                   double kinetic_threshold, unsigned int max_steps,
                   bool* reached = nullptr, const std::function<void()>& poll = {});

/// Uniform random numbers from a 64-bit seed (splitmix64): the same seed
/// gives the same sequence on every platform.
class SeededRandom
{
public:
  explicit SeededRandom(std::uint64_t seed) : state(seed) {}
  std::uint64_t next()
  {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * (next() >> 11) * 0x1.0p-53; }

private:
  std::uint64_t state;
};
} // namespace cosserat::dem
