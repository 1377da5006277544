// Path following on a problem with a known snap-back: a softening spring
// f_s(e) = k e exp(-e/e0) in series with a chain of elastic springs of
// total stiffness k_e, the far end displaced by lambda U. With
// k exp(-2) > k_e the end displacement u = x + f_s(x)/k_e (x the softening
// spring's elongation) has a maximum and a minimum along the path: a
// snap-back that displacement control cannot pass. The same
// solve_bordered() and StepController as the FE solver trace it.
#include "solver/bordered_newton.h"
#include "solver/step_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

namespace
{
using namespace cosserat::solver;

struct SpringChain
{
  // nodes 0 (fixed), 1..m+1; node m+1 is prescribed: u = lambda U
  double k = 1.0, e0 = 1.0, k_e = 0.05, U = 12.0;
  unsigned int m = 4; // elastic springs
  std::vector<double> x, x_committed, a, b, base, dir, grad;
  double lam = 0, lam_committed = 0, lam_base = 0, dlam_dir = 0;
  std::vector<std::vector<double>> K; // over free nodes 1..m
  std::vector<double> r, f_lambda;

  /// The softening spring unloads along its secant below the largest
  /// elongation it has reached (a damaging spring), instead of back along
  /// its curve.
  bool irreversible = false;
  double e_reached = 0; ///< largest committed elongation of the softening spring

  SpringChain() : x(m + 2, 0.0), x_committed(m + 2, 0.0) {}
  explicit SpringChain(unsigned int springs)
      : m(springs), x(m + 2, 0.0), x_committed(m + 2, 0.0)
  {
  }

  double curve(double e) const { return k * e * std::exp(-e / e0); }
  double soft_force(double e) const
  {
    return irreversible && e < e_reached ? curve(e_reached) / e_reached * e : curve(e);
  }
  double soft_slope(double e) const
  {
    return irreversible && e < e_reached ? curve(e_reached) / e_reached
                                         : k * (1.0 - e / e0) * std::exp(-e / e0);
  }
  /// Stress power of the step over the springs whose elongation increment
  /// is at least half the largest: LoadingProgramme's branch criterion
  /// (CosseratSolver::active_zone_power) on the chain.
  double active_zone_power() const
  {
    double largest = 0;
    for (unsigned int j = 0; j <= m; ++j)
      largest = std::max(
          largest, std::abs((x[j + 1] - x[j]) - (x_committed[j + 1] - x_committed[j])));
    double power = 0;
    for (unsigned int j = 0; j <= m; ++j)
    {
      const double de = (x[j + 1] - x[j]) - (x_committed[j + 1] - x_committed[j]);
      if (std::abs(de) >= 0.5 * largest)
        power += force(j, x[j + 1] - x[j]) * de;
    }
    return power;
  }
  /// The alignment of the step with the previous one (the other criterion).
  double alignment() const
  {
    double s = 0;
    for (unsigned int i = 0; i < m + 2; ++i)
      s += grad[i] * previous_increment[i];
    return s / previous_path;
  }
  double spring_stiffness(unsigned int j) const { return j == 0 ? 0.0 : m * k_e; }
  double force(unsigned int j, double e) const
  {
    return j == 0 ? soft_force(e) : spring_stiffness(j) * e;
  }
  double slope(unsigned int j, double e) const
  {
    return j == 0 ? soft_slope(e) : spring_stiffness(j);
  }

