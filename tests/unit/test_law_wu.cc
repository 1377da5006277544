// The micropolar Wu law (eqs. 3.24, 4.38-4.40) and its triaxial
// calibration: exact tangent, zero increment, reduction to eq. 3.24, the
// full-tensor form of eqs. 4.39-4.40, the link to law (a) at C4 = -C3, the
// calibration conditions in the rate law, an element test against law (a),
// and the non-finite guard.
#include "material/calibration.h"
#include "material/hypoplastic_law.h"
#include "material/wu_calibration.h"
#include "material/wu_law.h"
#include "tests/testing/random_states.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace cosserat::material;
using cosserat::testing::random_increment;
using cosserat::testing::random_state;

namespace
{
constexpr double pi = 3.14159265358979323846;
using Vec7 = std::array<double, 7>;
using M3 = std::array<std::array<double, 3>, 3>;

const TriaxialQuantities defaults{200.0, 35.0, 10.0, 0.2};

M3 mul(const M3& a, const M3& b)
{
  M3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        c[i][j] += a[i][k] * b[k][j];
  return c;
}
double trace(const M3& a)
{
  return a[0][0] + a[1][1] + a[2][2];
}
double dot(const M3& a, const M3& b) // a:b
{
  double s = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      s += a[i][j] * b[i][j];
  return s;
}
M3 lin(double x, const M3& a, double y, const M3& b)
{
  M3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[i][j] = x * a[i][j] + y * b[i][j];
  return c;
}
const M3 identity = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

/// 3x3 tensor of the five stress-like components.
M3 tensor(const Vec7& y)
{
  return {{{y[0], y[3], 0}, {y[4], y[1], 0}, {0, 0, y[2]}}};
}
/// Skew tensor of (y5, y6) = (M31, M32) or (k1, k2), normalised so that
/// W:W' = y5 y5' + y6 y6' (the P and N of law (a)).
M3 skew(const Vec7& y)
{
  const double s = 1.0 / std::sqrt(2.0);
  return {{{0, 0, -s * y[5]}, {0, 0, -s * y[6]}, {s * y[5], s * y[6], 0}}};
}

Vec7 increment_vector(const StrainIncrement& d)
{
  Vec7 v;
  for (unsigned int i = 0; i < 7; ++i)
    v[i] = d[i];
  return v;
}

/// Eq. 3.24 on full 3x3 tensors, written out independently of the law.
M3 wu_324(const WuConstants& c, const M3& T, const M3& D)
{
  const double trT = trace(T);
  const double nD = std::sqrt(dot(D, D));
  const M3 Ts = lin(1.0, T, -trT / 3.0, identity);
  const M3 T2 = mul(T, T), Ts2 = mul(Ts, Ts);
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r[i][j] = c.C1 * trT * D[i][j] + c.C2 * trace(mul(T, D)) / trT * T[i][j] +
                c.C3 * T2[i][j] / trT * nD + c.C4 * Ts2[i][j] / trT * nD;
  return r;
}

/// Eqs. 4.39-4.40 on full 3x3 tensors (T, D symmetric; M, K skew), mapped
/// back to the seven components; also returns the largest symmetric part of
/// M-rate and skew part of T-rate found.
Vec7 wu_439_440(const WuConstants& c, double l, const Vec7& y, const Vec7& d,
                double& asymmetry)
{
  const M3 T = tensor(y), M = skew(y), D = tensor(d), K = skew(d);
  const double trT = trace(T);
  const double N = std::sqrt(dot(D, D) + l * l * dot(K, K));
  const double c2 = (trace(mul(T, D)) - trace(mul(M, K))) / trT;
  const M3 Ts = lin(1.0, T, -trT / 3.0, identity);
  const M3 M2 = mul(M, M);
  const M3 q3 = lin(1.0, mul(T, T), -1.0 / (l * l), M2);
  const M3 q4 = lin(1.0, mul(Ts, Ts), -1.0 / (l * l), M2);
  const M3 x3 = lin(1.0, mul(T, M), 1.0, mul(M, T));
  const M3 x4 = lin(1.0, mul(Ts, M), 1.0, mul(M, Ts));
  M3 Tr{}, Mr{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
    {
      Tr[i][j] = c.C1 * trT * D[i][j] + c.C2 * c2 * T[i][j] +
                 (c.C3 * q3[i][j] + c.C4 * q4[i][j]) / trT * N;
      Mr[i][j] = c.C1 * l * l * trT * K[i][j] + c.C2 * c2 * M[i][j] +
                 (c.C3 * x3[i][j] + c.C4 * x4[i][j]) / trT * N;
    }
  asymmetry = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      asymmetry = std::max(
          {asymmetry, std::abs(Tr[i][j] - Tr[j][i]), std::abs(Mr[i][j] + Mr[j][i])});
  const double s = std::sqrt(2.0);
  return {Tr[0][0],
          Tr[1][1],
          Tr[2][2],
          Tr[0][1],
          Tr[1][0],
          (Mr[2][0] - Mr[0][2]) / s,
          (Mr[2][1] - Mr[1][2]) / s};
}

double max_abs(const Vec7& v)
{
  double m = 0;
  for (double x : v)
    m = std::max(m, std::abs(x));
  return m;
}

/// Relative error of the tangent against central differences of
/// integrate(); couple rows and curvature columns scaled by 1/l.
struct FdResult
{
  double max_relative_error = 0;
  unsigned int checked = 0, skipped = 0, refused = 0;
};

FdResult fd_check(const MaterialLaw& law, std::mt19937& rng, double magnitude,
                  unsigned int samples, bool plane_strain)
{
  const double l = law.internal_length();
  FdResult out;
  for (unsigned int s = 0; s < samples; ++s)
  {
    const State start = random_state(rng, l);
    const StrainIncrement inc = random_increment(rng, magnitude, l, plane_strain);
    State end;
    Tangent K;
    const auto r = law.integrate(start, inc, end, &K);
    if (!r.ok())
    {
      // not admissible: the mean stress reaches tension within the increment
      EXPECT_LT(r.step_factor, 1.0);
      ++out.refused;
      continue;
    }
    double size = 0;
    for (unsigned int j = 0; j < n_generalized; ++j)
      size = std::max(size, std::abs(inc[j]) * (j < n_stress ? 1.0 : l));
    // central differences at h and h/2, extrapolated: error O(h^4)
    bool same_substeps = true;
    auto central = [&](unsigned int j, double h)
    {
      StrainIncrement plus = inc, minus = inc;
      plus[j] += h;
      minus[j] -= h;
      State ep, em;
      const auto rp = law.integrate(start, plus, ep, nullptr);
      const auto rm = law.integrate(start, minus, em, nullptr);
      same_substeps = same_substeps && rp.ok() && rm.ok() &&
                      rp.n_substeps == r.n_substeps && rm.n_substeps == r.n_substeps;
      const auto yp = ep.generalized(), ym = em.generalized();
      Vec7 d;
      for (unsigned int i = 0; i < n_generalized; ++i)
        d[i] = (yp[i] - ym[i]) / (2 * h);
      return d;
    };
    Tangent Kfd;
    for (unsigned int j = 0; j < n_generalized; ++j)
    {
      const double h = 1e-3 * size * (j < n_stress ? 1.0 : 1.0 / l);
      const Vec7 d1 = central(j, h), d2 = central(j, 0.5 * h);
      for (unsigned int i = 0; i < n_generalized; ++i)
        Kfd(i, j) = (4.0 * d2[i] - d1[i]) / 3.0;
    }
    if (!same_substeps)
    {
      ++out.skipped; // the substep count changed inside the stencil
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

/// Generalized stress rate of the Wu law for principal T and D (3D
/// diagonal), through the law's own rate().
Vec7 principal_wu_rate(const MicropolarWuLaw& law, const std::array<double, 3>& T,
                       const std::array<double, 3>& D)
{
  StrainIncrement d;
  d.strain = {D[0], D[1], D[2], 0, 0};
  Vec7 r;
  law.rate({T[0], T[1], T[2], 0, 0, 0, 0}, d, r);
  return r;
}

/// Lateral strain rate ratio n = -eps3_rate/eps1_rate that keeps the
/// lateral stress stationary at principal stress (s1, sc, sc) under
/// compressive eps1_rate, solved in the rate law by bisection on [lo, hi].
double stationary_lateral_ratio(const MicropolarWuLaw& law, double s1, double sc,
                                double lo, double hi)
{
  auto f = [&](double n) { return principal_wu_rate(law, {s1, sc, sc}, {-1, n, n})[1]; };
  double flo = f(lo);
  EXPECT_LT(flo * f(hi), 0.0) << "no sign change of the lateral rate in [" << lo << ", "
                              << hi << "]";
  for (int it = 0; it < 200; ++it)
  {
    const double mid = 0.5 * (lo + hi);
    const double fm = f(mid);
    if ((fm < 0) == (flo < 0))
    {
      lo = mid;
      flo = fm;
    }
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

/// One row of an element test.
struct PathRow
{
  double eps1, eps_v, sigma1, sigma_lateral, sigma33;
};

/// Drained compression of one point from the isotropic state sigma_c:
/// eps11 driven in steps of d_eps to eps_end; T22 (and T33 in the triaxial
/// test) held at sigma_c by Newton on the lateral strain increments with the
/// law's consistent tangent; eps33 = 0 in plane strain. Shear and curvature
/// increments zero.
std::vector<PathRow> compression_path(const MaterialLaw& law, double sigma_c,
                                      double eps_end, double d_eps, bool plane_strain)
{
  State s;
  s.stress = {sigma_c, sigma_c, sigma_c, 0, 0};
  std::vector<PathRow> rows = {{0, 0, sigma_c, sigma_c, sigma_c}};
  const unsigned int n = static_cast<unsigned int>(std::lround(eps_end / d_eps));
  const int n_lat = plane_strain ? 1 : 2;
  double eps[3] = {0, 0, 0};
  double lateral_guess = -0.2 * d_eps;
  for (unsigned int step = 0; step < n; ++step)
  {
    StrainIncrement d;
    d.strain[0] = d_eps;
    d.strain[1] = lateral_guess;
    d.strain[2] = plane_strain ? 0.0 : lateral_guess;
    State end;
    bool converged = false;
    for (int it = 0; it < 30 && !converged; ++it)
    {
      Tangent K;
      const auto r = law.integrate(s, d, end, &K);
      if (!r.ok())
      {
        ADD_FAILURE() << "step " << step << ": " << r.message;
        return rows;
      }
      const double r1 = end.stress[1] - sigma_c, r2 = end.stress[2] - sigma_c;
      converged = std::abs(r1) < 1e-9 * std::abs(sigma_c) &&
                  (plane_strain || std::abs(r2) < 1e-9 * std::abs(sigma_c));
      if (converged)
        break;
      if (n_lat == 1)
        d.strain[1] -= r1 / K(1, 1);
      else
      {
        const double a = K(1, 1), b = K(1, 2), c = K(2, 1), e = K(2, 2);
        const double det = a * e - b * c;
        d.strain[1] -= (e * r1 - b * r2) / det;
        d.strain[2] -= (a * r2 - c * r1) / det;
      }
    }
    EXPECT_TRUE(converged) << "mixed control did not converge at step " << step;
    s = end;
    for (int i = 0; i < 3; ++i)
      eps[i] += d.strain[i];
    lateral_guess = d.strain[1];
    rows.push_back(
        {eps[0], eps[0] + eps[1] + eps[2], s.stress[0], s.stress[1], s.stress[2]});
  }
  return rows;
}

/// rate() of either law.
void rate_of(const MaterialLaw& law, const Vec7& y, const StrainIncrement& d, Vec7& r)
{
  if (const auto* w = dynamic_cast<const MicropolarWuLaw*>(&law))
    w->rate(y, d, r);
  else
    dynamic_cast<const MicropolarHypoplasticLaw&>(law).rate(y, 0.6, d, r);
}

double peak_ratio(const std::vector<PathRow>& rows, double* at = nullptr)
{
  double best = 0;
  for (const auto& r : rows)
    if (r.sigma1 / r.sigma_lateral > best)
    {
      best = r.sigma1 / r.sigma_lateral;
      if (at)
        *at = r.eps1;
    }
  return best;
}
} // namespace

// ---------------------------------------------------------------------------
// The rate law

TEST(MicropolarWu, ReducesToEq324WithoutCurvatureAndCoupleStress)
{
  const WuConstants c = calibrate_wu(defaults);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double l : {0.2, 1.0})
  {
    const MicropolarWuLaw law(c, l);
    for (int sample = 0; sample < 50; ++sample)
    {
      // symmetric stress and strain rate, E33 != 0 as in a triaxial test
      State s = random_state(rng, l);
      s.stress[4] = s.stress[3];
      s.couple_stress = {0, 0};
      StrainIncrement d = random_increment(rng, 1.0, l);
      d.strain[4] = d.strain[3];
      d.curvature = {0, 0};
      const M3 ref = wu_324(c, tensor(s.generalized()), tensor(increment_vector(d)));
      const Vec7 ref7 = {ref[0][0], ref[1][1], ref[2][2], ref[0][1], ref[1][0], 0, 0};
      // the rate itself
      Vec7 rate;
      law.rate(s.generalized(), d, rate);
      const double scale = max_abs(ref7);
      for (int i = 0; i < 7; ++i)
        EXPECT_NEAR(rate[i], ref7[i], 1e-12 * scale) << "component " << i;
      // and the generalized stress rate from tiny steps of integrate(): the
      // first-order difference has an error of about h |F|/|T| ~ 1e-4 at
      // h = 1e-7, so two steps h and h/2 are extrapolated (error O(h^2))
      const double h = 1e-7;
      auto step_rate = [&](double hh)
      {
        StrainIncrement dh = d;
        for (unsigned int i = 0; i < 7; ++i)
          dh[i] *= hh;
        State end;
        EXPECT_TRUE(law.integrate(s, dh, end, nullptr).ok());
        const auto y0 = s.generalized(), y1 = end.generalized();
        Vec7 r;
        for (int i = 0; i < 7; ++i)
          r[i] = (y1[i] - y0[i]) / hh;
        return r;
      };
      const Vec7 r1 = step_rate(h), r2 = step_rate(0.5 * h);
      for (int i = 0; i < 7; ++i)
        EXPECT_NEAR(2.0 * r2[i] - r1[i], ref7[i], 1e-7 * scale) << "component " << i;
    }
  }
}

TEST(MicropolarWu, EqualsEqs439And440OnFullTensors)
{
  // T and D symmetric as the seed assumes, any couple stress and curvature
  const WuConstants c{-40.0, -300.0, -500.0, 700.0};
  std::mt19937 rng(11);
  for (double l : {0.3, 1.0, 2.5})
  {
    const MicropolarWuLaw law(c, l);
    for (int sample = 0; sample < 50; ++sample)
    {
      State s = random_state(rng, l);
      s.stress[4] = s.stress[3];
      StrainIncrement d = random_increment(rng, 1.0, l);
      d.strain[4] = d.strain[3];
      double asymmetry = 0;
      const Vec7 ref = wu_439_440(c, l, s.generalized(), increment_vector(d), asymmetry);
      Vec7 rate;
      law.rate(s.generalized(), d, rate);
      const double scale = std::max(max_abs(ref), 1.0);
      EXPECT_LT(asymmetry, 1e-11 * scale) << "T-rate symmetric, M-rate skew (seed 4.40)";
      for (int i = 0; i < 7; ++i)
        EXPECT_NEAR(rate[i], ref[i], 1e-12 * scale * (i < 5 ? 1.0 : l))
            << "component " << i << ", l = " << l;
      // the couple stress matters: without it the couple rows differ
      State s0 = s;
      s0.couple_stress = {0, 0};
      Vec7 rate0;
      law.rate(s0.generalized(), d, rate0);
      EXPECT_GT(std::abs(rate0[0] - rate[0]) + std::abs(rate0[5] - rate[5]),
                1e-6 * scale);
    }
  }
}

TEST(MicropolarWu, WithC4EqualMinusC3IsLawAWithConstantsC1ZeroC2C3Over3)
{
  // eqs. 3.25-3.26: C3 = -C4 merges the quadratic terms into ||D|| (T + T*);
  // the M^2 terms of 4.39 cancel and those of 4.40 give 2 N m as in 4.29
  const WuConstants w{-60.0, -450.0, -620.0, 620.0};
  const HypoplasticConstants a{w.C1, 0.0, w.C2, w.C3 / 3.0};
  std::mt19937 rng(5);
  for (double l : {0.5, 2.0})
  {
    const MicropolarWuLaw wu(w, l);
    const MicropolarHypoplasticLaw hyp(a, l);
    double worst = 0;
    for (int sample = 0; sample < 40; ++sample)
    {
      const State s = random_state(rng, l); // non-symmetric T, couple stresses
      const StrainIncrement d = random_increment(rng, 3e-3, l);
      State e1, e2;
      Tangent K1, K2;
      const auto r1 = wu.integrate(s, d, e1, &K1);
      const auto r2 = hyp.integrate(s, d, e2, &K2);
      ASSERT_TRUE(r1.ok() && r2.ok());
      EXPECT_EQ(r1.n_substeps, r2.n_substeps);
      const auto y1 = e1.generalized(), y2 = e2.generalized();
      const double scale = max_abs(s.generalized());
      for (int i = 0; i < 7; ++i)
        worst = std::max(worst, std::abs(y1[i] - y2[i]) / scale);
      double kscale = 0;
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j)
          kscale = std::max(kscale, std::abs(K2(i, j)));
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j)
          EXPECT_NEAR(K1(i, j), K2(i, j), 1e-10 * kscale);
    }
    EXPECT_LT(worst, 1e-12);
  }
}

TEST(MicropolarWu, ObjectiveUnderInPlaneRotations)
{
  const MicropolarWuLaw law(calibrate_wu(defaults), 0.8);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> angle(0.0, 2 * pi);
  for (int sample = 0; sample < 30; ++sample)
  {
    const State s = random_state(rng, 0.8); // non-symmetric T
    const StrainIncrement d = random_increment(rng, 1.0, 0.8);
    const double a = angle(rng), co = std::cos(a), si = std::sin(a);
    // rotate the in-plane block of a 5-component tensor and the (., .) vector
    auto rotate = [&](const Vec7& y)
    {
      const double A[2][2] = {{y[0], y[3]}, {y[4], y[1]}};
      const double Q[2][2] = {{co, -si}, {si, co}};
      double B[2][2] = {};
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int k = 0; k < 2; ++k)
            for (int m = 0; m < 2; ++m)
              B[i][j] += Q[i][k] * A[k][m] * Q[j][m];
      return Vec7{B[0][0],
                  B[1][1],
                  y[2],
                  B[0][1],
                  B[1][0],
                  co * y[5] - si * y[6],
                  si * y[5] + co * y[6]};
    };
    const Vec7 y = s.generalized(), dv = increment_vector(d);
    const Vec7 yr = rotate(y), dvr = rotate(dv);
    StrainIncrement dr;
    for (unsigned int i = 0; i < 7; ++i)
      dr[i] = dvr[i];
    Vec7 rate, rate_r;
    law.rate(y, d, rate);
    law.rate(yr, dr, rate_r);
    const Vec7 expected = rotate(rate);
    for (int i = 0; i < 7; ++i)
      EXPECT_NEAR(rate_r[i], expected[i], 1e-10 * max_abs(rate));
  }
}

// ---------------------------------------------------------------------------
// Tangent, zero increment, refusals

class WuTangentTest : public ::testing::TestWithParam<double>
{
};

TEST_P(WuTangentTest, AgreesWithCentralDifferences)
{
  std::mt19937 rng(42);
  const WuConstants c = calibrate_wu(defaults);
  double worst = 0;
  unsigned int checked = 0, skipped = 0, refused = 0;
  for (double l : {0.1, 1.0, 2.0})
    for (bool plane_strain : {false, true})
    {
      const MicropolarWuLaw law(c, l);
      const auto r = fd_check(law, rng, GetParam(), 40, plane_strain);
      EXPECT_LT(r.max_relative_error, 1e-6) << "l = " << l;
      worst = std::max(worst, r.max_relative_error);
      checked += r.checked;
      skipped += r.skipped;
      refused += r.refused;
    }
  std::cout << "Wu tangent, increments of " << GetParam() << ": " << checked
            << " checked, largest relative error against central differences " << worst
            << " (" << skipped << " skipped for a substep change, " << refused
            << " increments refused)\n";
  // at 1e-2 about a third of the random increments take the random states
  // (stress ratios up to 3) into tension; the smaller ones are all admissible
  EXPECT_GE(checked, GetParam() < 5e-3 ? 220u : 100u);
  EXPECT_LE(skipped, 12u);
}

INSTANTIATE_TEST_SUITE_P(IncrementSizes, WuTangentTest,
                         ::testing::Values(1e-6, 1e-4, 1e-3, 1e-2));

TEST(MicropolarWu, FrozenSubstepTangentIsExact)
{
  // integrate_with_substeps with a fixed count: one RK4 pass whose exact
  // derivative is returned; compare with central differences of that pass
  const MicropolarWuLaw law(calibrate_wu(defaults), 0.7);
  std::mt19937 rng(23);
  for (int sample = 0; sample < 20; ++sample)
  {
    const State s = random_state(rng, 0.7);
    const StrainIncrement d = random_increment(rng, 2e-3, 0.7);
    State end;
    Tangent K;
    const auto r = law.integrate_with_substeps(s, d, end, &K, 6);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r.n_substeps, 6u);
    double err = 0, ref = 0;
    for (unsigned int j = 0; j < 7; ++j)
    {
      const double h = 1e-7 * (j < 5 ? 1.0 : 1.0 / 0.7);
      StrainIncrement p = d, m = d;
      p[j] += h;
      m[j] -= h;
      State ep, em;
      ASSERT_EQ(law.integrate_with_substeps(s, p, ep, nullptr, 6).n_substeps, 6u);
      ASSERT_EQ(law.integrate_with_substeps(s, m, em, nullptr, 6).n_substeps, 6u);
      const auto yp = ep.generalized(), ym = em.generalized();
      for (unsigned int i = 0; i < 7; ++i)
      {
        const double w = (i < 5 ? 1.0 : 1.0 / 0.7) * (j < 5 ? 1.0 : 0.7);
        err = std::max(err, w * std::abs((yp[i] - ym[i]) / (2 * h) - K(i, j)));
        ref = std::max(ref, w * std::abs(K(i, j)));
      }
    }
    EXPECT_LT(err / ref, 1e-6);
  }
}

TEST(MicropolarWu, ZeroIncrementLeavesTheStateAndGivesTheLinearPart)
{
  const WuConstants c = calibrate_wu(defaults);
  const double l = 0.6;
  const MicropolarWuLaw law(c, l);
  std::mt19937 rng(9);
  for (int sample = 0; sample < 20; ++sample)
  {
    State s = random_state(rng, l);
    s.accumulated_deviatoric_strain = 0.01;
    State end;
    Tangent K;
    const auto r = law.integrate(s, StrainIncrement{}, end, &K);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(end.stress, s.stress);
    EXPECT_EQ(end.couple_stress, s.couple_stress);
    EXPECT_EQ(end.void_ratio, s.void_ratio);
    EXPECT_EQ(end.accumulated_deviatoric_strain, s.accumulated_deviatoric_strain);
    // linear part: C1 trT (identity, l^2 on the curvature) + C2 Y (x) Y / trT
    const auto y = s.generalized();
    const double trT = y[0] + y[1] + y[2];
    double ref = 0;
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j)
      {
        const double expected = (i == j ? c.C1 * trT * (i < 5 ? 1.0 : l * l) : 0.0) +
                                c.C2 * y[i] * y[j] / trT;
        ref = std::max(ref, std::abs(expected));
        EXPECT_NEAR(K(i, j), expected, 1e-10 * std::abs(c.C1 * trT));
      }
    // and it is the limit of the central difference of the update at zero;
    // the |h| of N leaves an O(h) term there, removed by extrapolation
    for (unsigned int j = 0; j < 7; ++j)
    {
      auto central = [&](double h)
      {
        StrainIncrement p, m;
        p[j] = h;
        m[j] = -h;
        State ep, em;
        law.integrate(s, p, ep, nullptr);
        law.integrate(s, m, em, nullptr);
        const auto yp = ep.generalized(), ym = em.generalized();
        Vec7 cd;
        for (unsigned int i = 0; i < 7; ++i)
          cd[i] = (yp[i] - ym[i]) / (2 * h);
        return cd;
      };
      const double h = 1e-7 * (j < 5 ? 1.0 : 1.0 / l);
      const Vec7 c1 = central(h), c2 = central(0.5 * h);
      for (unsigned int i = 0; i < 7; ++i)
        EXPECT_NEAR(2.0 * c2[i] - c1[i], K(i, j), 1e-7 * ref);
    }
  }
}

