#include "material/hypoplastic_law.h"

#include "material/dual_number.h"

#include <algorithm>
#include <cmath>

namespace cosserat::material
{
namespace
{
constexpr int n_y = n_generalized;
constexpr double error_safety = 0.5; // (T11, T22, T33, T12, T21, M31, M32)
using Vector = std::array<double, n_y>;
using Dual7 = Dual<n_y>;

/// Everything the rate needs that is fixed over one increment.
template <typename S>
struct IncrementData
{
  std::array<S, n_y> dE; // (dE11, dE22, dE33, dE12, dE21, dk1, dk2)
  S tr_dE;               // trace of the strain increment
  S N;                   // sqrt(dE:dE + l^2 dk.dk)
  double e0;             // void ratio at the start
};

struct LawData
{
  HypoplasticConstants C;
  double l2;
  bool with_void_ratio;
  VoidRatioDependence vr;
  double min_tr_T; // -3 * minimum pressure
};

/// Right-hand side of the local ODE dY/dt = F(Y, t), t in [0, 1], for the
/// strain increment held fixed over the step. Returns false when the mean
/// stress is not compressive enough for the rate to be defined.
template <typename S>
inline bool rhs(const LawData& law, const IncrementData<S>& inc, const std::array<S, n_y>& Y,
                double t, std::array<S, n_y>& F)
{
  const S trT = Y[0] + Y[1] + Y[2];
  if (!(value(trT) < law.min_tr_T))
    return false;

  S P = Y[0] * inc.dE[0];
  for (int i = 1; i < n_y; ++i)
    P += Y[i] * inc.dE[i];

  S c4 = law.C.C4 * inc.N;
  if (law.with_void_ratio)
  {
    // eq. 4.32 integrated exactly along the increment
    const S e = (1.0 + inc.e0) * exp(t * inc.tr_dE) - 1.0;
    const double slope = (1.0 - law.vr.a) /
                         (law.vr.critical_void_ratio - law.vr.minimum_void_ratio);
    const S fe = slope * (e - law.vr.minimum_void_ratio) + law.vr.a;
    c4 = c4 * fe;
  }
  const S a = law.C.C1 * trT;
  const S b = law.C.C2 * inc.tr_dE + law.C.C3 * (P / trT);
  const S third_trT = trT * (1.0 / 3.0);

  for (int i = 0; i < 3; ++i)
    F[i] = a * inc.dE[i] + b * Y[i] + c4 * (2.0 * Y[i] - third_trT);
  for (int i = 3; i < 5; ++i)
    F[i] = a * inc.dE[i] + (b + 2.0 * c4) * Y[i];
  const S a_m = a * law.l2;
  for (int i = 5; i < 7; ++i)
    F[i] = a_m * inc.dE[i] + (b + 2.0 * c4) * Y[i];
  return true;
}

/// n classical Runge-Kutta steps over t in [0, 1]. Returns false if the
/// rate was undefined somewhere on the way.
template <typename S>
bool runge_kutta(const LawData& law, const IncrementData<S>& inc, const std::array<S, n_y>& Y0,
                 unsigned int n, std::array<S, n_y>& Y)
{
  Y = Y0;
  const double h = 1.0 / n;
  std::array<S, n_y> k1, k2, k3, k4, tmp;
  for (unsigned int s = 0; s < n; ++s)
  {
    const double t = s * h;
    if (!rhs(law, inc, Y, t, k1))
      return false;
    for (int i = 0; i < n_y; ++i)
      tmp[i] = Y[i] + (0.5 * h) * k1[i];
    if (!rhs(law, inc, tmp, t + 0.5 * h, k2))
      return false;
    for (int i = 0; i < n_y; ++i)
      tmp[i] = Y[i] + (0.5 * h) * k2[i];
    if (!rhs(law, inc, tmp, t + 0.5 * h, k3))
      return false;
    for (int i = 0; i < n_y; ++i)
      tmp[i] = Y[i] + h * k3[i];
    if (!rhs(law, inc, tmp, t + h, k4))
      return false;
    for (int i = 0; i < n_y; ++i)
      Y[i] += (h / 6.0) * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
  }
  for (int i = 0; i < n_y; ++i)
    if (!std::isfinite(value(Y[i])))
      return false;
  return true;
}

template <typename S>
IncrementData<S> make_increment(const std::array<S, n_y>& dE, double l2, double e0)
{
  IncrementData<S> inc;
  inc.dE = dE;
  inc.tr_dE = dE[0] + dE[1] + dE[2];
  S sq = dE[0] * dE[0];
  for (int i = 1; i < 5; ++i)
    sq += dE[i] * dE[i];
  sq += l2 * (dE[5] * dE[5] + dE[6] * dE[6]);
  inc.N = norm_from_square(sq);
  inc.e0 = e0;
  return inc;
}

/// Norm with couple stresses scaled by 1/l, so both parts are stresses.
double weighted_norm(const Vector& y, double inv_l)
{
  double s = 0;
  for (int i = 0; i < 5; ++i)
    s += y[i] * y[i];
  s += inv_l * inv_l * (y[5] * y[5] + y[6] * y[6]);
  return std::sqrt(s);
}

Vector to_vector(const State& s)
{
  return {s.stress[0],        s.stress[1],        s.stress[2], s.stress[3],
          s.stress[4],        s.couple_stress[0], s.couple_stress[1]};
}

void from_vector(const Vector& y, State& s)
{
  for (int i = 0; i < 5; ++i)
    s.stress[i] = y[i];
  s.couple_stress = {y[5], y[6]};
}

bool finite_input(const State& s, const StrainIncrement& inc)
{
  bool ok = std::isfinite(s.void_ratio) && std::isfinite(s.accumulated_deviatoric_strain);
  for (double x : s.stress)
    ok = ok && std::isfinite(x);
  for (double x : s.couple_stress)
    ok = ok && std::isfinite(x);
  for (unsigned int i = 0; i < n_generalized; ++i)
    ok = ok && std::isfinite(inc[i]);
  return ok;
}

/// Tangent of a zero increment (the linear part of the rate) at @p Y.
/// Used as the fallback tangent; finite whenever trT < 0.
void linear_tangent(const LawData& law, const Vector& Y, double e0, Tangent& tangent)
{
  std::array<Dual7, n_y> dE;
  for (int j = 0; j < n_y; ++j)
    dE[j] = Dual7::variable(0.0, j);
  const auto inc = make_increment(dE, law.l2, e0);
  std::array<Dual7, n_y> Yd, F;
  for (int i = 0; i < n_y; ++i)
    Yd[i] = Dual7(Y[i]);
  rhs(law, inc, Yd, 0.0, F);
  for (int i = 0; i < n_y; ++i)
    for (int j = 0; j < n_y; ++j)
      tangent(i, j) = F[i].d[j];
}

IntegrationResult failure(const char* reason, double factor)
{
  IntegrationResult r;
  r.status = Status::failed;
  r.reason = reason;
  r.suggested_step_factor = factor;
  return r;
}

} // namespace

MicropolarHypoplasticLaw::MicropolarHypoplasticLaw(const HypoplasticConstants& constants,
                                                   double internal_length,
                                                   const IntegrationControls& controls)
    : C(constants), l(internal_length), with_void_ratio(false), controls(controls)
{
}

MicropolarHypoplasticLaw::MicropolarHypoplasticLaw(const HypoplasticConstants& constants,
                                                   double internal_length,
                                                   const VoidRatioDependence& vr,
                                                   const IntegrationControls& controls)
    : C(constants), l(internal_length), with_void_ratio(true), vr(vr), controls(controls)
{
}

std::string MicropolarHypoplasticLaw::name() const
{
  return with_void_ratio ? "micropolar hypoplastic void ratio" : "micropolar hypoplastic";
}

void MicropolarHypoplasticLaw::rate(const std::array<double, n_generalized>& stress,
                                    double void_ratio, const StrainIncrement& increment,
                                    std::array<double, n_generalized>& stress_rate) const
{
  const LawData law{C, l * l, with_void_ratio, vr, -3.0 * controls.minimum_pressure};
  Vector dE;
  for (unsigned int i = 0; i < n_generalized; ++i)
    dE[i] = increment[i];
  const auto inc = make_increment(dE, law.l2, void_ratio);
  if (!rhs(law, inc, stress, 0.0, stress_rate))
    stress_rate.fill(0.0);
}

IntegrationResult MicropolarHypoplasticLaw::integrate(const State& start,
                                                      const StrainIncrement& increment,
                                                      State& end,
                                                      Tangent* tangent) const noexcept
{
  const LawData law{C, l * l, with_void_ratio, vr, -3.0 * controls.minimum_pressure};
  const Vector Y0 = to_vector(start);
  end = start;

  auto fail = [&](const char* reason, double factor) {
    end = start;
    if (tangent)
    {
      // Linear part at the start state, or at an isotropic state of the
      // same magnitude when the start state itself is not compressive.
      Vector Yf = Y0;
      if (!(Y0[0] + Y0[1] + Y0[2] < law.min_tr_T) || !finite_input(start, increment))
      {
        const double p = std::max(controls.minimum_pressure,
                                  std::isfinite(weighted_norm(Y0, 1.0 / l))
                                      ? weighted_norm(Y0, 1.0 / l) / std::sqrt(3.0)
                                      : controls.minimum_pressure);
        Yf = {-p, -p, -p, 0, 0, 0, 0};
      }
      linear_tangent(law, Yf, std::isfinite(start.void_ratio) ? start.void_ratio : 0.6,
                     *tangent);
    }
    return failure(reason, factor);
  };

  if (!finite_input(start, increment))
    return fail("non-finite value in the start state or the strain increment", 0.25);
  if (!(Y0[0] + Y0[1] + Y0[2] < law.min_tr_T))
    return fail("mean stress at the start of the increment is not compressive", 0.25);

  Vector dE;
  for (unsigned int i = 0; i < n_generalized; ++i)
    dE[i] = increment[i];
  const auto inc = make_increment(dE, law.l2, start.void_ratio);

  const double inv_l = 1.0 / l;
  const double scale0 = std::max(weighted_norm(Y0, inv_l), 3.0 * controls.minimum_pressure);

  // First guess of the substep count from the relative rate at the start:
  // one RK4 step per relative stress change of about 0.1 keeps the local
  // error near the default tolerance.
  Vector F0;
  rhs(law, inc, Y0, 0.0, F0);
  const double relative_rate = weighted_norm(F0, inv_l) / scale0;
  const double rho = 0.12 * std::pow(controls.tolerance / 1e-6, 0.2);
  unsigned int n = std::max(1u, static_cast<unsigned int>(std::ceil(relative_rate / rho)));
  n = std::min(n, controls.max_substeps);

  // Step-doubling check: the RK4 error of Y_n is about 16/15 of its
  // distance to Y_2n. Far from the asymptotic regime (a few substeps over a
  // large increment) that estimate can be low by a factor of a few, hence
  // the safety factor.
  Vector Yn, Y2n;
  if (!runge_kutta(law, inc, Y0, n, Yn))
    return fail("mean stress reached zero or tension during the increment", 0.25);
  double err = 0;
  while (true)
  {
    if (!runge_kutta(law, inc, Y0, 2 * n, Y2n))
      return fail("mean stress reached zero or tension during the increment", 0.25);
    Vector diff;
    for (int i = 0; i < n_y; ++i)
      diff[i] = Y2n[i] - Yn[i];
    const double scale = std::max(scale0, weighted_norm(Yn, inv_l));
    err = (16.0 / 15.0) * weighted_norm(diff, inv_l) / scale;
    if (err <= error_safety * controls.tolerance)
      break;
    if (2 * n > controls.max_substeps)
      return fail("substepping did not reach the tolerance", 0.25);
    n *= 2;
    Yn = Y2n;
  }

  IntegrationResult result;
  result.n_substeps = n;
  result.error_estimate = err;
  result.suggested_step_factor =
      err > 0 ? std::min(2.0, 0.9 * std::pow(error_safety * controls.tolerance / err, 0.2)) : 2.0;

  if (tangent)
  {
    // Same discrete update with duals: its derivative is the exact
    // derivative of the returned stress with respect to the increment.
    std::array<Dual7, n_y> dEd, Y0d, Yd;
    for (int j = 0; j < n_y; ++j)
    {
      dEd[j] = Dual7::variable(dE[j], j);
      Y0d[j] = Dual7(Y0[j]);
    }
    const auto incd = make_increment(dEd, law.l2, start.void_ratio);
    runge_kutta(law, incd, Y0d, n, Yd);
    for (int i = 0; i < n_y; ++i)
    {
      Yn[i] = Yd[i].v;
      for (int j = 0; j < n_y; ++j)
        (*tangent)(i, j) = Yd[i].d[j];
    }
  }

  from_vector(Yn, end);
  end.void_ratio = updated_void_ratio(start.void_ratio, increment);
  end.accumulated_deviatoric_strain =
      start.accumulated_deviatoric_strain + equivalent_deviatoric_strain(increment);
  return result;
}

} // namespace cosserat::material