  Evaluation evaluate()
  {
    x[m + 1] = lam * U;
    const unsigned int n = m; // free nodes 1..m
    K.assign(n, std::vector<double>(n, 0.0));
    std::vector<double> fint(m + 2, 0.0);
    r.assign(n, 0.0);
    f_lambda.assign(n, 0.0);
    grad.assign(m + 2, 0.0);
    Evaluation e;
    double fint_norm = 0;
    for (unsigned int j = 0; j <= m; ++j) // spring j between nodes j and j+1
    {
      const double elong = x[j + 1] - x[j];
      const double f = force(j, elong), s = slope(j, elong);
      fint[j] -= f;
      fint[j + 1] += f;
      auto add = [&](unsigned int row, unsigned int col, double v)
      {
        if (row >= 1 && row <= m && col >= 1 && col <= m)
          K[row - 1][col - 1] += v;
        if (row >= 1 && row <= m && col == m + 1)
          f_lambda[row - 1] -= v * U; // -K_fD dU/dlambda
      };
      add(j, j, s);
      add(j, j + 1, -s);
      add(j + 1, j, -s);
      add(j + 1, j + 1, s);
      const double de = elong - (x_committed[j + 1] - x_committed[j]);
      e.path += std::abs(de);
      const double sign = de > 0 ? 1.0 : (de < 0 ? -1.0 : 0.0);
      grad[j] -= sign;
      grad[j + 1] += sign;
    }
    double rn = 0;
    for (unsigned int i = 1; i <= m; ++i)
    {
      r[i - 1] = -fint[i];
      rn += r[i - 1] * r[i - 1];
    }
    for (double f : fint)
      fint_norm += f * f;
    e.force = std::sqrt(rn) / (std::sqrt(fint_norm) + 1e-300);
    return e;
  }

  double lambda() const { return lam; }

  std::vector<double> solve_dense(std::vector<std::vector<double>> A,
                                  std::vector<double> y) const
  {
    const unsigned int n = y.size();
    for (unsigned int c = 0; c < n; ++c)
    {
      unsigned int p = c;
      for (unsigned int i = c + 1; i < n; ++i)
        if (std::abs(A[i][c]) > std::abs(A[p][c]))
          p = i;
      std::swap(A[c], A[p]);
      std::swap(y[c], y[p]);
      for (unsigned int i = c + 1; i < n; ++i)
      {
        const double f = A[i][c] / A[c][c];
        for (unsigned int j = c; j < n; ++j)
          A[i][j] -= f * A[c][j];
        y[i] -= f * y[c];
      }
    }
    for (int i = n - 1; i >= 0; --i)
    {
      for (unsigned int j = i + 1; j < n; ++j)
        y[i] -= A[i][j] * y[j];
      y[i] /= A[i][i];
    }
    return y;
  }

  LinearSolveResult solve(bool need_b)
  {
    const auto sa = solve_dense(K, r);
    a.assign(m + 2, 0.0);
    b.assign(m + 2, 0.0);
    for (unsigned int i = 1; i <= m; ++i)
      a[i] = sa[i - 1];
    if (need_b)
    {
      const auto sb = solve_dense(K, f_lambda);
      for (unsigned int i = 1; i <= m; ++i)
        b[i] = sb[i - 1];
      b[m + 1] = U; // the prescribed node follows lambda
    }
    LinearSolveResult res;
    for (double v : a)
      res.ok = res.ok && std::isfinite(v);
    for (double v : b)
      res.ok = res.ok && std::isfinite(v);
    return res;
  }