TEST(MicropolarWu, NoNonFiniteValueLeavesIntegrate)
{
  const MicropolarWuLaw law(calibrate_wu(defaults), 1.0);
  IntegrationControls few;
  few.max_substeps = 4;
  const MicropolarWuLaw law_few(calibrate_wu(defaults), 0.3, few);
  std::mt19937_64 rng(20261215);
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_real_distribution<double> u(-1.0, 1.0), exponent(-300.0, 300.0);
  auto wild = [&]()
  {
    switch (kind(rng))
    {
    case 0:
      return 0.0;
    case 1:
      return std::copysign(std::pow(10.0, exponent(rng)), u(rng));
    case 2:
      return 1e12 * u(rng);
    default:
      return 500.0 * u(rng);
    }
  };
  unsigned long refusals = 0, problems = 0;
  const unsigned long n = 200000;
  for (unsigned long i = 0; i < n; ++i)
  {
    State s;
    for (auto& x : s.stress)
      x = wild();
    for (auto& x : s.couple_stress)
      x = wild();
    StrainIncrement d;
    const double scale = std::pow(10.0, 6.0 * u(rng) - 3.0);
    for (unsigned int k = 0; k < 7; ++k)
      d[k] = scale * u(rng);
    const MicropolarWuLaw& L = i % 2 ? law : law_few;
    State end;
    Tangent K;
    const auto r = i % 3 ? L.integrate(s, d, end, &K)
                         : L.integrate_with_substeps(s, d, end, &K, 1 + i % 5);
    if (!is_finite(end) || !is_finite(K) || !std::isfinite(r.error_estimate))
      ++problems;
    if (!r.ok())
    {
      ++refusals;
      if (!(r.step_factor < 1) || std::string(r.message).empty() ||
          end.stress != s.stress || end.couple_stress != s.couple_stress)
        ++problems;
    }
  }
  std::cout << n << " wild integrations of the Wu law: " << refusals << " refusals, "
            << problems << " problems\n";
  EXPECT_EQ(problems, 0u);
  EXPECT_GT(refusals, n / 100);
}

