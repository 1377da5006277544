// The tangent of every law against a central finite difference of the
// discrete update, over randomized states and increments.
#include "material/calibration.h"
#include "material/elastic_law.h"
#include "material/hypoplastic_law.h"
#include "tests/testing/random_states.h"

#include <gtest/gtest.h>

#include <memory>

using namespace cosserat::material;
using cosserat::testing::random_increment;
using cosserat::testing::random_state;

namespace
{
struct FdCheck
{
  double max_relative_error = 0;
  unsigned int checked = 0;
  unsigned int skipped = 0;
};

/// Relative error of the tangent against central differences, with the
/// couple-stress rows and curvature columns scaled by 1/l so all entries
/// are stiffnesses in kPa.
FdCheck check_tangent(const MaterialLaw& law, std::mt19937& rng, double magnitude,
                      unsigned int samples)
{
  const double l = law.internal_length();
  FdCheck out;
  for (unsigned int s = 0; s < samples; ++s)
  {
    const State start = random_state(rng, l);
    const StrainIncrement inc = random_increment(rng, magnitude, l);
    State end;
    Tangent K;
    const auto r = law.integrate(start, inc, end, &K);
    EXPECT_TRUE(r.ok()) << r.message;
    if (!r.ok())
      continue;
    double size = 0;
    for (unsigned int j = 0; j < n_generalized; ++j)
      size = std::max(size, std::abs(inc[j]) * (j < n_stress ? 1.0 : l));
    Tangent Kfd;
    bool same_substeps = true;
    for (unsigned int j = 0; j < n_generalized; ++j)
    {
      const double h = 1e-4 * size * (j < n_stress ? 1.0 : 1.0 / l);
      StrainIncrement plus = inc, minus = inc;
      plus[j] += h;
      minus[j] -= h;
      State ep, em;
      const auto rp = law.integrate(start, plus, ep, nullptr);
      const auto rm = law.integrate(start, minus, em, nullptr);
      same_substeps =
          same_substeps && rp.n_substeps == r.n_substeps && rm.n_substeps == r.n_substeps;
      const auto yp = ep.generalized(), ym = em.generalized();
      for (unsigned int i = 0; i < n_generalized; ++i)
        Kfd(i, j) = (yp[i] - ym[i]) / (2 * h);
    }
    if (!same_substeps)
    {
      ++out.skipped; // the discrete update switched substep count inside the stencil
      continue;
    }
    double err = 0, ref = 0;
    for (unsigned int i = 0; i < n_generalized; ++i)
      for (unsigned int j = 0; j < n_generalized; ++j)
      {
        const double w = (i < n_stress ? 1.0 : 1.0 / l) * (j < n_stress ? 1.0 : 1.0 / l);
        err = std::max(err, w * std::abs(Kfd(i, j) - K(i, j)));
        ref = std::max(ref, w * std::abs(K(i, j)));
      }
    out.max_relative_error = std::max(out.max_relative_error, err / ref);
    ++out.checked;
  }
  return out;
}

const HypoplasticConstants normal = calibrate({200.0, 35.0, 10.0, 0.2});
} // namespace

class TangentTest : public ::testing::TestWithParam<double>
{
};

TEST_P(TangentTest, HypoplasticAgreesWithCentralDifferences)
{
  std::mt19937 rng(42);
  for (double l : {0.1, 1.0, 2.0})
  {
    const MicropolarHypoplasticLaw law(normal, l);
    const auto r = check_tangent(law, rng, GetParam(), 40);
    EXPECT_LT(r.max_relative_error, 1e-6) << "l = " << l;
    EXPECT_LE(r.skipped, 4u);
    EXPECT_GE(r.checked, 36u);
  }
}

TEST_P(TangentTest, VoidRatioHypoplasticAgreesWithCentralDifferences)
{
  std::mt19937 rng(7);
  const MicropolarHypoplasticLaw law(normal, 0.5, VoidRatioDependence{0.8, 0.45, 0.3});
  const auto r = check_tangent(law, rng, GetParam(), 60);
  EXPECT_LT(r.max_relative_error, 1e-6);
  EXPECT_GE(r.checked, 54u);
}

TEST_P(TangentTest, ElasticAgreesWithCentralDifferences)
{
  std::mt19937 rng(3);
  const MicropolarElasticLaw law({3000.0, 8000.0, 2000.0}, 0.7);
  const auto r = check_tangent(law, rng, GetParam(), 20);
  EXPECT_LT(r.max_relative_error, 1e-6);
  EXPECT_EQ(r.checked, 20u);
}

INSTANTIATE_TEST_SUITE_P(IncrementSizes, TangentTest,
                         ::testing::Values(1e-6, 1e-4, 1e-3, 1e-2));

TEST(Tangent, ZeroIncrementGivesTheLinearPartAndLeavesTheStateUnchanged)
{
  std::mt19937 rng(11);
  const double l = 0.8;
  const MicropolarHypoplasticLaw law(normal, l);
  for (int s = 0; s < 20; ++s)
  {
    const State start = random_state(rng, l);
    State end;
    Tangent K;
    const auto r = law.integrate(start, StrainIncrement{}, end, &K);
    ASSERT_TRUE(r.ok());
    for (int i = 0; i < 5; ++i)
      EXPECT_EQ(end.stress[i], start.stress[i]);
    EXPECT_EQ(end.couple_stress[0], start.couple_stress[0]);
    EXPECT_EQ(end.void_ratio, start.void_ratio);
    // the tangent is the linear part L: the central difference at zero,
    // because the nonlinear term is even in the increment
    const double h = 1e-9;
    double kmax = 0;
    for (unsigned int i = 0; i < n_generalized; ++i)
      for (unsigned int j = 0; j < n_generalized; ++j)
        kmax = std::max(kmax, std::abs(K(i, j)));
    for (unsigned int j = 0; j < n_generalized; ++j)
    {
      StrainIncrement plus, minus;
      plus[j] = h;
      minus[j] = -h;
      State ep, em;
      law.integrate(start, plus, ep, nullptr);
      law.integrate(start, minus, em, nullptr);
      const auto yp = ep.generalized(), ym = em.generalized();
      for (unsigned int i = 0; i < n_generalized; ++i)
      {
        ASSERT_TRUE(std::isfinite(K(i, j)));
        EXPECT_NEAR(K(i, j), (yp[i] - ym[i]) / (2 * h), 1e-6 * kmax);
      }
    }
    // the stiffness is positive along an axial compression
    EXPECT_GT(K(0, 0), 0.0);
    EXPECT_GT(K(5, 5), 0.0);
  }
}
