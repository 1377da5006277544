#include "material/calibration.h"

#include <cmath>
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

/// Rate of eq. 3.27 for principal (diagonal) T and D in 3D.
std::array<double, 3> rate_327(const HypoplasticConstants& c,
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
} // namespace

double failure_stress_ratio(double phi)
{
  const double s = std::sin(radians(phi));
  return (1.0 + s) / (1.0 - s);
}

std::string check_triaxial_quantities(const TriaxialQuantities& q)
{
  std::ostringstream msg;
  if (!std::isfinite(q.stiffness_ratio) || !(q.stiffness_ratio > 0))
    msg << "stiffness ratio E/sigma_c = " << q.stiffness_ratio
        << " is not allowed: it must be a finite number > 0";
  else if (!std::isfinite(q.friction_angle) ||
           !(q.friction_angle > 0 && q.friction_angle < 90))
    msg << "friction angle phi = " << q.friction_angle
        << " is not allowed: it must lie in (0, 90) degrees";
  else if (!std::isfinite(q.dilatancy_angle) ||
           !(q.dilatancy_angle > -90 && q.dilatancy_angle < 90))
    msg << "dilatancy angle psi = " << q.dilatancy_angle
        << " is not allowed: it must lie in (-90, 90) degrees";
  else if (!std::isfinite(q.poisson_ratio) ||
           !(q.poisson_ratio >= 0 && q.poisson_ratio < 0.5))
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

  const auto start = rate_327(c, {sc, sc, sc}, {e1, -nu * e1, -nu * e1});
  const auto fail = rate_327(c, {Rf * sc, sc, sc}, {e1, -nf * e1, -nf * e1});
  const double E = q.stiffness_ratio * std::abs(sc);
  return {(start[0] / e1 - E) / q.stiffness_ratio, start[1] / q.stiffness_ratio,
          fail[0] / q.stiffness_ratio, fail[1] / q.stiffness_ratio};
}
} // namespace cosserat::material
