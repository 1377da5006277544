// Properties of the laws: reduction to eq. 3.27, rate independence,
// objectivity, Cosserat coupling, accuracy of large increments, and the
// treatment of zero and tensile mean stress.
#include "material/calibration.h"
#include "material/elastic_law.h"
#include "material/hypoplastic_law.h"
#include "tests/testing/random_states.h"

#include <gtest/gtest.h>

using namespace cosserat::material;
using cosserat::testing::random_increment;
using cosserat::testing::random_state;

namespace
{
const HypoplasticConstants normal = calibrate({200.0, 35.0, 10.0, 0.2});
using M3 = std::array<std::array<double, 3>, 3>;

/// Eq. 3.27 on full 3x3 tensors, integrated by RK4 with many substeps: an
/// implementation independent of the law's.
M3 classical_update(const HypoplasticConstants& c, M3 T, const M3& D, int n)
{
  auto rate = [&](const M3& S)
  {
    double trT = 0, trD = 0, TD = 0, DD = 0;
    for (int i = 0; i < 3; ++i)
    {
      trT += S[i][i];
      trD += D[i][i];
      for (int j = 0; j < 3; ++j)
      {
        TD += S[i][j] * D[j][i];
        DD += D[i][j] * D[i][j];
      }
    }
    M3 R{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
      {
        const double Tstar = S[i][j] - (i == j ? trT / 3 : 0.0);
        R[i][j] = c.C1 * trT * D[i][j] + c.C2 * trD * S[i][j] +
                  c.C3 * TD / trT * S[i][j] + c.C4 * std::sqrt(DD) * (S[i][j] + Tstar);
      }
    return R;
  };
  const double h = 1.0 / n;
  auto axpy = [](const M3& a, double s, const M3& b)
  {
    M3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        r[i][j] = a[i][j] + s * b[i][j];
    return r;
  };
  for (int k = 0; k < n; ++k)
  {
    const M3 k1 = rate(T), k2 = rate(axpy(T, h / 2, k1)), k3 = rate(axpy(T, h / 2, k2)),
             k4 = rate(axpy(T, h, k3));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        T[i][j] += h / 6 * (k1[i][j] + 2 * k2[i][j] + 2 * k3[i][j] + k4[i][j]);
  }
  return T;
}

/// In-plane rotation of the generalized quantities by angle a.
void rotate(double a, std::array<double, 5>& t, std::array<double, 2>& v)
{
  const double c = std::cos(a), s = std::sin(a);
  const double A[2][2] = {{t[0], t[3]}, {t[4], t[1]}}; // [[11, 12], [21, 22]]
  const double Q[2][2] = {{c, -s}, {s, c}};
  double R[2][2] = {};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int m = 0; m < 2; ++m)
          R[i][j] += Q[i][k] * A[k][m] * Q[j][m];
  t[0] = R[0][0], t[3] = R[0][1], t[4] = R[1][0], t[1] = R[1][1];
  v = {c * v[0] - s * v[1], s * v[0] + c * v[1]};
}

/// Largest difference of the (couple stresses / l) scaled components,
/// relative to the largest component of a, b and the optional start state
/// (the law's tolerance is relative to the larger of start and end).
double relative_difference(const State& a, const State& b, double l,
                           const State* start = nullptr)
{
  double d = 0, n = 0;
  const auto ya = a.generalized(), yb = b.generalized();
  for (int i = 0; i < 7; ++i)
  {
    const double w = i < 5 ? 1.0 : 1.0 / l;
    d = std::max(d, w * std::abs(ya[i] - yb[i]));
    n = std::max({n, w * std::abs(ya[i]), w * std::abs(yb[i])});
    if (start)
      n = std::max(n, w * std::abs(start->generalized()[i]));
  }
  return d / n;
}
} // namespace

IntegrationControls tight(double tolerance)
{
  IntegrationControls c;
  c.tolerance = tolerance;
  return c;
}