  double dot(const std::vector<double>& u, const std::vector<double>& v) const
  {
    double s = 0;
    for (std::size_t i = 0; i < u.size(); ++i)
      s += u[i] * v[i];
    return s;
  }
  std::vector<double> normal, origin;
  double plane_value = 0;
  void fix_plane(double path)
  {
    normal = grad;
    origin = x;
    origin[m + 1] = lam * U;
    plane_value = path;
  }
  double plane_measure() const
  {
    double s = plane_value;
    for (unsigned int i = 0; i < m + 2; ++i)
      s += normal[i] * ((i == m + 1 ? lam * U : x[i]) - origin[i]);
    return s;
  }
  double gradient_dot_a() const { return dot(normal, a); }
  double gradient_dot_b() const { return dot(normal, b); }
  void start_correction(double dlambda)
  {
    base = x;
    base[m + 1] = lam * U;
    dir.assign(m + 2, 0.0);
    for (unsigned int i = 0; i < m + 2; ++i)
      dir[i] = a[i] + dlambda * b[i];
    lam_base = lam;
    dlam_dir = dlambda;
  }
  void set_step_length(double alpha)
  {
    for (unsigned int i = 0; i < m + 2; ++i)
      x[i] = base[i] + alpha * dir[i];
    lam = lam_base + alpha * dlam_dir;
  }
  double relative_correction(double alpha) const
  {
    double d = 0, inc = 0;
    for (unsigned int i = 0; i < m + 2; ++i)
    {
      d += dir[i] * dir[i];
      inc += (x[i] - x_committed[i]) * (x[i] - x_committed[i]);
    }
    return alpha * std::sqrt(d) / std::max(std::sqrt(inc), 1e-300);
  }

