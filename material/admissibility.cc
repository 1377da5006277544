#include "material/admissibility.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace cosserat::material
{
namespace
{
constexpr double pi = 3.14159265358979323846;
constexpr double deg = 180.0 / pi;
/// Lateral stress of the paths; any negative value gives the same ratios.
constexpr double sigma_c = -1.0;

using Vec3 = std::array<double, 3>;

/// Kinematics of a path: D = (d1, x, m x) with x the lateral strain rate.
struct Kinematics
{
  double d1; ///< axial strain rate per unit axial strain magnitude (+-1)
  double m;  ///< 1: eps3_rate = eps2_rate (triaxial); 0: eps3_rate = 0 (plane strain)
};

Kinematics kinematics(LoadingPath p)
{
  switch (p)
  {
  case LoadingPath::triaxial_compression:
    return {-1.0, 1.0};
  case LoadingPath::triaxial_extension:
    return {1.0, 1.0};
  case LoadingPath::plane_strain_biaxial:
    break;
  }
  return {-1.0, 0.0};
}

Vec3 strain_rate(const Kinematics& k, double x)
{
  return {k.d1, x, k.m * x};
}

/// Lateral stress rate and its derivative in x (eq. 3.27, component 2).
void lateral_rate(const HypoplasticConstants& c, const Vec3& T, const Kinematics& k,
                  double x, double& g, double& dg)
{
  const double trT = T[0] + T[1] + T[2];
  const Vec3 D = strain_rate(k, x);
  const double trD = D[0] + D[1] + D[2];
  const double TD = T[0] * D[0] + T[1] * D[1] + T[2] * D[2];
  const double nD = std::sqrt(D[0] * D[0] + D[1] * D[1] + D[2] * D[2]);
  const double K = 2.0 * T[1] - trT / 3.0;
  g = c.C1 * trT * x + c.C2 * trD * T[1] + c.C3 * TD / trT * T[1] + c.C4 * nD * K;
  dg = c.C1 * trT + c.C2 * (1.0 + k.m) * T[1] + c.C3 * (T[1] + k.m * T[2]) / trT * T[1] +
       (nD > 0 ? c.C4 * (1.0 + k.m) * x / nD * K : 0.0);
}

/// Lateral strain rate x with sigma2_rate = 0 at stress T: Newton from
/// @p guess, bisection on a bracket if Newton does not converge. The
/// condition is linear in x plus C4 |D| (convex), so it has at most two
/// roots; Newton from the previous value follows the branch of the path.
bool solve_lateral(const HypoplasticConstants& c, const Vec3& T, const Kinematics& k,
                   double guess, double& x)
{
  const double scale = std::abs(T[0]) + std::abs(T[1]) + std::abs(T[2]);
  const double tol =
      1e-13 * scale * (std::abs(c.C1) + std::abs(c.C2) + std::abs(c.C3) + std::abs(c.C4));
  x = guess;
  for (int it = 0; it < 60; ++it)
  {
    double g, dg;
    lateral_rate(c, T, k, x, g, dg);
    if (std::abs(g) <= tol)
      return std::isfinite(x);
    if (dg == 0 || !std::isfinite(dg))
      break;
    double dx = -g / dg;
    dx = std::clamp(dx, -1.0 - std::abs(x), 1.0 + std::abs(x));
    x += dx;
  }
  // Fallback: the root nearest to the guess on an expanding bracket.
  for (double w = 0.5; w <= 64.0; w *= 2)
  {
    double a = guess - w, b = guess + w, ga, gb, d;
    lateral_rate(c, T, k, a, ga, d);
    lateral_rate(c, T, k, b, gb, d);
    if ((ga < 0) == (gb < 0))
      continue;
    for (int it = 0; it < 200; ++it)
    {
      const double mid = 0.5 * (a + b);
      double gm;
      lateral_rate(c, T, k, mid, gm, d);
      if ((gm < 0) == (ga < 0))
      {
        a = mid;
        ga = gm;
      }
      else
        b = mid;
    }
    x = 0.5 * (a + b);
    return true;
  }
  return false;
}

/// dT/de along the path (e = axial strain magnitude) and the lateral rate.
bool path_rate(const HypoplasticConstants& c, const Vec3& T, const Kinematics& k,
               double& x, Vec3& dT)
{
  double xr;
  if (!solve_lateral(c, T, k, x, xr))
    return false;
  x = xr;
  dT = principal_rate(c, T, strain_rate(k, x));
  if (k.m == 1.0)
    dT[2] = dT[1]; // symmetric: exact, and keeps T2 = T3 to the last bit
  return std::isfinite(dT[0]) && std::isfinite(dT[1]) && std::isfinite(dT[2]);
}

double norm(const Vec3& v)
{
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/// Newton's method on the stationary conditions: sigma_rate = 0 with
/// sigma2 = sigma_c. Unknowns (a = T1/T2, b = T3/T2, x) in plane strain,
/// (a, x) in the triaxial paths (b = 1). Returns success.
bool refine_stationary(const HypoplasticConstants& c, const Kinematics& k, double& a,
                       double& b, double& x)
{
  const bool ps = k.m == 0.0;
  const int n = ps ? 3 : 2;
  auto residual = [&](const std::array<double, 3>& u)
  {
    const Vec3 T = {u[0] * sigma_c, sigma_c, (ps ? u[1] : 1.0) * sigma_c};
    const double xx = ps ? u[2] : u[1];
    const Vec3 r = principal_rate(c, T, strain_rate(k, xx));
    return ps ? r : Vec3{r[0], r[1], 0.0};
  };
  std::array<double, 3> u =
      ps ? std::array<double, 3>{a, b, x} : std::array<double, 3>{a, x, 0.0};
  const double cscale = std::abs(c.C1) + std::abs(c.C2) + std::abs(c.C3) + std::abs(c.C4);
  for (int it = 0; it < 40; ++it)
  {
    const Vec3 F = residual(u);
    if (!(std::isfinite(F[0]) && std::isfinite(F[1]) && std::isfinite(F[2])))
      return false;
    if (norm(F) < 1e-13 * cscale * (1.0 + std::abs(u[0])))
    {
      a = u[0];
      b = ps ? u[1] : 1.0;
      x = ps ? u[2] : u[1];
      return true;
    }
    // Central-difference Jacobian: the residual is smooth away from D = 0.
    double J[3][3] = {};
    for (int j = 0; j < n; ++j)
    {
      const double h = 1e-7 * std::max(1.0, std::abs(u[j]));
      auto up = u, um = u;
      up[j] += h;
      um[j] -= h;
      const Vec3 Fp = residual(up), Fm = residual(um);
      for (int i = 0; i < n; ++i)
        J[i][j] = (Fp[i] - Fm[i]) / (2 * h);
    }
    // Gaussian elimination with partial pivoting on n x n.
    double A[3][4];
    for (int i = 0; i < n; ++i)
    {
      for (int j = 0; j < n; ++j)
        A[i][j] = J[i][j];
      A[i][n] = -F[i];
    }
    for (int col = 0; col < n; ++col)
    {
      int p = col;
      for (int i = col + 1; i < n; ++i)
        if (std::abs(A[i][col]) > std::abs(A[p][col]))
          p = i;
      if (A[p][col] == 0.0)
        return false;
      for (int j = 0; j <= n; ++j)
        std::swap(A[col][j], A[p][j]);
      for (int i = col + 1; i < n; ++i)
      {
        const double f = A[i][col] / A[col][col];
        for (int j = col; j <= n; ++j)
          A[i][j] -= f * A[col][j];
      }
    }
    double du[3] = {};
    for (int i = n - 1; i >= 0; --i)
    {
      double s = A[i][n];
      for (int j = i + 1; j < n; ++j)
        s -= A[i][j] * du[j];
      du[i] = s / A[i][i];
    }
    for (int j = 0; j < n; ++j)
      u[j] += du[j];
  }
  return false;
}

void fill_stationary_quantities(PathResponse& r, const Kinematics& k, const Vec3& T,
                                double x)
{
  r.axial_over_lateral = T[0] / T[1];
  r.out_of_plane_over_lateral = T[2] / T[1];
  const double big = std::max({std::abs(T[0]), std::abs(T[1]), std::abs(T[2])});
  const double small = std::min({std::abs(T[0]), std::abs(T[1]), std::abs(T[2])});
  r.stress_ratio = big / small;
  r.friction_angle = std::asin((r.stress_ratio - 1) / (r.stress_ratio + 1)) * deg;
  const Vec3 D = strain_rate(k, x);
  const double ev = D[0] + D[1] + D[2];
  r.dilatancy_rate = ev / std::abs(k.d1);
  if (k.m == 0.0)
    r.dilatancy_angle =
        std::asin(std::clamp(ev / std::abs(D[0] - D[1]), -1.0, 1.0)) * deg;
  else
    r.dilatancy_angle = std::atan(r.dilatancy_rate) * deg;
}
} // namespace

std::string path_name(LoadingPath p)
{
  switch (p)
  {
  case LoadingPath::triaxial_compression:
    return "triaxial compression";
  case LoadingPath::triaxial_extension:
    return "triaxial extension";
  case LoadingPath::plane_strain_biaxial:
    break;
  }
  return "plane-strain biaxial";
}

PathResponse integrate_path(const HypoplasticConstants& c, LoadingPath path,
                            const AdmissibilityOptions& o)
{
  PathResponse r;
  r.path = path;
  r.maximum_axial_strain = o.maximum_axial_strain;
  const Kinematics k = kinematics(path);
  Vec3 T = {sigma_c, sigma_c, sigma_c};
  // Lateral expansion under axial compression as the first guess.
  double x = -0.3 * k.d1;
  Vec3 dT;
  if (!path_rate(c, T, k, x, dT))
  {
    r.stop_reason = "no lateral strain rate keeps the lateral stress constant at the "
                    "isotropic start";
    return r;
  }
  r.initial_stiffness_ratio = dT[0] / k.d1 / std::abs(sigma_c);
  r.initial_poisson_ratio = -x / k.d1;

  const int n_steps = static_cast<int>(std::ceil(o.maximum_axial_strain / o.step));
  const double h = o.maximum_axial_strain / n_steps;
  double e = 0;
  bool tried_refinement_at = false;
  for (int step = 0; step < n_steps; ++step)
  {
    // RK4 in the axial strain; each stage solves its own lateral rate.
    Vec3 k1, k2, k3, k4, Ts;
    double xs = x;
    bool ok = path_rate(c, T, k, xs, k1);
    for (int i = 0; ok && i < 3; ++i)
      Ts[i] = T[i] + 0.5 * h * k1[i];
    ok = ok && path_rate(c, Ts, k, xs, k2);
    for (int i = 0; ok && i < 3; ++i)
      Ts[i] = T[i] + 0.5 * h * k2[i];
    ok = ok && path_rate(c, Ts, k, xs, k3);
    for (int i = 0; ok && i < 3; ++i)
      Ts[i] = T[i] + h * k3[i];
    ok = ok && path_rate(c, Ts, k, xs, k4);
    if (!ok)
    {
      r.stop_reason = "no lateral strain rate keeps the lateral stress constant";
      break;
    }
    for (int i = 0; i < 3; ++i)
      T[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    T[1] = sigma_c; // constant by construction; removes the drift of the stages
    if (k.m == 1.0)
      T[2] = sigma_c;
    e += h;
    r.axial_strain = e;
    r.axial_over_lateral = T[0] / T[1];
    r.out_of_plane_over_lateral = T[2] / T[1];
    if (!(T[0] < 0 && T[1] < 0 && T[2] < 0))
    {
      r.stop_reason = "a principal stress becomes tensile";
      break;
    }
    const double big = std::max({-T[0], -T[1], -T[2]});
    const double small = std::min({-T[0], -T[1], -T[2]});
    if (!(big / small < o.maximum_stress_ratio))
    {
      std::ostringstream m;
      m << "the stress ratio exceeds " << o.maximum_stress_ratio;
      r.stop_reason = m.str();
      break;
    }
    if (!path_rate(c, T, k, x, dT))
    {
      r.stop_reason = "no lateral strain rate keeps the lateral stress constant";
      break;
    }
    const double relative_rate = norm(dT) / norm(T);
    // Close to a stationary state: find it exactly from its own conditions.
    // Accept it only if it is where the path is heading (a few per cent away).
    if (relative_rate < 1e-3 && !tried_refinement_at)
    {
      double a = T[0] / T[1], b = T[2] / T[1], xx = x;
      if (refine_stationary(c, k, a, b, xx) && std::abs(a - T[0] / T[1]) < 0.02 * a &&
          std::abs(b - T[2] / T[1]) < 0.02 * std::abs(b))
      {
        r.stationary = true;
        fill_stationary_quantities(r, k, {a * sigma_c, sigma_c, b * sigma_c}, xx);
        return r;
      }
      tried_refinement_at = true;
    }
    if (relative_rate >= 1e-3)
      tried_refinement_at = false;
    if (relative_rate < 1e-9)
    {
      r.stationary = true;
      fill_stationary_quantities(r, k, T, x);
      return r;
    }
  }
  if (r.stop_reason.empty())
    r.stop_reason = "still changing at the strain limit";
  const double big = std::max({-T[0], -T[1], -T[2]});
  const double small = std::min({-T[0], -T[1], -T[2]});
  r.stress_ratio = small > 0 ? big / small : 0.0;
  return r;
}

AdmissibilityReport check_admissibility(const HypoplasticConstants& c,
                                        const AdmissibilityOptions& o)
{
  AdmissibilityReport rep;
  rep.constants = c;
  for (LoadingPath p :
       {LoadingPath::triaxial_compression, LoadingPath::triaxial_extension,
        LoadingPath::plane_strain_biaxial})
    rep.paths[static_cast<int>(p)] = integrate_path(c, p, o);
  return rep;
}

std::string format_admissibility_report(const AdmissibilityReport& rep)
{
  std::ostringstream s;
  s << std::setprecision(6);
  s << "Admissibility of C1..C4 = " << rep.constants.C1 << ", " << rep.constants.C2
    << ", " << rep.constants.C3 << ", " << rep.constants.C4
    << " (eq. 3.27 from the isotropic state, constant lateral stress)\n";
  for (const auto& r : rep.paths)
  {
    s << "  " << path_name(r.path) << ":\n"
      << "    initial stiffness E_i/|sigma_c| = " << r.initial_stiffness_ratio
      << ", initial Poisson ratio " << r.initial_poisson_ratio
      << (r.path == LoadingPath::plane_strain_biaxial ? " (in plane)" : "") << "\n";
    if (r.stationary)
    {
      s << "    stationary at " << std::setprecision(4) << 100 * r.axial_strain
        << " % axial strain: sigma_major/sigma_minor = " << std::setprecision(6)
        << r.stress_ratio << " (phi = " << std::setprecision(4) << r.friction_angle
        << " deg)";
      if (r.path == LoadingPath::plane_strain_biaxial)
        s << std::setprecision(6) << ", sigma1/sigma2 = " << r.axial_over_lateral
          << ", sigma33/sigma2 = " << r.out_of_plane_over_lateral;
      s << "\n    dilatancy rate eps_v_rate/|eps1_rate| = " << std::setprecision(6)
        << r.dilatancy_rate << " (psi = " << std::setprecision(4) << r.dilatancy_angle
        << " deg, "
        << (r.path == LoadingPath::plane_strain_biaxial
                ? "sin psi = eps_v_rate/|eps1_rate - eps2_rate|"
                : "tan psi = eps_v_rate/|eps1_rate|")
        << ")\n";
    }
    else
    {
      s << "    no stationary state up to " << std::setprecision(4)
        << 100 * r.maximum_axial_strain << " % axial strain (" << r.stop_reason << " at "
        << 100 * r.axial_strain << " %";
      if (r.stress_ratio > 0)
        s << ", sigma_major/sigma_minor = " << std::setprecision(6) << r.stress_ratio;
      s << ")\n";
    }
    s << std::setprecision(6);
  }
  return s.str();
}

std::string admissibility_summary(const HypoplasticConstants& constants, bool& warning,
                                  CalibrationTest calibrated_test,
                                  double calibrated_friction_angle)
{
  const AdmissibilityReport rep = check_admissibility(constants);
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  const char* short_names[3] = {"TC", "TE", "PS"};
  for (int i = 0; i < 3; ++i)
  {
    const auto& r = rep.paths[i];
    s << (i ? "; " : "") << short_names[i] << " ";
    if (r.stationary)
      s << "phi = " << r.friction_angle << " deg (ratio " << std::setprecision(2)
        << r.stress_ratio << std::setprecision(1) << ")";
    else
      s << "no stationary state up to " << std::setprecision(0)
        << 100 * r.maximum_axial_strain << std::setprecision(1) << " %";
  }
  const auto& ps = rep.paths[static_cast<int>(LoadingPath::plane_strain_biaxial)];
  warning = false;
  if (!ps.stationary)
  {
    warning = true;
    s << " -- WARNING: the plane-strain path has no stationary state; a plane-strain "
         "analysis with these constants has no limit load";
  }
  else if (calibrated_test != CalibrationTest::none &&
           std::abs(ps.friction_angle - calibrated_friction_angle) >
               friction_angle_margin)
  {
    warning = true;
    s << " -- WARNING: plane strain mobilises phi = " << ps.friction_angle
      << " deg, the constants were calibrated for phi = " << calibrated_friction_angle
      << " deg in "
      << (calibrated_test == CalibrationTest::triaxial ? "triaxial compression"
                                                       : "plane strain")
      << " (margin " << friction_angle_margin << " deg)";
  }
  return s.str();
}

} // namespace cosserat::material