TEST(MicropolarHypoplastic, ReducesToClassicalLawWithoutCurvature)
{
  std::mt19937 rng(5);
  const MicropolarHypoplasticLaw law(normal, 1.0, tight(1e-9));
  for (int s = 0; s < 20; ++s)
  {
    State start = random_state(rng, 1.0);
    start.stress[4] = start.stress[3]; // symmetric stress
    start.couple_stress = {0, 0};
    StrainIncrement inc = random_increment(rng, 2e-3, 1.0);
    inc.strain[4] = inc.strain[3]; // symmetric strain, no relative rotation
    inc.curvature = {0, 0};
    State end;
    ASSERT_TRUE(law.integrate(start, inc, end, nullptr).ok());

    const M3 T0 = {{{start.stress[0], start.stress[3], 0},
                    {start.stress[3], start.stress[1], 0},
                    {0, 0, start.stress[2]}}};
    const M3 D = {{{inc.strain[0], inc.strain[3], 0},
                   {inc.strain[3], inc.strain[1], 0},
                   {0, 0, inc.strain[2]}}};
    const M3 T1 = classical_update(normal, T0, D, 400);
    double scale = 0;
    for (int i = 0; i < 3; ++i)
      scale = std::max({scale, std::abs(T1[i][i]), std::abs(T0[i][i])});
    EXPECT_NEAR(end.stress[0], T1[0][0], 1e-6 * scale);
    EXPECT_NEAR(end.stress[1], T1[1][1], 1e-6 * scale);
    EXPECT_NEAR(end.stress[2], T1[2][2], 1e-6 * scale);
    EXPECT_NEAR(end.stress[3], T1[0][1], 1e-6 * scale);
    EXPECT_NEAR(end.stress[4], T1[1][0], 1e-6 * scale);
    EXPECT_EQ(end.couple_stress[0], 0.0);
    EXPECT_EQ(end.couple_stress[1], 0.0);
  }
}

TEST(MicropolarHypoplastic, RelativeRotationCouplesToTheSkewStress)
{
  const MicropolarHypoplasticLaw law(normal, 1.0);
  State start;
  start.stress = {-150, -100, -100, 0, 0};
  Tangent K;
  State end;
  law.integrate(start, StrainIncrement{}, end, &K);
  // a skew strain increment (dE12 = -dE21) must change T12 - T21
  const double skew_stiffness = (K(3, 3) - K(3, 4)) - (K(4, 3) - K(4, 4));
  EXPECT_GT(skew_stiffness, 0.1 * K(0, 0));
}

TEST(MicropolarHypoplastic, TheStateAtTheEndOfAPathDoesNotDependOnHowFinelyItIsCut)
{
  std::mt19937 rng(9);
  for (double l : {0.2, 1.0})
  {
    const MicropolarHypoplasticLaw law(normal, l, tight(1e-7));
    for (int s = 0; s < 5; ++s)
    {
      const State start = random_state(rng, l);
      // a two-leg path: axial compression, then a random direction
      StrainIncrement leg1;
      leg1.strain = {{-0.01, 0.002, 0.002, 0, 0}};
      const StrainIncrement leg2 = random_increment(rng, 0.01, l);
      auto follow = [&](int n)
      {
        State st = start;
        for (const auto& leg : {leg1, leg2})
          for (int k = 0; k < n; ++k)
          {
            StrainIncrement piece;
            for (unsigned int j = 0; j < n_generalized; ++j)
              piece[j] = leg[j] / n;
            State next;
            const auto r = law.integrate(st, piece, next, nullptr);
            EXPECT_TRUE(r.ok()) << r.message;
            st = next;
          }
        return st;
      };
      const State coarse = follow(5), fine = follow(500);
      EXPECT_LT(relative_difference(coarse, fine, l), 1e-5);
      EXPECT_NEAR(coarse.void_ratio, fine.void_ratio, 1e-12);
      // and the path did change the state
      EXPECT_GT(relative_difference(coarse, start, l), 0.05);
    }
  }
}

