// One engine's half of the paired benchmark (see paired_engines.sh): compiled
// once per engine with -Dcosserat=cosserat_A or cosserat_B and
// -DPAIRED_NAME(x)=A_##x or B_##x, so that two engine versions live in one
// program.
#include "dem/benchmarks/benchmark_packing.h"
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"

#include <cstdint>
#include <ctime>
#include <sstream>
#include <string>

using namespace cosserat::dem;

namespace
{
double thread_cpu_seconds()
{
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

void fnv(std::uint64_t& h, const void* data, std::size_t bytes)
{
  const auto* c = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < bytes; ++k)
  {
    h ^= c[k];
    h *= 1099511628211ULL;
  }
}

template <class T>
void fnv(std::uint64_t& h, const T& v)
{
  fnv(h, v.data(), v.size() * sizeof(v[0]));
}

// The particle arrays of either engine revision: views (positions(), ...)
// where the engine has them, the public arrays of older engines otherwise.
#define PAIRED_ARRAY(getter, member)                                                     \
  template <class S>                                                                     \
  auto getter##_of(S& s, int)->decltype(s.getter())                                      \
  {                                                                                      \
    return s.getter();                                                                   \
  }                                                                                      \
  template <class S>                                                                     \
  auto getter##_of(S& s, long)->decltype((s.member))                                     \
  {                                                                                      \
    return s.member;                                                                     \
  }
PAIRED_ARRAY(positions, x)
PAIRED_ARRAY(velocities, v)
PAIRED_ARRAY(spins, w)
PAIRED_ARRAY(forces, f)
PAIRED_ARRAY(torques, torque)
PAIRED_ARRAY(rotations, rotation)
PAIRED_ARRAY(walls, walls)
#undef PAIRED_ARRAY

/// The packing of benchmarks/dem_benchmark.cc, 200 steps after generation.
template <int dim>
std::string packing(unsigned int n, NormalLaw law, bool rolling)
{
  Simulation<dim> sim(benchmark_packing::contact(law, rolling));
  sim.set_threads(1);
  const GenerationParameters g = benchmark_packing::generation<dim>(n);
  // The box as generate_in_box() makes it, spelt out: older engines lack it.
  double solid = 0;
  {
    SeededRandom rng(g.seed);
    const double rmin = 2 * g.mean_radius / (1 + g.radius_ratio);
    for (unsigned int i = 0; i < n; ++i)
      solid += ball_volume<dim>(rng.uniform(rmin, 1.5 * rmin));
  }
  Vec<dim> aspect;
  for (int d = 0; d < dim; ++d)
    aspect[d] = 1.0;
  const Vec<dim> size = box_size_for<dim>(solid, g.pore_ratio, aspect);
  add_box_walls<dim>(sim, Vec<dim>{}, size);
  generate_by_radius_expansion<dim>(sim, Vec<dim>{}, size, g);
  sim.step(200);
  std::ostringstream out;
  sim.save_state(out);
  return out.str();
}

/// Thread CPU seconds of @p steps steps from @p state on @p threads threads;
/// @p hash: a fingerprint of the physical state after them.
template <int dim>
double run(const std::string& state, unsigned int steps, unsigned int threads,
           std::uint64_t* hash)
{
  Simulation<dim> sim;
  std::istringstream in(state);
  sim.load_state(in);
  sim.set_threads(threads);
  sim.set_parallel_threshold(threads > 1 ? 100 : 512);
  walls_of(sim, 0)[0].velocity[0] = 0.01; // a moving wall: wall contacts open and close
  const double c0 = thread_cpu_seconds();
  sim.step(steps);
  const double c = thread_cpu_seconds() - c0;
  std::uint64_t h = 1469598103934665603ULL;
  fnv(h, positions_of(sim, 0)), fnv(h, velocities_of(sim, 0)), fnv(h, spins_of(sim, 0));
  fnv(h, forces_of(sim, 0)), fnv(h, torques_of(sim, 0)), fnv(h, rotations_of(sim, 0));
  for (const auto& wl : walls_of(sim, 0))
  {
    fnv(h, &wl.force, sizeof(wl.force));
    fnv(h, &wl.stiffness, sizeof(wl.stiffness));
  }
  const double e = sim.elastic_energy();
  fnv(h, &e, sizeof(e));
  *hash = h;
  return c;
}
} // namespace

std::string PAIRED_NAME(packing)(int dim, unsigned int n, int law, bool rolling)
{
  const auto l = static_cast<NormalLaw>(law);
  return dim == 2 ? packing<2>(n, l, rolling) : packing<3>(n, l, rolling);
}

double PAIRED_NAME(run)(int dim, const std::string& state, unsigned int steps,
                        unsigned int threads, std::uint64_t* hash)
{
  return dim == 2 ? run<2>(state, steps, threads, hash)
                  : run<3>(state, steps, threads, hash);
}
