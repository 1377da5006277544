// One integrate-with-tangent call of the micropolar hypoplastic law (a) at
// strain increments of about 1e-4 and 1e-3, over a pool of random states.
#include "material/calibration.h"
#include "material/hypoplastic_law.h"
#include "tests/testing/random_states.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

using namespace cosserat::material;

namespace
{
void integrate_with_tangent(benchmark::State& bench, bool void_ratio)
{
  const double magnitude = static_cast<double>(bench.range(0)) * 1e-5;
  const double l = 0.5;
  const auto C = calibrate({200.0, 35.0, 10.0, 0.2});
  IntegrationControls controls;
  controls.tolerance = std::pow(10.0, -static_cast<double>(bench.range(1)));
  const MicropolarHypoplasticLaw law_a(C, l, controls);
  const MicropolarHypoplasticLaw law_b(C, l, VoidRatioDependence{0.8, 0.5, 0.4},
                                       controls);
  const MaterialLaw& law = void_ratio ? static_cast<const MaterialLaw&>(law_b) : law_a;
  std::mt19937 rng(1);
  std::vector<State> states;
  std::vector<StrainIncrement> increments;
  for (int i = 0; i < 1024; ++i)
  {
    states.push_back(cosserat::testing::random_state(rng, l));
    increments.push_back(cosserat::testing::random_increment(rng, magnitude, l, true));
  }
  std::size_t i = 0;
  double substeps = 0, calls = 0;
  for (auto _ : bench)
  {
    State end;
    Tangent K;
    const auto r = law.integrate(states[i], increments[i], end, &K);
    benchmark::DoNotOptimize(K);
    substeps += r.n_substeps;
    calls += 1;
    i = (i + 1) & 1023;
  }
  bench.counters["mean_substeps"] = substeps / calls;
  bench.SetLabel("|dE| = " + std::to_string(magnitude) + ", tolerance 1e-" +
                 std::to_string(bench.range(1)));
}

void law_a(benchmark::State& s)
{
  integrate_with_tangent(s, false);
}
void law_b(benchmark::State& s)
{
  integrate_with_tangent(s, true);
}
} // namespace

// arguments: increment size in units of 1e-5, tolerance exponent
BENCHMARK(law_a)->ArgsProduct({{10, 100, 1000}, {4, 5, 6}});
BENCHMARK(law_b)->ArgsProduct({{10, 100}, {6}});
BENCHMARK_MAIN();