TEST(MicropolarHypoplastic, RotatingTheStateAndTheIncrementRotatesTheResult)
{
  std::mt19937 rng(13);
  const double l = 0.6;
  const MicropolarHypoplasticLaw law(normal, l);
  for (int s = 0; s < 20; ++s)
  {
    const State start = random_state(rng, l);
    const StrainIncrement inc = random_increment(rng, 3e-3, l, true);
    const double angle = 0.3 + 0.25 * s;
    State end, rstart = start, rend_expected, rend;
    StrainIncrement rinc = inc;
    ASSERT_TRUE(law.integrate(start, inc, end, nullptr).ok());
    rotate(angle, rstart.stress, rstart.couple_stress);
    rotate(angle, rinc.strain, rinc.curvature);
    ASSERT_TRUE(law.integrate(rstart, rinc, rend, nullptr).ok());
    rend_expected = end;
    rotate(angle, rend_expected.stress, rend_expected.couple_stress);
    EXPECT_LT(relative_difference(rend, rend_expected, l), 1e-12);
  }
}

TEST(MicropolarHypoplastic, LargeIncrementsAreAccurateOrRefused)
{
  for (double tolerance : {1e-4, 1e-6})
  {
    std::mt19937 rng(17);
    const double l = 0.5;
    const IntegrationControls controls = tight(tolerance);
    const MicropolarHypoplasticLaw law(normal, l, controls);
    const MicropolarHypoplasticLaw reference_law(normal, l, tight(1e-10));
    unsigned int accepted = 0;
    for (int s = 0; s < 100; ++s)
    {
      const State start = random_state(rng, l);
      const StrainIncrement inc = random_increment(rng, 1e-2, l);
      State end;
      const auto r = law.integrate(start, inc, end, nullptr);
      if (!r.ok())
      {
        EXPECT_LT(r.step_factor, 1.0);
        EXPECT_EQ(end.stress, start.stress);
        continue;
      }
      ++accepted;
      EXPECT_LE(r.error_estimate, controls.tolerance);
      // reference: the same straight increment in 200 pieces
      State ref = start;
      bool ok = true;
      for (int k = 0; k < 200 && ok; ++k)
      {
        StrainIncrement piece;
        for (unsigned int j = 0; j < n_generalized; ++j)
          piece[j] = inc[j] / 200;
        State next;
        ok = reference_law.integrate(ref, piece, next, nullptr).ok();
        ref = next;
      }
      if (ok)
      {
        EXPECT_LT(relative_difference(end, ref, l, &start), 2 * controls.tolerance);
      }
    }
    EXPECT_GT(accepted, 50u);
  }
}

TEST(MicropolarHypoplastic, ZeroAndTensileMeanStressNeverGiveNaN)
{
  const MicropolarHypoplasticLaw law(normal, 1.0);
  std::vector<State> starts(4);
  starts[0].stress = {0, 0, 0, 0, 0};
  starts[1].stress = {10, 5, 5, 1, 1};
  starts[2].stress = {-1e-9, 1e-9, -1e-9, 0, 0};
  starts[3].stress = {-1, -1, -1, 0, 0};
  StrainIncrement extension;
  extension.strain = {0.05, 0.05, 0.05, 0, 0};
  StrainIncrement nan_inc;
  nan_inc.strain[0] = std::numeric_limits<double>::quiet_NaN();
  for (const auto& start : starts)
    for (const auto& inc : {StrainIncrement{}, extension, nan_inc})
    {
      State end;
      Tangent K;
      const auto r = law.integrate(start, inc, end, &K);
      for (double x : end.generalized())
        EXPECT_TRUE(std::isfinite(x));
      for (unsigned int i = 0; i < n_generalized; ++i)
        for (unsigned int j = 0; j < n_generalized; ++j)
          EXPECT_TRUE(std::isfinite(K(i, j)));
      if (!r.ok())
      {
        EXPECT_LT(r.step_factor, 1.0);
        EXPECT_GT(std::string(r.message).size(), 10u);
        EXPECT_EQ(end.stress, start.stress);
      }
    }
  // a compressive start driven into tension is refused, not clipped
  State end;
  const auto r = law.integrate(starts[3], extension, end, nullptr);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(end.stress, starts[3].stress);
  // the start state with zero mean stress is refused even for a zero increment
  EXPECT_FALSE(law.integrate(starts[0], StrainIncrement{}, end, nullptr).ok());
}