// ---------------------------------------------------------------------------
// Calibration

TEST(WuCalibration, DefaultQuantitiesGiveTheseConstants)
{
  const WuConstants c = calibrate_wu(defaults);
  std::cout << std::setprecision(8) << "Wu constants for 200/35/10/0.2: C1 = " << c.C1
            << ", C2 = " << c.C2 << ", C3 = " << c.C3 << ", C4 = " << c.C4 << "\n";
  // C1 follows from the start conditions alone: 3 (1 + nu) C1 = -E_i/|sigma_c|
  EXPECT_NEAR(c.C1, -200.0 / 3.6, 1e-10);
  EXPECT_LT(c.C1, 0.0);
}

TEST(WuCalibration, StartAndFailureStatesInTheRateLaw)
{
  // Grid of quantities; each test state is inserted into the law's rate()
  // (not into the calibration's equations).
  double worst = 0;
  int n = 0;
  for (double k : {90.0, 200.0, 600.0})
    for (double phi : {25.0, 35.0, 42.0})
      for (double psi : {-5.0, 0.0, 10.0, 20.0})
        for (double nu : {0.0, 0.2, 0.35})
        {
          const TriaxialQuantities q{k, phi, psi, nu};
          const WuConstants c = calibrate_wu(q);
          const MicropolarWuLaw law(c, 1.0);
          const double sc = -100.0;
          // start: slope E_i and the Poisson ratio for which sigma3 stays put
          const Vec7 start = principal_wu_rate(law, {sc, sc, sc}, {-1.0, nu, nu});
          EXPECT_NEAR(start[0] / -1.0, k * 100.0, 1e-9 * k * 100.0);
          EXPECT_NEAR(start[1], 0.0, 1e-9 * k * 100.0);
          const double nu_found = stationary_lateral_ratio(law, sc, sc, -0.2, 0.49);
          EXPECT_NEAR(nu_found, nu, 1e-9);
          // failure: sigma1 = R_f sigma_c, the lateral rate that keeps sigma3
          // gives tan psi = eps_v_rate/|eps1_rate| and a stationary sigma1
          const double R = failure_stress_ratio(phi);
          const double nf = stationary_lateral_ratio(law, R * sc, sc, 0.0, 2.0);
          EXPECT_NEAR(2.0 * nf - 1.0, std::tan(psi * pi / 180.0), 1e-9);
          const Vec7 fail = principal_wu_rate(law, {R * sc, sc, sc}, {-1.0, nf, nf});
          EXPECT_NEAR(fail[0], 0.0, 1e-9 * k * 100.0);
          worst = std::max(
              {worst, std::abs(fail[0]) / (k * 100.0), std::abs(start[1]) / (k * 100.0)});
          ++n;
        }
  std::cout << n << " calibrations: largest scaled residual in the rate law " << worst
            << "\n";
}

