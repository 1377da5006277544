#include "material/calibration.h"

#include "material/admissibility.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cosserat::material
{
namespace
{
constexpr double pi = 3.14159265358979323846;
double radians(double degrees)
{
  return degrees * pi / 180.0;
}

/// Solve a 4x4 system by Gaussian elimination with partial pivoting.
std::array<double, 4> solve4(std::array<std::array<double, 4>, 4> A,
                             std::array<double, 4> b)
{
  for (int k = 0; k < 4; ++k)
  {
    int p = k;
    for (int i = k + 1; i < 4; ++i)
      if (std::abs(A[i][k]) > std::abs(A[p][k]))
        p = i;
    if (std::abs(A[p][k]) < 1e-14)
      throw std::invalid_argument(
          "the calibration conditions are singular for these triaxial quantities");
    std::swap(A[k], A[p]);
    std::swap(b[k], b[p]);
    for (int i = k + 1; i < 4; ++i)
    {
      const double f = A[i][k] / A[k][k];
      for (int j = k; j < 4; ++j)
        A[i][j] -= f * A[k][j];
      b[i] -= f * b[k];
    }
  }
  std::array<double, 4> x{};
  for (int i = 3; i >= 0; --i)
  {
    double s = b[i];
    for (int j = i + 1; j < 4; ++j)
      s -= A[i][j] * x[j];
    x[i] = s / A[i][i];
  }
  return x;
}

/// Determinant of a 4x4 matrix by elimination with partial pivoting.
double det4(std::array<std::array<double, 4>, 4> A)
{
  double det = 1.0;
  for (int k = 0; k < 4; ++k)
  {
    int p = k;
    for (int i = k + 1; i < 4; ++i)
      if (std::abs(A[i][k]) > std::abs(A[p][k]))
        p = i;
    if (A[p][k] == 0.0)
      return 0.0;
    if (p != k)
    {
      std::swap(A[k], A[p]);
      det = -det;
    }
    det *= A[k][k];
    for (int i = k + 1; i < 4; ++i)
    {
      const double f = A[i][k] / A[k][k];
      for (int j = k; j < 4; ++j)
        A[i][j] -= f * A[k][j];
    }
  }
  return det;
}
} // namespace

std::array<double, 3> principal_rate(const HypoplasticConstants& c,
                                     const std::array<double, 3>& T,
                                     const std::array<double, 3>& D)
{
  const double trT = T[0] + T[1] + T[2];
  const double trD = D[0] + D[1] + D[2];
  const double TD = T[0] * D[0] + T[1] * D[1] + T[2] * D[2];
  const double nD = std::sqrt(D[0] * D[0] + D[1] * D[1] + D[2] * D[2]);
  std::array<double, 3> r{};
  for (int i = 0; i < 3; ++i)
    r[i] = c.C1 * trT * D[i] + c.C2 * trD * T[i] + c.C3 * TD / trT * T[i] +
           c.C4 * nD * (T[i] + T[i] - trT / 3.0);
  return r;
}

double failure_stress_ratio(double phi)
{
  const double s = std::sin(radians(phi));
  return (1.0 + s) / (1.0 - s);
}

/// The checks shared by the triaxial and the biaxial quantities: false and
/// a message in @p msg when one fails.
static bool check_stiffness_and_angles(double stiffness_ratio, double friction_angle,
                                       double dilatancy_angle, std::ostringstream& msg)
{
  if (!std::isfinite(stiffness_ratio) || !(stiffness_ratio > 0))
    msg << "stiffness ratio E/sigma_c = " << stiffness_ratio
        << " is not allowed: it must be a finite number > 0";
  else if (!std::isfinite(friction_angle) || !(friction_angle > 0 && friction_angle < 90))
    msg << "friction angle phi = " << friction_angle
        << " is not allowed: it must lie in (0, 90) degrees";
  else if (!std::isfinite(dilatancy_angle) ||
           !(dilatancy_angle > -90 && dilatancy_angle < 90))
    msg << "dilatancy angle psi = " << dilatancy_angle
        << " is not allowed: it must lie in (-90, 90) degrees";
  else
    return true;
  return false;
}

std::string check_triaxial_quantities(const TriaxialQuantities& q)
{
  std::ostringstream msg;
  if (!check_stiffness_and_angles(q.stiffness_ratio, q.friction_angle, q.dilatancy_angle,
                                  msg))
    return msg.str();
  if (!std::isfinite(q.poisson_ratio) || !(q.poisson_ratio >= 0 && q.poisson_ratio < 0.5))
    msg << "Poisson ratio nu = " << q.poisson_ratio
        << " is not allowed: it must lie in [0, 0.5)";
  return msg.str();
}

HypoplasticConstants calibrate(const TriaxialQuantities& q)
{
  const std::string problem = check_triaxial_quantities(q);
  if (!problem.empty())
    throw std::invalid_argument(problem);

  const double nu = q.poisson_ratio;
  const double Rf = failure_stress_ratio(q.friction_angle);
  const double nf = 0.5 * (1.0 + std::tan(radians(q.dilatancy_angle)));
  const double ni = std::sqrt(1.0 + 2.0 * nu * nu);
  const double nff = std::sqrt(1.0 + 2.0 * nf * nf);

  // Rows: eq. 3.27 with sigma_c < 0 and eps1_rate < 0, divided by
  // sigma_c * eps1_rate; |D| = -eps1_rate sqrt(1 + 2 nu^2).
  const std::array<std::array<double, 4>, 4> A = {{
      {3.0, 1.0 - 2.0 * nu, (1.0 - 2.0 * nu) / 3.0, -ni},
      {-3.0 * nu, 1.0 - 2.0 * nu, (1.0 - 2.0 * nu) / 3.0, -ni},
      {Rf + 2.0, (1.0 - 2.0 * nf) * Rf, (Rf - 2.0 * nf) * Rf / (Rf + 2.0),
       -nff * (5.0 * Rf - 2.0) / 3.0},
      {-(Rf + 2.0) * nf, 1.0 - 2.0 * nf, (Rf - 2.0 * nf) / (Rf + 2.0),
       -nff * (4.0 - Rf) / 3.0},
  }};
  // E_i/sigma_c with sigma_c < 0
  const auto x = solve4(A, {-q.stiffness_ratio, 0.0, 0.0, 0.0});
  for (double v : x)
    if (!std::isfinite(v))
      throw std::invalid_argument("the calibration produced non-finite constants");
  return {x[0], x[1], x[2], x[3]};
}

std::array<double, 4> calibration_residuals(const TriaxialQuantities& q,
                                            const HypoplasticConstants& c)
{
  const double sc = -1.0; // any compressive cell pressure: the law is homogeneous
  const double e1 = -1.0; // compressive axial strain rate
  const double nu = q.poisson_ratio;
  const double Rf = failure_stress_ratio(q.friction_angle);
  const double nf = 0.5 * (1.0 + std::tan(radians(q.dilatancy_angle)));

  const auto start = principal_rate(c, {sc, sc, sc}, {e1, -nu * e1, -nu * e1});
  const auto fail = principal_rate(c, {Rf * sc, sc, sc}, {e1, -nf * e1, -nf * e1});
  const double E = q.stiffness_ratio * std::abs(sc);
  return {(start[0] / e1 - E) / q.stiffness_ratio, start[1] / q.stiffness_ratio,
          fail[0] / q.stiffness_ratio, fail[1] / q.stiffness_ratio};
}

// ---------------------------------------------------------------------------
// Plane-strain biaxial calibration

double plane_strain_failure_poisson_ratio(double psi)
{
  const double s = std::sin(radians(psi));
  return (1.0 + s) / (1.0 - s);
}

std::string check_biaxial_quantities(const BiaxialQuantities& q)
{
  std::ostringstream msg;
  if (!check_stiffness_and_angles(q.stiffness_ratio, q.friction_angle, q.dilatancy_angle,
                                  msg))
    return msg.str();
  if (!std::isfinite(q.poisson_ratio) || !(q.poisson_ratio >= 0 && q.poisson_ratio < 1))
    msg << "Poisson ratio nu = " << q.poisson_ratio
        << " is not allowed: the in-plane ratio -eps2_rate/eps1_rate of a "
           "plane-strain test must lie in [0, 1)";
  return msg.str();
}

namespace
{
/// Row of eq. 3.27 for component i, divided by sigma_c eps1_rate, at the
/// normalised state T = sigma_c t, D = eps1_rate d with sigma_c < 0 and
/// eps1_rate < 0 (so |D| = -eps1_rate |d|).
std::array<double, 4> row_327(const std::array<double, 3>& t,
                              const std::array<double, 3>& d, int i)
{
  const double trt = t[0] + t[1] + t[2];
  const double trd = d[0] + d[1] + d[2];
  const double td = t[0] * d[0] + t[1] * d[1] + t[2] * d[2];
  const double nd = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  return {trt * d[i], trd * t[i], td / trt * t[i], -nd * (2.0 * t[i] - trt / 3.0)};
}

struct BiaxialRows
{
  std::array<double, 4> start_axial, start_lateral, fail_axial, fail_lateral,
      fail_out_of_plane;
};

BiaxialRows biaxial_rows(const BiaxialQuantities& q, double s)
{
  const double R = failure_stress_ratio(q.friction_angle);
  const double nf = plane_strain_failure_poisson_ratio(q.dilatancy_angle);
  const std::array<double, 3> t0 = {1.0, 1.0, 1.0}, d0 = {1.0, -q.poisson_ratio, 0.0};
  const std::array<double, 3> tf = {R, 1.0, s}, df = {1.0, -nf, 0.0};
  return {row_327(t0, d0, 0), row_327(t0, d0, 1), row_327(tf, df, 0), row_327(tf, df, 1),
          row_327(tf, df, 2)};
}

/// Determinant of the four homogeneous conditions: zero where a non-trivial
/// C satisfies the lateral start condition and the three failure conditions.
double biaxial_determinant(const BiaxialQuantities& q, double s)
{
  const auto r = biaxial_rows(q, s);
  return det4({r.start_lateral, r.fail_axial, r.fail_lateral, r.fail_out_of_plane});
}

/// C1..C4 at a root s: the start conditions and two of the three failure
/// conditions, choosing the pair that leaves the smallest residual in the third.
HypoplasticConstants biaxial_constants(const BiaxialQuantities& q, double s)
{
  const auto r = biaxial_rows(q, s);
  const std::array<std::array<double, 4>, 3> fail = {r.fail_axial, r.fail_lateral,
                                                     r.fail_out_of_plane};
  double best = std::numeric_limits<double>::infinity();
  std::array<double, 4> xb{};
  for (int skip = 0; skip < 3; ++skip)
  {
    std::array<std::array<double, 4>, 4> A = {r.start_axial, r.start_lateral, {}, {}};
    int k = 2;
    for (int j = 0; j < 3; ++j)
      if (j != skip)
        A[k++] = fail[j];
    try
    {
      const auto x = solve4(A, {-q.stiffness_ratio, 0.0, 0.0, 0.0});
      double res = 0;
      for (int j = 0; j < 4; ++j)
        res += fail[skip][j] * x[j];
      res = std::abs(res);
      if (std::isfinite(res) && res < best)
      {
        best = res;
        xb = x;
      }
    }
    catch (const std::invalid_argument&)
    {
    }
  }
  if (!std::isfinite(best))
    throw std::invalid_argument("the biaxial start conditions cannot be met");
  return {xb[0], xb[1], xb[2], xb[3]};
}
} // namespace

BiaxialCalibration calibrate_biaxial(const BiaxialQuantities& q)
{
  const std::string problem = check_biaxial_quantities(q);
  if (!problem.empty())
    throw std::invalid_argument(problem);
  const double R = failure_stress_ratio(q.friction_angle);

  // The determinant is continuous for s > 0 (tr T < 0): bracket its sign
  // changes on a logarithmic grid and bisect each to machine precision.
  BiaxialCalibration out;
  const int n = 4000;
  const double s_lo = 1e-3, s_hi = 50.0 * R;
  double a = s_lo, fa = biaxial_determinant(q, a);
  for (int k = 1; k <= n; ++k)
  {
    const double b = s_lo * std::pow(s_hi / s_lo, double(k) / n);
    const double fb = biaxial_determinant(q, b);
    if (fa == 0.0 || (fa < 0) != (fb < 0))
    {
      double lo = a, hi = b, flo = fa;
      for (int it = 0;
           it < 200 && hi - lo > 4 * std::numeric_limits<double>::epsilon() * hi; ++it)
      {
        const double mid = 0.5 * (lo + hi);
        const double fm = biaxial_determinant(q, mid);
        if (fm == 0.0)
          lo = hi = mid;
        else if ((fm < 0) == (flo < 0))
        {
          lo = mid;
          flo = fm;
        }
        else
          hi = mid;
      }
      BiaxialSolution sol;
      sol.out_of_plane_ratio = 0.5 * (lo + hi);
      try
      {
        sol.constants = biaxial_constants(q, sol.out_of_plane_ratio);
      }
      catch (const std::invalid_argument& e)
      {
        sol.problem = e.what();
        out.solutions.push_back(sol);
        a = b;
        fa = fb;
        continue;
      }
      const auto& c = sol.constants;
      const bool finite = std::isfinite(c.C1) && std::isfinite(c.C2) &&
                          std::isfinite(c.C3) && std::isfinite(c.C4);
      sol.physical = finite && c.C1 < 0;
      if (!finite)
        sol.problem = "non-finite constants";
      else if (!(c.C1 < 0))
        sol.problem = "C1 >= 0 (negative stiffness)";
      else
      {
        // The conditions only make the failure state stationary; whether the
        // test reaches it from the isotropic start is a property of the path.
        const PathResponse path = integrate_path(c, LoadingPath::plane_strain_biaxial);
        sol.reaches_failure =
            path.stationary && std::abs(path.axial_over_lateral - R) <= 1e-3 * R &&
            std::abs(path.out_of_plane_over_lateral - sol.out_of_plane_ratio) <=
                1e-3 * sol.out_of_plane_ratio;
        if (!sol.reaches_failure)
        {
          std::ostringstream m;
          m << "the plane-strain path from the isotropic state does not reach this "
               "failure state (";
          if (path.stationary)
            m << "it becomes stationary at sigma1/sigma2 = " << path.axial_over_lateral
              << ")";
          else
            m << "no stationary state up to " << 100 * path.maximum_axial_strain
              << " % axial strain)";
          sol.problem = m.str();
        }
      }
      if (sol.physical && sol.reaches_failure)
        out.admissible.push_back(out.solutions.size());
      out.solutions.push_back(sol);
    }
    a = b;
    fa = fb;
  }
  return out;
}

BiaxialSolution calibrate_biaxial_unique(const BiaxialQuantities& q)
{
  const BiaxialCalibration cal = calibrate_biaxial(q);
  if (cal.admissible.size() == 1)
    return cal.solutions[cal.admissible.front()];
  std::ostringstream m;
  m << std::setprecision(6);
  if (cal.admissible.empty())
    m << "the biaxial conditions have no admissible solution for E/sigma_c = "
      << q.stiffness_ratio << ", phi = " << q.friction_angle
      << " deg, psi = " << q.dilatancy_angle << " deg, nu = " << q.poisson_ratio;
  else
    m << "the biaxial conditions have " << cal.admissible.size()
      << " admissible solutions; choose C1..C4 yourself";
  for (const auto& s : cal.solutions)
    m << "\n  sigma33/sigma2 = " << s.out_of_plane_ratio
      << ": C1..C4 = " << s.constants.C1 << ", " << s.constants.C2 << ", "
      << s.constants.C3 << ", " << s.constants.C4
      << (s.problem.empty() ? " (admissible)" : " - " + s.problem);
  if (cal.solutions.empty())
    m << " (no root of the failure conditions for sigma33/sigma2 in (0, 50 R_f])";
  throw std::invalid_argument(m.str());
}

std::array<double, 5> biaxial_calibration_residuals(const BiaxialQuantities& q,
                                                    const HypoplasticConstants& c,
                                                    double s)
{
  const double sc = -1.0, e1 = -1.0;
  const double R = failure_stress_ratio(q.friction_angle);
  const double nf = plane_strain_failure_poisson_ratio(q.dilatancy_angle);
  const auto start = principal_rate(c, {sc, sc, sc}, {e1, -q.poisson_ratio * e1, 0.0});
  const auto fail = principal_rate(c, {R * sc, sc, s * sc}, {e1, -nf * e1, 0.0});
  const double E = q.stiffness_ratio * std::abs(sc);
  const double k = q.stiffness_ratio;
  return {(start[0] / e1 - E) / k, start[1] / k, fail[0] / k, fail[1] / k, fail[2] / k};
}
} // namespace cosserat::material