TEST(MicropolarHypoplastic, VoidRatioEvolvesWithEq432AndScalesTheC4Terms)
{
  const VoidRatioDependence vr{0.8, 0.5, 0.4};
  const MicropolarHypoplasticLaw dense(normal, 1.0, vr);
  State start;
  start.stress = {-100, -100, -100, 0, 0};
  start.void_ratio = 0.55;
  StrainIncrement inc;
  inc.strain = {-1e-3, 2e-4, 2e-4, 0, 0};
  State end;
  ASSERT_TRUE(dense.integrate(start, inc, end, nullptr).ok());
  EXPECT_NEAR(end.void_ratio, (1 + 0.55) * std::exp(-6e-4) - 1, 1e-14);
  // at e = e_c the factor is 1, so law (b) equals law (a)
  const MicropolarHypoplasticLaw plain(normal, 1.0);
  State at_critical = start, e_a, e_b;
  at_critical.void_ratio = 0.8;
  StrainIncrement shear;
  shear.strain = {0, 0, 0, 1e-7, 1e-7}; // isochoric: e stays at e_c
  ASSERT_TRUE(dense.integrate(at_critical, shear, e_b, nullptr).ok());
  ASSERT_TRUE(plain.integrate(at_critical, shear, e_a, nullptr).ok());
  EXPECT_LT(relative_difference(e_a, e_b, 1.0), 1e-12);
  // denser: smaller C4 factor, so a different stress
  State e_dense;
  at_critical.void_ratio = 0.5;
  ASSERT_TRUE(dense.integrate(at_critical, inc, e_dense, nullptr).ok());
  ASSERT_TRUE(plain.integrate(at_critical, inc, e_a, nullptr).ok());
  EXPECT_GT(relative_difference(e_a, e_dense, 1.0), 1e-4);
}

TEST(MicropolarElastic, EqualsEqs436And437)
{
  const double lambda = 3000, mu = 8000, mu_c = 2000, l = 0.7;
  const MicropolarElasticLaw law({lambda, mu, mu_c}, l);
  std::mt19937 rng(21);
  for (int s = 0; s < 10; ++s)
  {
    State start = random_state(rng, l);
    const StrainIncrement inc = random_increment(rng, 1e-3, l);
    State end;
    ASSERT_TRUE(law.integrate(start, inc, end, nullptr).ok());
    // full 3x3 tensors: E with E13 = E23 = 0, C with C31 = k1, C32 = k2
    double E[3][3] = {{inc.strain[0], inc.strain[3], 0},
                      {inc.strain[4], inc.strain[1], 0},
                      {0, 0, inc.strain[2]}};
    double C[3][3] = {{0, 0, 0}, {0, 0, 0}, {inc.curvature[0], inc.curvature[1], 0}};
    double T[3][3], M[3][3];
    const double trE = E[0][0] + E[1][1] + E[2][2];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
      {
        T[i][j] = lambda * trE * (i == j) + mu * (E[i][j] + E[j][i]) +
                  mu_c * (E[i][j] - E[j][i]);
        M[i][j] = l * l * (mu * (C[i][j] + C[j][i]) + mu_c * (C[i][j] - C[j][i]));
      }
    EXPECT_NEAR(end.stress[0] - start.stress[0], T[0][0], 1e-9);
    EXPECT_NEAR(end.stress[1] - start.stress[1], T[1][1], 1e-9);
    EXPECT_NEAR(end.stress[2] - start.stress[2], T[2][2], 1e-9);
    EXPECT_NEAR(end.stress[3] - start.stress[3], T[0][1], 1e-9);
    EXPECT_NEAR(end.stress[4] - start.stress[4], T[1][0], 1e-9);
    EXPECT_NEAR(end.couple_stress[0] - start.couple_stress[0], M[2][0], 1e-9);
    EXPECT_NEAR(end.couple_stress[1] - start.couple_stress[1], M[2][1], 1e-9);
  }
}
