// Randomized stress test of the material point: a million integrations from
// states and increments far outside the calibrated range (tension, zero,
// huge and tiny stresses, extreme and zero increments, void ratios outside
// the law's limits) must never let a NaN or an infinity leave integrate(),
// and every refusal must say why and ask for a smaller step. The sample
// count is COSSERAT_STRESS_SAMPLES (default 1,000,000), so the sanitizer job
// can run fewer.
#include "material/calibration.h"
#include "material/elastic_law.h"
#include "material/hypoplastic_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace cosserat::material;

namespace
{
unsigned long samples()
{
  const char* v = std::getenv("COSSERAT_STRESS_SAMPLES");
  return v ? std::strtoul(v, nullptr, 10) : 1000000ul;
}

/// A value of any magnitude from 1e-300 to 1e300, either sign, or zero.
double wild(std::mt19937_64& rng)
{
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_real_distribution<double> u(-1.0, 1.0), exponent(-300.0, 300.0);
  switch (kind(rng))
  {
  case 0:
    return 0.0;
  case 1:
    return std::copysign(std::pow(10.0, exponent(rng)), u(rng));
  case 2:
    return 1e12 * u(rng);
  case 3:
    return 1e-12 * u(rng);
  default:
    return 500.0 * u(rng);
  }
}

State random_wild_state(std::mt19937_64& rng)
{
  std::uniform_int_distribution<int> kind(0, 5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  const int k = kind(rng);
  for (auto& x : s.stress)
    x = k == 0 ? 0.0 : k == 1 ? 100.0 * std::abs(u(rng)) /* tension */ : wild(rng);
  for (auto& x : s.couple_stress)
    x = k == 0 ? 0.0 : wild(rng);
  std::uniform_real_distribution<double> e(-0.5, 3.0);
  s.void_ratio = e(rng);
  s.accumulated_deviatoric_strain = std::abs(wild(rng));
  return s;
}

StrainIncrement random_wild_increment(std::mt19937_64& rng)
{
  std::uniform_int_distribution<int> kind(0, 4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  StrainIncrement d;
  const int k = kind(rng);
  const double scale = k == 0 ? 0.0 : k == 1 ? 1e3 : k == 2 ? 1e-15 : k == 3 ? 1.0 : 1e-3;
  for (auto& x : d.strain)
    x = scale * u(rng);
  for (auto& x : d.curvature)
    x = scale * u(rng);
  return d;
}

bool same(const State& a, const State& b)
{
  return a.stress == b.stress && a.couple_stress == b.couple_stress &&
         a.void_ratio == b.void_ratio &&
         a.accumulated_deviatoric_strain == b.accumulated_deviatoric_strain;
}
} // namespace

TEST(MaterialStress, NoNonFiniteValueLeavesIntegrateAndEveryRefusalAsksForASmallerStep)
{
  const HypoplasticConstants normal = calibrate({200.0, 35.0, 10.0, 0.2});
  IntegrationControls few_substeps;
  few_substeps.max_substeps = 4;
  IntegrationControls tiny_pressure;
  tiny_pressure.minimum_pressure = 1e-100;
  std::vector<std::unique_ptr<MaterialLaw>> laws;
  laws.push_back(std::make_unique<MicropolarHypoplasticLaw>(normal, 1.0));
  laws.push_back(std::make_unique<MicropolarHypoplasticLaw>(
      normal, 0.5, VoidRatioDependence{0.8, 0.45, 0.3}));
  laws.push_back(std::make_unique<MicropolarHypoplasticLaw>(normal, 2.0, few_substeps));
  laws.push_back(std::make_unique<MicropolarHypoplasticLaw>(
      normal, 0.2, VoidRatioDependence{0.9, 0.5, 0.5}, tiny_pressure));
  laws.push_back(std::make_unique<MicropolarElasticLaw>(ElasticConstants{}, 0.7));

  std::mt19937_64 rng(20261214);
  const unsigned long n = samples();
  unsigned long non_finite = 0, bad_refusals = 0, refusals = 0, changed_on_failure = 0;
  std::string first_problem;
  for (unsigned long i = 0; i < n; ++i)
  {
    const MaterialLaw& law = *laws[i % laws.size()];
    const State start = random_wild_state(rng);
    const StrainIncrement d = random_wild_increment(rng);
    State end;
    Tangent K;
    const bool with_substeps = (i / laws.size()) % 2 == 1;
    const IntegrationResult r =
        with_substeps ? law.integrate_with_substeps(start, d, end, &K, 1 + i % 7)
                      : law.integrate(start, d, end, &K);
    const bool tangent_finite = is_finite(K);
    // a non-finite start may come back only on a refusal (end = start)
    const bool start_finite = is_finite(start);
    if ((start_finite && !is_finite(end)) || !tangent_finite ||
        !std::isfinite(r.step_factor) || !std::isfinite(r.error_estimate))
    {
      ++non_finite;
      if (first_problem.empty())
        first_problem = "sample " + std::to_string(i) + ", law " + law.name() +
                        ": non-finite value (reason '" + r.message + "')";
    }
    if (!r.ok())
    {
      ++refusals;
      if (!(r.step_factor > 0 && r.step_factor < 1) || std::string(r.message).empty())
      {
        ++bad_refusals;
        if (first_problem.empty())
          first_problem = "sample " + std::to_string(i) + ", law " + law.name() +
                          ": refusal with step factor " + std::to_string(r.step_factor) +
                          ", reason '" + r.message + "'";
      }
      if (!same(start, end))
        ++changed_on_failure;
    }
  }
  std::cout << n << " integrations over " << laws.size() << " laws: " << refusals
            << " refusals, " << non_finite << " with non-finite output, " << bad_refusals
            << " refusals without a step factor < 1 or a reason\n";
  EXPECT_EQ(non_finite, 0u) << first_problem;
  EXPECT_EQ(bad_refusals, 0u) << first_problem;
  EXPECT_EQ(changed_on_failure, 0u) << "a refusal must return the start state";
  // the sample reaches the refusals it is meant to test
  EXPECT_GT(refusals, n / 100);
}
