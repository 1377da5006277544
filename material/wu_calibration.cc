#include "material/wu_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cosserat::material
{
namespace
{
constexpr double pi = 3.14159265358979323846;

/// The reduced conditions. Dividing eq. 3.24 at T = sigma_c t,
/// D = eps1_rate d (both factors negative, so ||D|| = -eps1_rate |d|) by
/// sigma_c eps1_rate gives, per principal component i,
///   C1 trt d_i + C2 (t.d/trt) t_i - C3 |d| t_i^2/trt - C4 |d| t*_i^2/trt.
/// Start t = (1,1,1), d = (1,-nu,-nu): axial = -E_i/|sigma_c| = -k, lateral = 0.
/// Failure t = (R,1,1), d = (1,-n,-n), t* = (R-1)/3 (2,-1,-1): axial = lateral = 0.
struct Reduced
{
  double C1;       // start axial minus start lateral: 3 (1 + nu) C1 = -k
  double a11, a12; // start lateral:  a11 C2 + a12 C3 = b1
  double b1;       //
  double a21, a22; // failure axial - 4 failure lateral (C4 drops out)
  double b2;       //
  double R, n, w;  // R_f, nu_f, |d_f|
};

Reduced reduce(const TriaxialQuantities& q)
{
  Reduced r;
  const double nu = q.poisson_ratio;
  const double k = q.stiffness_ratio;
  r.R = failure_stress_ratio(q.friction_angle);
  r.n = 0.5 * (1.0 + std::tan(q.dilatancy_angle * pi / 180.0));
  r.w = std::sqrt(1.0 + 2.0 * r.n * r.n);
  const double wi = std::sqrt(1.0 + 2.0 * nu * nu);
  const double R = r.R, n = r.n, w = r.w;
  r.C1 = -k / (3.0 * (1.0 + nu));
  // start lateral: -3 nu C1 + (1-2nu)/3 C2 - wi/3 C3 = 0
  r.a11 = (1.0 - 2.0 * nu) / 3.0;
  r.a12 = -wi / 3.0;
  r.b1 = 3.0 * nu * r.C1;
  // failure, times (R+2):
  //   axial:    (R+2)^2 C1 + R(R-2n) C2 - w R^2 C3 - 4/9 w (R-1)^2 C4 = 0
  //   lateral: -n(R+2)^2 C1 + (R-2n) C2 - w C3   - 1/9 w (R-1)^2 C4 = 0
  r.a21 = (R - 2.0 * n) * (R - 4.0);
  r.a22 = -w * (R * R - 4.0);
  r.b2 = -(1.0 + 4.0 * n) * (R + 2.0) * (R + 2.0) * r.C1;
  return r;
}

double scaled_determinant(const Reduced& r)
{
  const double det = r.a11 * r.a22 - r.a12 * r.a21;
  const double scale =
      std::hypot(r.a11, r.a12) * std::hypot(r.a21, r.a22); // |rows| product
  return scale > 0 ? det / scale : 0.0;
}
} // namespace

double wu_calibration_determinant(const TriaxialQuantities& q)
{
  return scaled_determinant(reduce(q));
}

WuConstants calibrate_wu(const TriaxialQuantities& q)
{
  const std::string problem = check_triaxial_quantities(q);
  if (!problem.empty())
    throw std::invalid_argument(problem);
  const Reduced r = reduce(q);
  // The rows are near parallel when the start and failure conditions fix
  // the same combination of C2 and C3: then no C2, C3 (or an extreme one)
  // meets both.
  if (!(std::abs(scaled_determinant(r)) > 1e-10))
  {
    std::ostringstream m;
    m << "the calibration conditions of eq. 3.24 are singular for E/sigma_c = "
      << q.stiffness_ratio << ", phi = " << q.friction_angle
      << " deg, psi = " << q.dilatancy_angle << " deg, nu = " << q.poisson_ratio
      << " (the start and failure conditions fix the same combination of C2 and "
         "C3); change phi, psi or nu slightly or give C1 to C4";
    throw std::invalid_argument(m.str());
  }
  const double det = r.a11 * r.a22 - r.a12 * r.a21;
  WuConstants c;
  c.C1 = r.C1;
  c.C2 = (r.b1 * r.a22 - r.a12 * r.b2) / det;
  c.C3 = (r.a11 * r.b2 - r.b1 * r.a21) / det;
  // failure lateral; (R-1)^2 > 0 since phi > 0
  const double R = r.R, n = r.n, w = r.w;
  c.C4 = (-n * (R + 2.0) * (R + 2.0) * c.C1 + (R - 2.0 * n) * c.C2 - w * c.C3) /
         (w * (R - 1.0) * (R - 1.0) / 9.0);
  if (!(std::isfinite(c.C1) && std::isfinite(c.C2) && std::isfinite(c.C3) &&
        std::isfinite(c.C4)))
    throw std::invalid_argument(
        "the calibration of eq. 3.24 produced non-finite constants");
  return c;
}

namespace
{
/// sigma_rate (axial, lateral) of eq. 3.24 at T = (-R, -1, -1) for
/// D = (-1, n, n), through the law's own rate (l is irrelevant here).
std::array<double, 2> triaxial_rate(const MicropolarWuLaw& law, double R, double n)
{
  StrainIncrement d;
  d.strain = {-1.0, n, n, 0.0, 0.0};
  std::array<double, n_generalized> r;
  law.rate({-R, -1.0, -1.0, 0.0, 0.0, 0.0, 0.0}, d, r);
  return {r[0], r[1]};
}

/// Root of the lateral rate in n nearest to @p guess (scan outwards, then
/// bisect); false if there is none in [guess - 2, guess + 2].
bool lateral_root(const MicropolarWuLaw& law, double R, double guess, double& n)
{
  auto f = [&](double x) { return triaxial_rate(law, R, x)[1]; };
  const double step = 1e-3;
  const double f0 = f(guess);
  if (f0 == 0.0)
  {
    n = guess;
    return true;
  }
  for (int k = 1; k <= 2000; ++k)
    for (double side : {1.0, -1.0})
    {
      const double a = guess + side * (k - 1) * step, b = guess + side * k * step;
      double fa = f(a), fb = f(b);
      if ((fa < 0) == (fb < 0))
        continue;
      double lo = a, hi = b;
      for (int it = 0; it < 100; ++it)
      {
        const double mid = 0.5 * (lo + hi);
        const double fm = f(mid);
        if ((fm < 0) == (fa < 0))
        {
          lo = mid;
          fa = fm;
        }
        else
          hi = mid;
      }
      n = 0.5 * (lo + hi);
      return true;
    }
  return false;
}
} // namespace

WuTriaxialLimit wu_triaxial_limit(const WuConstants& c, double max_ratio)
{
  const MicropolarWuLaw law(c, 1.0);
  WuTriaxialLimit out;
  // loading: the axial stress grows in compression, sigma1_rate < 0
  double n = 0.0;
  if (!lateral_root(law, 1.0, 0.0, n))
    return out;
  double R_prev = 1.0, n_prev = n;
  if (!(triaxial_rate(law, 1.0, n)[0] < 0))
    return out; // not even loading at the start
  const double dR = 1e-3;
  for (double R = 1.0 + dR; R <= max_ratio; R += dR * std::max(1.0, R))
  {
    if (!lateral_root(law, R, n_prev, n))
      return out;
    const double g = triaxial_rate(law, R, n)[0];
    if (g >= 0)
    {
      double lo = R_prev, hi = R, n_lo = n_prev;
      for (int it = 0; it < 100 && hi - lo > 1e-13 * hi; ++it)
      {
        const double mid = 0.5 * (lo + hi);
        double nm = n_lo;
        if (!lateral_root(law, mid, n_lo, nm))
          return out;
        if (triaxial_rate(law, mid, nm)[0] < 0)
        {
          lo = mid;
          n_lo = nm;
        }
        else
          hi = mid;
      }
      out.found = true;
      out.stress_ratio = 0.5 * (lo + hi);
      lateral_root(law, out.stress_ratio, n_lo, out.lateral_ratio);
      out.dilatancy_angle = std::atan(2.0 * out.lateral_ratio - 1.0) * 180.0 / pi;
      return out;
    }
    R_prev = R;
    n_prev = n;
  }
  return out;
}

} // namespace cosserat::material