  // host side: predictor, commit, revert
  std::vector<double> previous_increment = std::vector<double>(m + 2, 0.0);
  double previous_dlambda = 0, previous_path = 0;
  bool have_previous = false;
  void predict(const StepTarget& t)
  {
    double s = 0;
    if (have_previous)
      s = t.kind == ControlKind::path ? t.path_increment / previous_path
                                      : (t.lambda - lam_committed) / previous_dlambda;
    if (!(std::abs(s) <= 4))
      s = 0;
    for (unsigned int i = 0; i < m + 2; ++i)
      x[i] = x_committed[i] + s * previous_increment[i];
    lam = lam_committed + s * previous_dlambda;
  }
  void commit(double path)
  {
    for (unsigned int i = 0; i < m + 2; ++i)
      previous_increment[i] = x[i] - x_committed[i];
    previous_dlambda = lam - lam_committed;
    previous_path = path;
    have_previous = true;
    e_reached = std::max(e_reached, x[1] - x[0]);
    x_committed = x;
    lam_committed = lam;
  }
  void revert()
  {
    x = x_committed;
    lam = lam_committed;
  }
  double end_force() const { return soft_force(x[1]); }
  /// the analytic end displacement at soft elongation e
  double analytic_end(double e) const { return e + curve(e) / k_e; }
};

struct Traced
{
  std::vector<double> x, u_end, force;
  StopReason reason = StopReason::none;
};

Traced trace(bool path_following, bool stop_at_residual)
{
  SpringChain chain;
  StepControllerSettings s;
  s.initial_increment = 0.005;
  s.maximum_increment = 0.01;
  s.minimum_increment = 1e-7;
  s.path_following = path_following;
  s.stop_at_residual_state = stop_at_residual;
  s.residual_stiffness_ratio = 0.02;
  s.residual_interval = 0.1;
  StepController control(s);
  control.start(0.0);
  NewtonSettings ns;
  ns.force_tolerance = 1e-10;
  ns.moment_tolerance = 1;
  ns.path_tolerance = 1e-10;
  Traced t;
  std::ostringstream log;
  for (int guard = 0; guard < 5000 && control.stop_reason() == StopReason::none; ++guard)
  {
    const StepTarget target = control.next();
    chain.predict(target);
    NewtonOutcome out = solve_bordered(chain, target, ns, log);
    if (out.converged && target.kind == ControlKind::path && chain.lam > 1.0 &&
        !control.overshoot_allowed())
    {
      chain.revert();
      control.overshoot();
      continue;
    }
    if (!out.converged)
    {
      chain.revert();
      if (!control.rejected(out))
        break;
      continue;
    }
    chain.commit(out.path);
    // generalized load: end force times dU/dlambda
    control.accepted(out, chain.lam, chain.end_force() * chain.U, out.path);
    t.x.push_back(chain.x[1]);
    t.u_end.push_back(chain.lam * chain.U);
    t.force.push_back(chain.end_force());
  }
  t.reason = control.stop_reason();
  return t;
}

/// Root of f on [lo, hi] by bisection.
template <class F>
double bisect(F f, double lo, double hi)
{
  for (int i = 0; i < 200; ++i)
  {
    const double mid = 0.5 * (lo + hi);
    (f(lo) < 0) == (f(mid) < 0) ? lo = mid : hi = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(PathFollowing, TracesTheSnapBackOfASofteningSpringInSeries)
{
  const SpringChain ref;
  // turning points of u(x): 1 + f_s'(x)/k_e = 0
  auto du = [&](double e) { return 1.0 + ref.soft_slope(e) / ref.k_e; };
  const double x_max = bisect(du, 1.0, 2.0), x_min = bisect(du, 2.0, 8.0);
  const double u_max = ref.analytic_end(x_max), u_min = ref.analytic_end(x_min);
  ASSERT_GT(u_max, u_min + 2.0); // a real snap-back

  const Traced t = trace(true, false);
  ASSERT_EQ(t.reason, StopReason::target_reached);
  ASSERT_GT(t.x.size(), 20u);
  EXPECT_NEAR(t.u_end.back(), ref.U, 1e-12);
  double seen_max = -1, seen_min_after = 1e9;
  bool passed_max = false;
  for (std::size_t i = 0; i < t.x.size(); ++i)
  {
    // every converged point lies on the analytic path
    EXPECT_NEAR(t.u_end[i], ref.analytic_end(t.x[i]), 1e-8 * ref.U) << "point " << i;
    // the branch never turns back: the softening spring keeps extending
    if (i > 0)
    {
      EXPECT_GT(t.x[i], t.x[i - 1]) << "point " << i;
    }
    if (t.x[i] < x_min)
      seen_max = std::max(seen_max, t.u_end[i]);
    if (t.x[i] > x_max)
      passed_max = true;
    if (passed_max && t.x[i] < x_min + 1.0)
      seen_min_after = std::min(seen_min_after, t.u_end[i]);
  }
  // both turning points are traced: the end displacement goes up to u_max,
  // back down to u_min, and up again to U
  EXPECT_NEAR(seen_max, u_max, 2e-3 * u_max);
  EXPECT_NEAR(seen_min_after, u_min, 2e-3 * u_max);
}

TEST(PathFollowing, TheActiveZonePowerTellsGlobalUnloadingFromTheLoadingBranch)
{
  // a damaging softening spring past the first turning point of the
  // snap-back: from the same state and for the same path increment, Newton
  // can reach the loading branch (the softening spring goes on extending)
  // or global unloading (it unloads along its secant with the others). With
  // 16 elastic springs each takes less than half the softening spring's
  // elongation increment, as the bulk beside a band does.
  SpringChain chain(16);
  chain.irreversible = true;
  const SpringChain curve;
  auto du = [&](double e) { return 1.0 + curve.soft_slope(e) / curve.k_e; };
  const double x_max = bisect(du, 1.0, 2.0);
  // a committed point on the branch, 0.3 past the turning point, and the
  // step that led there
  auto place = [&](SpringChain& c, double e)
  {
    const double f = c.curve(e);
    c.x[0] = 0;
    c.x[1] = e;
    for (unsigned int i = 2; i <= c.m + 1; ++i)
      c.x[i] = e + f / (c.m * c.k_e) * (i - 1);
    c.lam = c.x[c.m + 1] / c.U;
  };
  place(chain, x_max + 0.2);
  chain.commit(0);
  place(chain, x_max + 0.3);
  chain.evaluate();
  double path = 0;
  for (unsigned int j = 0; j <= chain.m; ++j)
    path += std::abs((chain.x[j + 1] - chain.x[j]) -
                     (chain.x_committed[j + 1] - chain.x_committed[j]));
  chain.commit(path);
  const double tau = 0.5 * path;
  NewtonSettings ns;
  ns.force_tolerance = 1e-12;
  ns.moment_tolerance = 1;
  ns.path_tolerance = 1e-12;
  StepTarget target;
  target.kind = ControlKind::path;
  target.path_increment = tau;
  std::ostringstream log;

  // the loading branch, from the extrapolated predictor
  chain.predict(target);
  const NewtonOutcome loading = solve_bordered(chain, target, ns, log);
  ASSERT_TRUE(loading.converged) << loading.reason;
  EXPECT_GT(chain.x[1], chain.x_committed[1]); // the softening spring extends
  EXPECT_GT(chain.alignment(), 0.0);
  EXPECT_GT(chain.active_zone_power(), 0.0);

  // global unloading, from a predictor that shortens every spring
  chain.revert();
  for (unsigned int i = 1; i <= chain.m + 1; ++i)
    chain.x[i] = chain.x_committed[i] * (1 - 0.2 * tau / chain.x_committed[1]);
  chain.lam = chain.x[chain.m + 1] / chain.U;
  const NewtonOutcome unloading = solve_bordered(chain, target, ns, log);
  ASSERT_TRUE(unloading.converged) << unloading.reason;
  EXPECT_LT(chain.x[1], chain.x_committed[1]); // every spring shortens
  EXPECT_LT(chain.lam, chain.lam_committed - 0.01);
  // the alignment with the previous step does not see it: past the turning
  // point the elastic springs carry more of the path than the softening one
  EXPECT_GT(chain.alignment(), 0.0);
  // the power of the active zone does
  EXPECT_LT(chain.active_zone_power(), 0.0);
}

TEST(PathFollowing, DisplacementControlJumpsOverTheSnapBack)
{
  const SpringChain ref;
  auto du = [&](double e) { return 1.0 + ref.soft_slope(e) / ref.k_e; };
  const double x_max = bisect(du, 1.0, 2.0), x_min = bisect(du, 2.0, 8.0);
  const Traced t = trace(false, false);
  ASSERT_FALSE(t.x.empty());
  // no converged point on the snap-back branch, where u decreases
  unsigned int on_branch = 0;
  for (double x : t.x)
    if (x > x_max + 0.2 && x < x_min - 0.2)
      ++on_branch;
  EXPECT_EQ(on_branch, 0u);
  // while path following puts many points there
  const Traced p = trace(true, false);
  unsigned int traced = 0;
  for (double x : p.x)
    if (x > x_max + 0.2 && x < x_min - 0.2)
      ++traced;
  EXPECT_GT(traced, 10u);
}

TEST(PathFollowing, StopsAtTheResidualState)
{
  const Traced t = trace(true, true);
  ASSERT_EQ(t.reason, StopReason::residual_state);
  // in the tail the force has nearly vanished, before the target
  EXPECT_LT(t.u_end.back(), 12.0);
  EXPECT_LT(t.force.back(), 0.05 * 0.3679);
}

TEST(StepController, SwitchesToPathFollowingWhenTheLoadDrops)
{
  StepControllerSettings s;
  s.path_following = true;
  StepController c(s);
  c.start(0.0);
  NewtonOutcome quick;
  quick.iterations = 3;
  c.accepted(quick, 0.01, 1.0, 0.1); // initial slope 100
  EXPECT_FALSE(c.path_active());
  c.accepted(quick, 0.025, 1.5, 0.1); // slope 33: still hardening
  EXPECT_FALSE(c.path_active());
  c.accepted(quick, 0.05, 1.4, 0.2); // softening
  EXPECT_TRUE(c.path_active());
  EXPECT_EQ(c.switch_step(), 3u);
  const StepTarget t = c.next();
  EXPECT_EQ(t.kind, ControlKind::path);
  // the path increment continues at the load increment the next step would
  // take (grown 1.5 x three times, capped by the maximum increment 0.02)
  EXPECT_NEAR(t.path_increment, 0.2 * 0.02 / 0.025, 1e-12);
}
} // namespace
