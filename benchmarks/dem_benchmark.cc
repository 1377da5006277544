// Particle-steps per second of the DEM engine on dense packings generated
// by radius expansion in a box of walls: linear contact with Coulomb
// friction (2D disks, 3D spheres) and Hertz (3D).
//
//   dem_benchmark --benchmark_counters_tabular=true
//
// Arguments: number of particles, number of threads. Counters:
// particle_steps_per_s (real time), particle_steps_per_s_per_thread, and
// particle_steps_per_cpu_s (process CPU time: the rate per busy core).
#include "dem/benchmarks/benchmark_packing.h"
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>
#include <unistd.h>

using namespace cosserat::dem;

namespace
{
template <int dim>
std::unique_ptr<Simulation<dim>> dense_packing(unsigned int n, NormalLaw law)
{
  auto sim = std::make_unique<Simulation<dim>>(benchmark_packing::contact(law));
  const GenerationParameters g = benchmark_packing::generation<dim>(n);
  Vec<dim> aspect;
  for (int d = 0; d < dim; ++d)
    aspect[d] = 1.0;
  generate_in_box<dim>(*sim, g, aspect);
  return sim;
}

template <int dim>
void run(benchmark::State& state, NormalLaw law)
{
  const auto n = static_cast<unsigned int>(state.range(0));
  const auto threads = static_cast<unsigned int>(state.range(1));
  static std::map<std::pair<unsigned int, int>, std::unique_ptr<Simulation<dim>>> cache;
  auto& sim = cache[{n, static_cast<int>(law)}];
  if (!sim)
    sim = dense_packing<dim>(n, law);
  sim->set_threads(threads);
  const unsigned int steps = 50;
  std::uint64_t total = 0;
  const std::uint64_t builds0 = sim->n_neighbour_builds();
  // Process CPU time (all threads): the per-core rate, independent of other
  // jobs on the machine.
  auto cpu_seconds = []
  {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  };
  const double cpu0 = cpu_seconds();
  for (auto _ : state)
  {
    sim->step(steps);
    total += steps;
  }
  const double cpu = cpu_seconds() - cpu0;
  const double contacts_per_particle = 2.0 * sim->n_contacts() / sim->n_particles();
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(total) * n, benchmark::Counter::kIsRate);
  state.counters["particle_steps_per_s_per_thread"] = benchmark::Counter(
      static_cast<double>(total) * n / threads, benchmark::Counter::kIsRate);
  state.counters["particle_steps_per_cpu_s"] = static_cast<double>(total) * n / cpu;
  state.counters["coordination"] = contacts_per_particle;
  state.counters["steps_per_list_build"] =
      static_cast<double>(total) /
      std::max<std::uint64_t>(1, sim->n_neighbour_builds() - builds0);
  state.counters["threads"] = threads;
}

void dense_2d_linear(benchmark::State& s)
{
  run<2>(s, NormalLaw::linear);
}
void dense_3d_linear(benchmark::State& s)
{
  run<3>(s, NormalLaw::linear);
}
void dense_3d_hertz(benchmark::State& s)
{
  run<3>(s, NormalLaw::hertz);
}
} // namespace

BENCHMARK(dense_2d_linear)
    ->Args({20000, 1})
    ->Args({20000, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(dense_3d_linear)
    ->Args({20000, 1})
    ->Args({20000, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(dense_3d_hertz)->Args({20000, 1})->UseRealTime()->Unit(benchmark::kMillisecond);

int main(int argc, char** argv)
{
  // Sleeping (not spinning) OpenMP waits, as in cosserat-dem: see app/cosserat_dem.cc.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr)
  {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