TEST(WuCalibration, ResidualsDetectAOnePercentErrorInC3)
{
  WuConstants c = calibrate_wu(defaults);
  c.C3 *= 1.01;
  const MicropolarWuLaw law(c, 1.0);
  const double R = failure_stress_ratio(35.0);
  const double nf = 0.5 * (1.0 + std::tan(10.0 * pi / 180.0));
  const Vec7 fail = principal_wu_rate(law, {-R, -1.0, -1.0}, {-1.0, nf, nf});
  EXPECT_GT(std::abs(fail[0]) / 200.0, 1e-3);
}

TEST(WuCalibration, RefusesImpossibleQuantitiesNamingThem)
{
  auto message = [](const TriaxialQuantities& q)
  {
    try
    {
      calibrate_wu(q);
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({-5, 35, 10, 0.2}).find("stiffness ratio"), std::string::npos);
  EXPECT_NE(message({200, 90, 10, 0.2}).find("friction angle phi = 90"),
            std::string::npos);
  EXPECT_NE(message({200, 90, 10, 0.2}).find("(0, 90)"), std::string::npos);
  EXPECT_NE(message({200, 35, -90, 0.2}).find("dilatancy angle"), std::string::npos);
  EXPECT_NE(message({200, 35, 10, 0.5}).find("[0, 0.5)"), std::string::npos);
  EXPECT_NE(message({200, 35, 10, std::nan("")}).find("Poisson ratio"),
            std::string::npos);
  EXPECT_EQ(message(defaults), "");
}

TEST(WuCalibration, RefusesQuantitiesWhereTheConditionsAreSingular)
{
  // For psi = 10 deg, nu = 0.2 the reduced determinant is positive at
  // phi = 5 deg (R_f < 2), negative at 35 deg and positive again at 85 deg:
  // the conditions are singular at one angle in each interval.
  auto det = [](double phi) { return wu_calibration_determinant({200, phi, 10, 0.2}); };
  ASSERT_GT(det(5.0), 0.0);
  ASSERT_LT(det(35.0), 0.0);
  ASSERT_GT(det(85.0), 0.0);
  for (auto [lo, hi] : {std::pair{5.0, 35.0}, {35.0, 85.0}})
  {
    const bool lo_positive = det(lo) > 0;
    for (int it = 0; it < 200; ++it)
    {
      const double mid = 0.5 * (lo + hi);
      ((det(mid) > 0) == lo_positive ? lo : hi) = mid;
    }
    try
    {
      calibrate_wu({200, lo, 10, 0.2});
      ADD_FAILURE() << "no refusal at the singular phi = " << lo;
    }
    catch (const std::invalid_argument& e)
    {
      EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
    }
    std::cout << std::setprecision(8) << "Wu calibration singular at phi = " << lo
              << " deg (psi 10 deg, nu 0.2)\n";
  }
}

// ---------------------------------------------------------------------------
// Element test against law (a), both calibrated from the same quantities

TEST(WuCalibration, TriaxialLimitIsStationaryInTheRateLaw)
{
  for (const TriaxialQuantities& q : {defaults, TriaxialQuantities{200, 35, 10, 0.0},
                                      TriaxialQuantities{90, 30, 5, 0.3}})
  {
    const WuConstants c = calibrate_wu(q);
    const WuTriaxialLimit lim = wu_triaxial_limit(c);
    ASSERT_TRUE(lim.found);
    const MicropolarWuLaw law(c, 1.0);
    const double n = lim.lateral_ratio;
    const Vec7 r = principal_wu_rate(law, {-lim.stress_ratio, -1, -1}, {-1, n, n});
    EXPECT_NEAR(r[0], 0.0, 1e-8 * q.stiffness_ratio);
    EXPECT_NEAR(r[1], 0.0, 1e-8 * q.stiffness_ratio);
    std::cout << std::setprecision(6) << "Wu, " << q.stiffness_ratio << "/"
              << q.friction_angle << "/" << q.dilatancy_angle << "/" << q.poisson_ratio
              << ": triaxial path stationary at sigma1/sigma3 = " << lim.stress_ratio
              << " (R_f = " << failure_stress_ratio(q.friction_angle)
              << "), psi = " << lim.dilatancy_angle << " deg\n";
  }
}

TEST(WuElementTest, TriaxialCompressionAgainstLawA)
{
  const double sc = -100.0;
  for (const TriaxialQuantities& q : {defaults, TriaxialQuantities{200, 35, 10, 0.0}})
  {
    const double R = failure_stress_ratio(q.friction_angle);
    const MicropolarHypoplasticLaw law_a(calibrate(q), 1.0);
    const WuConstants cw = calibrate_wu(q);
    const MicropolarWuLaw law_c(cw, 1.0);
    const WuTriaxialLimit lim = wu_triaxial_limit(cw);
    ASSERT_TRUE(lim.found);
    for (const MaterialLaw* law : {static_cast<const MaterialLaw*>(&law_a),
                                   static_cast<const MaterialLaw*>(&law_c)})
    {
      // initial slope and Poisson ratio from one small increment
      const auto first = compression_path(*law, sc, -1e-6, -1e-6, false);
      const double E = (first.back().sigma1 - sc) / first.back().eps1;
      const double nu =
          -(first.back().eps_v - first.back().eps1) / 2.0 / first.back().eps1;
      const auto rows = compression_path(*law, sc, -1.0, -2e-4, false);
      double at = 0;
      const double peak = peak_ratio(rows, &at);
      const auto& end = rows.back();
      const auto& before = rows[rows.size() - 51];
      const double dilatancy = (end.eps_v - before.eps_v) / (end.eps1 - before.eps1);
      std::cout << std::setprecision(6) << law->name() << ", triaxial compression "
                << q.stiffness_ratio << "/" << q.friction_angle << "/"
                << q.dilatancy_angle << "/" << q.poisson_ratio
                << ": E_i/|sigma_c| = " << E / 100.0 << ", nu_i = " << nu
                << ", peak sigma1/sigma3 = " << peak << " at eps1 = " << at
                << ", at eps1 = -1: " << end.sigma1 / sc
                << ", d eps_v/d eps1 = " << dilatancy << " (R_f = " << R << ")\n";
      EXPECT_NEAR(E, q.stiffness_ratio * 100.0, 0.005 * q.stiffness_ratio * 100.0);
      EXPECT_NEAR(nu, q.poisson_ratio, 1e-4);
      // the path ends at a stationary state with a peak ratio
      EXPECT_NEAR(peak, end.sigma1 / sc, 1e-6 * peak);
      EXPECT_LT(std::abs(end.sigma1 - before.sigma1), 1e-6 * std::abs(end.sigma1));
      if (law == &law_a)
      {
        EXPECT_NEAR(peak, R, 1e-3 * R);
        EXPECT_NEAR(dilatancy, -std::tan(q.dilatancy_angle * pi / 180.0), 1e-3);
      }
      else
      {
        // the Wu law stops at the first stationary state of its triaxial path
        EXPECT_NEAR(peak, lim.stress_ratio, 1e-5 * R);
        EXPECT_NEAR(dilatancy, -std::tan(lim.dilatancy_angle * pi / 180.0), 1e-4);
        if (q.poisson_ratio == 0.0)
          EXPECT_NEAR(peak, R, 1e-4 * R); // here that is the calibrated one
        else
          EXPECT_LT(peak, 0.97 * R); // here it is not (docs/theory.md, law (d))
      }
    }
  }
}

TEST(WuElementTest, PlaneStrainCompressionOfBothLaws)
{
  // Reported figures: the triaxial calibration does not fix the plane-strain
  // response, which differs between the two laws.
  const MicropolarHypoplasticLaw law_a(calibrate(defaults), 1.0);
  const MicropolarWuLaw law_c(calibrate_wu(defaults), 1.0);
  const double sc = -100.0;
  for (const MaterialLaw* law :
       {static_cast<const MaterialLaw*>(&law_a), static_cast<const MaterialLaw*>(&law_c)})
  {
    const auto first = compression_path(*law, sc, -1e-6, -1e-6, true);
    const double E = (first.back().sigma1 - sc) / first.back().eps1;
    const auto rows = compression_path(*law, sc, -0.3, -1e-4, true);
    double at = 0;
    const double peak = peak_ratio(rows, &at);
    const auto& end = rows.back();
    const auto& before = rows[rows.size() - 101];
    std::cout << std::setprecision(6) << law->name()
              << ", plane-strain compression 200/35/10/0.2: initial slope/|sigma_c| = "
              << E / 100.0 << ", peak sigma1/sigma2 = " << peak << " at eps1 = " << at
              << ", at eps1 = -0.3: " << end.sigma1 / sc << " (change over the last 1 %: "
              << (end.sigma1 - before.sigma1) / before.sigma1
              << "), sigma33/sigma2 = " << end.sigma33 / sc << "\n";
    EXPECT_GT(peak, 1.5);
    // the initial slope is the rate law's at the isotropic state with the
    // in-plane lateral rate that keeps sigma2 (bisection of sigma2_rate = 0)
    auto lateral = [&](double n)
    {
      StrainIncrement d;
      d.strain = {-1.0, n, 0.0, 0.0, 0.0};
      Vec7 r;
      rate_of(*law, {sc, sc, sc, 0, 0, 0, 0}, d, r);
      return r;
    };
    double lo = 0.0, hi = 1.0;
    ASSERT_LT(lateral(lo)[1] * lateral(hi)[1], 0.0);
    for (int it = 0; it < 100; ++it)
    {
      const double mid = 0.5 * (lo + hi);
      ((lateral(mid)[1] < 0) == (lateral(lo)[1] < 0) ? lo : hi) = mid;
    }
    EXPECT_NEAR(E, -lateral(lo)[0], 1e-4 * std::abs(E));
  }
}
