#include "point/strain_path_driver.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cosserat::point
{
using material::n_stress;
using material::State;
using material::StrainIncrement;
using material::Tangent;

namespace
{
using Vec = std::array<double, n_controls>;
using Mat = std::array<std::array<double, n_controls>, n_controls>;

/// d(generalized strain)/d(control strain) and d(control stress)/d(generalized
/// stress): the only non-trivial entries are the 12/21 pair.
constexpr double half = 0.5;

Mat control_tangent(const Tangent& K)
{
  // P: E = P x with E12 = (gamma + rot)/2, E21 = (gamma - rot)/2
  // Q: y = Q Y with tau = (T12 + T21)/2, skew = (T12 - T21)/2
  Mat P{}, Q{};
  for (unsigned int i = 0; i < n_controls; ++i)
    P[i][i] = Q[i][i] = 1.0;
  P[3][3] = half, P[3][4] = half, P[4][3] = half, P[4][4] = -half;
  Q[3][3] = half, Q[3][4] = half, Q[4][3] = half, Q[4][4] = -half;
  Mat KP{}, J{};
  for (unsigned int i = 0; i < n_controls; ++i)
    for (unsigned int j = 0; j < n_controls; ++j)
      for (unsigned int k = 0; k < n_controls; ++k)
        KP[i][j] += K(i, k) * P[k][j];
  for (unsigned int i = 0; i < n_controls; ++i)
    for (unsigned int j = 0; j < n_controls; ++j)
      for (unsigned int k = 0; k < n_controls; ++k)
        J[i][j] += Q[i][k] * KP[k][j];
  return J;
}

/// Solve the m x m system A x = b (Gaussian elimination, partial pivoting).
bool solve(std::vector<std::vector<double>> A, std::vector<double>& b)
{
  const std::size_t m = b.size();
  for (std::size_t k = 0; k < m; ++k)
  {
    std::size_t p = k;
    for (std::size_t i = k + 1; i < m; ++i)
      if (std::abs(A[i][k]) > std::abs(A[p][k]))
        p = i;
    if (!(std::abs(A[p][k]) > 0))
      return false;
    std::swap(A[k], A[p]);
    std::swap(b[k], b[p]);
    for (std::size_t i = k + 1; i < m; ++i)
    {
      const double f = A[i][k] / A[k][k];
      for (std::size_t j = k; j < m; ++j)
        A[i][j] -= f * A[k][j];
      b[i] -= f * b[k];
    }
  }
  for (std::size_t i = m; i-- > 0;)
  {
    for (std::size_t j = i + 1; j < m; ++j)
      b[i] -= A[i][j] * b[j];
    b[i] /= A[i][i];
  }
  return true;
}

struct Point
{
  State state;
  Vec strain{};            // total control strain
  double time = 0;         // pseudo time: increments done, cut ones in part
  unsigned int pieces = 0; // increments done, cut ones each
};

struct IncrementOutcome
{
  bool ok = false;
  /// Why the material point refused the last try (the law's message).
  const char* refusal = nullptr;
  unsigned int substeps = 0;
  unsigned int iterations = 0;
};

/// One increment from @p from to the control targets, solved by Newton on
/// the stress-controlled components. @p guess is the starting increment of
/// the unknown strains.
IncrementOutcome try_increment(const material::MaterialLaw& law, const Point& from,
                               const std::array<bool, n_controls>& stress_controlled,
                               const Vec& target, Vec dx, double dtime,
                               unsigned int stage, Point& to)
{
  material::PointContext where; // one element, one point
  where.time = from.time;
  where.time_increment = dtime;
  where.step = stage;
  where.increment = from.pieces + 1;
  std::vector<unsigned int> unknown;
  for (unsigned int c = 0; c < n_controls; ++c)
    if (stress_controlled[c])
      unknown.push_back(c);
    else
      dx[c] = target[c] - from.strain[c];

  IncrementOutcome out;
  const double stress_scale = [&]
  {
    double s = 1.0;
    for (double t : from.state.stress)
      s = std::max(s, std::abs(t));
    return s;
  }();
  for (unsigned int it = 0; it < 30; ++it)
  {
    Tangent K;
    State end;
    const auto res =
        law.integrate_at(where, from.state, from_control_strain(dx), end, &K, 0);
    if (!res.ok())
    {
      out.refusal = res.message;
      return out;
    }
    out.substeps = res.n_substeps;
    out.iterations = it;
    const Vec y = to_control_stress(end);
    std::vector<double> r(unknown.size());
    double rnorm = 0;
    for (std::size_t a = 0; a < unknown.size(); ++a)
    {
      r[a] = target[unknown[a]] - y[unknown[a]];
      rnorm = std::max(rnorm, std::abs(r[a]));
    }
    if (rnorm <= 1e-10 * stress_scale)
    {
      to.state = end;
      for (unsigned int c = 0; c < n_controls; ++c)
        to.strain[c] = from.strain[c] + dx[c];
      to.time = from.time + dtime;
      to.pieces = from.pieces + 1;
      out.ok = true;
      return out;
    }
    const Mat J = control_tangent(K);
    std::vector<std::vector<double>> A(unknown.size(),
                                       std::vector<double>(unknown.size()));
    for (std::size_t a = 0; a < unknown.size(); ++a)
      for (std::size_t b = 0; b < unknown.size(); ++b)
        A[a][b] = J[unknown[a]][unknown[b]];
    if (!solve(A, r))
      return out;
    for (std::size_t a = 0; a < unknown.size(); ++a)
      dx[unknown[a]] += r[a];
  }
  return out;
}

/// Advance to the targets, halving the increment when it is refused.
IncrementOutcome advance(const material::MaterialLaw& law, const Point& from,
                         const std::array<bool, n_controls>& stress_controlled,
                         const Vec& target, const Vec& guess, double dtime,
                         unsigned int stage, Point& to, unsigned int depth)
{
  auto out = try_increment(law, from, stress_controlled, target, guess, dtime, stage, to);
  if (out.ok || depth >= 12)
    return out;
  // Cut: go half-way (strain and stress targets interpolated), then on.
  const Vec y0 = to_control_stress(from.state);
  Vec mid, half_guess;
  for (unsigned int c = 0; c < n_controls; ++c)
  {
    mid[c] = stress_controlled[c] ? 0.5 * (y0[c] + target[c])
                                  : 0.5 * (from.strain[c] + target[c]);
    half_guess[c] = 0.5 * guess[c];
  }
  Point middle;
  auto first = advance(law, from, stress_controlled, mid, half_guess, 0.5 * dtime, stage,
                       middle, depth + 1);
  if (!first.ok)
    return first;
  auto second = advance(law, middle, stress_controlled, target, half_guess, 0.5 * dtime,
                        stage, to, depth + 1);
  second.substeps += first.substeps;
  second.iterations += first.iterations;
  return second;
}
} // namespace

const std::array<std::string, n_controls>& strain_control_names()
{
  static const std::array<std::string, n_controls> names = {
      {"eps11", "eps22", "eps33", "gamma12", "rot12", "kappa1", "kappa2"}};
  return names;
}

const std::array<std::string, n_controls>& stress_control_names()
{
  static const std::array<std::string, n_controls> names = {
      {"sig11", "sig22", "sig33", "tau12", "skew12", "m31", "m32"}};
  return names;
}

std::array<double, n_controls> to_control_strain(const StrainIncrement& e)
{
  return {{e.strain[0], e.strain[1], e.strain[2], e.strain[3] + e.strain[4],
           e.strain[3] - e.strain[4], e.curvature[0], e.curvature[1]}};
}

StrainIncrement from_control_strain(const std::array<double, n_controls>& x)
{
  StrainIncrement e;
  e.strain = {{x[0], x[1], x[2], 0.5 * (x[3] + x[4]), 0.5 * (x[3] - x[4])}};
  e.curvature = {{x[5], x[6]}};
  return e;
}

std::array<double, n_controls> to_control_stress(const State& s)
{
  const auto& T = s.stress;
  return {{T[0], T[1], T[2], 0.5 * (T[3] + T[4]), 0.5 * (T[3] - T[4]), s.couple_stress[0],
           s.couple_stress[1]}};
}

DerivedQuantities derived_quantities(const ResponseRow& row)
{
  const auto& T = row.state.stress;
  // principal values of the symmetric in-plane part, and T33
  const double c = 0.5 * (T[0] + T[1]);
  const double r = std::hypot(0.5 * (T[0] - T[1]), 0.5 * (T[3] + T[4]));
  const double p1 = c - r, p2 = c + r, p3 = T[2];
  DerivedQuantities d;
  d.eps_axial = row.strain[0];
  d.eps_vol = row.strain[0] + row.strain[1] + row.strain[2];
  d.sigma_1 = std::min({p1, p2, p3});
  d.sigma_3 = std::max({p1, p2, p3});
  d.p = (T[0] + T[1] + T[2]) / 3.0;
  const double s12 = 0.5 * (T[3] + T[4]);
  const double dev = (T[0] - d.p) * (T[0] - d.p) + (T[1] - d.p) * (T[1] - d.p) +
                     (T[2] - d.p) * (T[2] - d.p) + 2.0 * s12 * s12;
  d.q = std::sqrt(1.5 * dev);
  d.stress_ratio = d.sigma_3 != 0.0 ? d.sigma_1 / d.sigma_3 : 0.0;
  return d;
}

std::vector<ResponseRow> run_strain_path(const material::MaterialLaw& law,
                                         const LoadingProgramme& programme,
                                         const ProgressCallback& progress)
{
  auto result = follow_strain_path(law, programme, progress, {});
  if (!result.stop_reason.empty())
    throw StrainPathError(result.stop_reason);
  return std::move(result.rows);
}

StrainPathResult follow_strain_path(const material::MaterialLaw& law,
                                    const LoadingProgramme& programme,
                                    const ProgressCallback& progress,
                                    const std::function<bool()>& stop)
{
  StrainPathResult result;
  unsigned int total = 0;
  for (const auto& s : programme.stages)
    total += std::max(1u, s.n_increments);

  std::vector<ResponseRow>& rows = result.rows;
  rows.reserve(total + 1);
  Point current;
  current.state = programme.initial_state;
  law.initialize_state(current.state);
  rows.push_back({0, 0, current.strain, current.state, 0, 0});

  unsigned int step = 0;
  Vec guess{};
  for (std::size_t si = 0; si < programme.stages.size(); ++si)
  {
    const Stage& stage = programme.stages[si];
    const unsigned int n = std::max(1u, stage.n_increments);
    const Vec x0 = current.strain;
    const Vec y0 = to_control_stress(current.state);
    Vec final_target;
    for (unsigned int c = 0; c < n_controls; ++c)
    {
      const double start = stage.stress_controlled[c] ? y0[c] : x0[c];
      final_target[c] = std::isnan(stage.target[c]) ? start : stage.target[c];
    }
    guess.fill(0.0);
    for (unsigned int k = 1; k <= n; ++k)
    {
      Vec target;
      const double f = static_cast<double>(k) / n;
      for (unsigned int c = 0; c < n_controls; ++c)
      {
        const double start = stage.stress_controlled[c] ? y0[c] : x0[c];
        target[c] = start + f * (final_target[c] - start);
      }
      Point next;
      const auto out = advance(law, current, stage.stress_controlled, target, guess, 1.0,
                               static_cast<unsigned int>(si + 1), next, 0);
      if (!out.ok)
      {
        std::ostringstream msg;
        msg << "the material point could not follow stage " << si + 1 << " ("
            << stage.label << ") at increment " << k << " of " << n
            << ", even after cutting the increment 4096 times ("
            << (out.refusal ? std::string("element 1, point 1: ") + out.refusal
                            : std::string("the mixed control did not converge"))
            << "); the last converged state is at eps11 = " << current.strain[0];
        result.stop_reason = msg.str();
        return result;
      }
      for (unsigned int c = 0; c < n_controls; ++c)
        guess[c] = next.strain[c] - current.strain[c];
      current = next;
      ++step;
      rows.push_back({step, static_cast<unsigned int>(si + 1), current.strain,
                      current.state, out.substeps, out.iterations});
      if (progress)
        progress(step, total);
      if (stop && stop())
      {
        std::ostringstream msg;
        msg << "stopped at increment " << step << " of " << total << " (stage " << si + 1
            << ", " << stage.label << ")";
        result.stop_reason = msg.str();
        result.interrupted = true;
        return result;
      }
    }
  }
  return result;
}

LoadingProgramme standard_programme(TestType type, double confining_stress,
                                    double initial_void_ratio,
                                    const std::vector<double>& targets,
                                    double max_increment)
{
  if (!(confining_stress < 0))
    throw std::invalid_argument("the confining stress must be negative (compression)");
  if (!(max_increment > 0))
    throw std::invalid_argument("the maximum increment must be positive");
  LoadingProgramme p;
  p.initial_state.stress = {
      {confining_stress, confining_stress, confining_stress, 0.0, 0.0}};
  p.initial_state.void_ratio = initial_void_ratio;

  double previous = type == TestType::isotropic ? confining_stress : 0.0;
  for (const double t : targets)
  {
    Stage s;
    s.target.fill(0.0);
    const double distance = std::abs(t - previous);
    const double step = type == TestType::isotropic
                            ? max_increment * std::abs(confining_stress)
                            : max_increment;
    s.n_increments =
        std::max(1u, static_cast<unsigned int>(std::ceil(distance / step - 1e-9)));
    switch (type)
    {
    case TestType::triaxial_compression:
    case TestType::triaxial_extension:
      s.target[0] = t;
      s.stress_controlled[1] = s.stress_controlled[2] = true;
      s.target[1] = s.target[2] = confining_stress;
      s.label = type == TestType::triaxial_compression ? "triaxial compression"
                                                       : "triaxial extension";
      break;
    case TestType::biaxial:
      s.target[0] = t;
      s.stress_controlled[1] = true;
      s.target[1] = confining_stress;
      s.label = "plane-strain biaxial";
      break;
    case TestType::oedometric:
      s.target[0] = t;
      s.label = "oedometric";
      break;
    case TestType::isotropic:
      for (int c = 0; c < 3; ++c)
      {
        s.stress_controlled[c] = true;
        s.target[c] = t;
      }
      s.label = "isotropic";
      break;
    case TestType::simple_shear:
      s.target[3] = t;
      s.stress_controlled[1] = true;
      s.target[1] = confining_stress;
      s.stress_controlled[4] = true; // skew12 = 0: Cosserat rotation free
      s.target[4] = 0.0;
      s.label = "simple shear";
      break;
    }
    p.stages.push_back(s);
    previous = t;
  }
  return p;
}

} // namespace cosserat::point
