#include "material/hypoplastic_law.h"
#include "material/runge_kutta.h"

#include <algorithm>
#include <cmath>

namespace cosserat::material
{
namespace
{
using runge_kutta::copy_tangent;
using runge_kutta::failure;
using runge_kutta::finite_input;
using runge_kutta::n_y;
using runge_kutta::Sensitivity;
using runge_kutta::Vector;
using runge_kutta::weighted_norm;

struct LawData
{
  HypoplasticConstants C;
  double l2;
  bool with_void_ratio;
  VoidRatioDependence vr;
  double min_tr_T; // -3 * minimum pressure
};

/// Everything the rate needs that is fixed over one increment.
struct IncrementData
{
  Vector dE;    // (dE11, dE22, dE33, dE12, dE21, dk1, dk2)
  double tr_dE; // trace of the strain increment
  double N;     // sqrt(dE:dE + l^2 dk.dk)
  Vector dN;    // dN/d(dE_j); zero at N = 0, which is what a central
                // difference of the even function N gives there
  double e0;    // void ratio at the start
};

IncrementData make_increment(const Vector& dE, double l2, double e0)
{
  IncrementData inc;
  inc.dE = dE;
  inc.tr_dE = dE[0] + dE[1] + dE[2];
  double sq = 0;
  for (int i = 0; i < 5; ++i)
    sq += dE[i] * dE[i];
  sq += l2 * (dE[5] * dE[5] + dE[6] * dE[6]);
  inc.N = std::sqrt(sq);
  for (int j = 0; j < n_y; ++j)
    inc.dN[j] = inc.N > 0 ? (j < 5 ? 1.0 : l2) * dE[j] / inc.N : 0.0;
  inc.e0 = e0;
  return inc;
}

/// Scalars of the rate at one stage.
struct RateScalars
{
  double trT, inv_trT, P, a, b, c4, fe, dfe_dtr;
};

/// Returns false when the mean stress is not compressive enough for the
/// rate to be defined.
inline bool rate_scalars(const LawData& law, const IncrementData& inc, const Vector& Y,
                         double t, RateScalars& r)
{
  r.trT = Y[0] + Y[1] + Y[2];
  if (!(r.trT < law.min_tr_T))
    return false;
  r.inv_trT = 1.0 / r.trT;
  r.P = 0;
  for (int i = 0; i < n_y; ++i)
    r.P += Y[i] * inc.dE[i];
  r.fe = 1.0;
  r.dfe_dtr = 0.0;
  if (law.with_void_ratio)
  {
    // eq. 4.32 integrated exactly along the increment
    const double ex = std::exp(t * inc.tr_dE);
    const double e = (1.0 + inc.e0) * ex - 1.0;
    const double slope =
        (1.0 - law.vr.a) / (law.vr.critical_void_ratio - law.vr.minimum_void_ratio);
    r.fe = slope * (e - law.vr.minimum_void_ratio) + law.vr.a;
    r.dfe_dtr = slope * (1.0 + inc.e0) * t * ex;
  }
  r.a = law.C.C1 * r.trT;
  r.b = law.C.C2 * inc.tr_dE + law.C.C3 * r.P * r.inv_trT;
  r.c4 = law.C.C4 * inc.N * r.fe;
  return true;
}

/// Right-hand side of the local ODE dY/dt = F(Y), t in [0, 1], for the
/// strain increment held fixed over the step.
inline bool rhs(const LawData& law, const IncrementData& inc, const Vector& Y, double t,
                Vector& F)
{
  RateScalars r;
  if (!rate_scalars(law, inc, Y, t, r))
    return false;
  const double beta = r.b + 2.0 * r.c4;
  const double iso = r.c4 * r.trT * (1.0 / 3.0);
  for (int i = 0; i < 5; ++i)
    F[i] = r.a * inc.dE[i] + beta * Y[i];
  for (int i = 0; i < 3; ++i)
    F[i] -= iso;
  for (int i = 5; i < 7; ++i)
    F[i] = r.a * law.l2 * inc.dE[i] + beta * Y[i];
  return true;
}

/// The same right-hand side and its derivative along the sensitivity:
/// dF_j = dF/dY S_j + dF/d(dE_j).
inline bool rhs_with_sensitivity(const LawData& law, const IncrementData& inc,
                                 const Vector& Y, const Sensitivity& S, double t,
                                 Vector& F, Sensitivity& dF)
{
  RateScalars r;
  if (!rate_scalars(law, inc, Y, t, r))
    return false;
  const double beta = r.b + 2.0 * r.c4;
  const double iso = r.c4 * r.trT * (1.0 / 3.0);
  const double al2 = r.a * law.l2;
  for (int i = 0; i < 5; ++i)
    F[i] = r.a * inc.dE[i] + beta * Y[i];
  for (int i = 0; i < 3; ++i)
    F[i] -= iso;
  for (int i = 5; i < 7; ++i)
    F[i] = al2 * inc.dE[i] + beta * Y[i];

  const auto& C = law.C;
  for (int j = 0; j < n_y; ++j)
  {
    const Vector& s = S[j];
    Vector& d = dF[j];
    const double dtr = s[0] + s[1] + s[2];
    double dP = Y[j];
    for (int k = 0; k < n_y; ++k)
      dP += s[k] * inc.dE[k];
    const double da = C.C1 * dtr;
    const double db =
        (j < 3 ? C.C2 : 0.0) + C.C3 * (dP - r.P * r.inv_trT * dtr) * r.inv_trT;
    const double dc4 = C.C4 * (inc.dN[j] * r.fe + (j < 3 ? inc.N * r.dfe_dtr : 0.0));
    const double dbeta = db + 2.0 * dc4;
    const double diso = (dc4 * r.trT + r.c4 * dtr) * (1.0 / 3.0);
    for (int i = 0; i < 5; ++i)
      d[i] = da * inc.dE[i] + dbeta * Y[i] + beta * s[i];
    for (int i = 0; i < 3; ++i)
      d[i] -= diso;
    for (int i = 5; i < 7; ++i)
      d[i] = da * law.l2 * inc.dE[i] + dbeta * Y[i] + beta * s[i];
    d[j] += j < 5 ? r.a : al2;
  }
  return true;
}

/// n RK4 steps of the law's rate over the increment (material/runge_kutta.h).
bool rk4(const LawData& law, const IncrementData& inc, const Vector& Y0, unsigned int n,
         Vector& Y)
{
  return runge_kutta::integrate([&](const Vector& y, double t, Vector& F)
                                { return rhs(law, inc, y, t, F); },
                                Y0, n, Y);
}

/// The same, with the exact derivative of the update.
bool rk4_with_sensitivity(const LawData& law, const IncrementData& inc, const Vector& Y0,
                          unsigned int n, Vector& Y, Sensitivity& S)
{
  return runge_kutta::integrate_with_sensitivity(
      [&](const Vector& y, const Sensitivity& dy, double t, Vector& F, Sensitivity& dF)
      { return rhs_with_sensitivity(law, inc, y, dy, t, F, dF); },
      Y0, n, Y, S);
}

/// Tangent of a zero increment (the linear part of the rate) at @p Y.
/// Used as the fallback tangent; finite whenever trT < 0.
void linear_tangent(const LawData& law, const Vector& Y, double e0, Tangent& tangent)
{
  const auto inc = make_increment(Vector{}, law.l2, e0);
  Sensitivity zero{}, dF;
  Vector F;
  rhs_with_sensitivity(law, inc, Y, zero, 0.0, F, dF);
  for (int i = 0; i < n_y; ++i)
    for (int j = 0; j < n_y; ++j)
      tangent(i, j) = dF[j][i];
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
  return integrate_with_substeps(start, increment, end, tangent, 0);
}

IntegrationResult MicropolarHypoplasticLaw::integrate_with_substeps(
    const State& start, const StrainIncrement& increment, State& end, Tangent* tangent,
    unsigned int fixed_substeps) const noexcept
{
  const LawData law{C, l * l, with_void_ratio, vr, -3.0 * controls.minimum_pressure};
  const Vector Y0 = start.generalized();
  end = start;

  auto fail = [&](const char* reason, double factor)
  {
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
      if (!is_finite(*tangent))
      {
        // stresses near the overflow limit: any finite matrix will do, the
        // host cuts the step
        *tangent = Tangent{};
        for (unsigned int i = 0; i < n_generalized; ++i)
          (*tangent)(i, i) = std::abs(C.C1) * (i < n_stress ? 1.0 : l * l);
      }
    }
    return failure(reason, factor);
  };
  // the last guard: no non-finite value leaves the law
  const char* overflow = "the update overflowed: a non-finite stress, void ratio or "
                         "tangent at the end of the increment";

  if (!finite_input(start, increment))
    return fail("non-finite value in the start state or the strain increment", 0.25);
  if (!(Y0[0] + Y0[1] + Y0[2] < law.min_tr_T))
    return fail("mean stress at the start of the increment is not compressive", 0.25);

  Vector dE;
  for (unsigned int i = 0; i < n_generalized; ++i)
    dE[i] = increment[i];
  const auto inc = make_increment(dE, law.l2, start.void_ratio);

  const double inv_l = 1.0 / l;
  const double scale0 =
      std::max(weighted_norm(Y0, inv_l), 3.0 * controls.minimum_pressure);

  // First guess of the substep count from the relative rate at the start:
  // one RK4 step per relative stress change of about 0.1 keeps the local
  // error near the default tolerance.
  Vector F0;
  rhs(law, inc, Y0, 0.0, F0);
  const double relative_rate = weighted_norm(F0, inv_l) / scale0;
  const double rho = 0.2 * std::pow(controls.tolerance / 1e-6, 0.2);
  const double first_guess = relative_rate / rho;
  if (fixed_substeps > 0 && first_guess <= 1.25 * fixed_substeps &&
      fixed_substeps <= controls.max_substeps)
  {
    // frozen count: one pass, smooth in the increment
    Vector Yn;
    IntegrationResult result;
    result.n_substeps = fixed_substeps;
    if (first_guess > fixed_substeps)
    {
      // kept below the count this increment would choose: accepted for
      // smoothness, but no error estimate vouches for it
      result.status = Status::unreliable;
      result.message = "frozen substep count below the first guess of this increment; "
                       "local error not checked";
    }
    if (tangent)
    {
      Sensitivity S;
      if (!rk4_with_sensitivity(law, inc, Y0, fixed_substeps, Yn, S))
        return fail("mean stress reached zero or tension during the increment", 0.25);
      copy_tangent(S, *tangent);
    }
    else if (!rk4(law, inc, Y0, fixed_substeps, Yn))
      return fail("mean stress reached zero or tension during the increment", 0.25);
    end.set_generalized(Yn);
    end.void_ratio = updated_void_ratio(start.void_ratio, increment);
    end.accumulated_deviatoric_strain =
        start.accumulated_deviatoric_strain + equivalent_deviatoric_strain(increment);
    if (!is_finite(end) || (tangent && !is_finite(*tangent)))
      return fail(overflow, 0.25);
    return result;
  }
  unsigned int n = std::max(1u, static_cast<unsigned int>(std::ceil(first_guess)));
  // within a step the count only grows
  n = std::min(std::max(n, fixed_substeps), controls.max_substeps);

  // The substep count from step doubling (runge_kutta::step_doubling).
  Vector Yn;
  double err = 0;
  if (const char* why = runge_kutta::step_doubling(
          [&](unsigned int m, Vector& Y) { return rk4(law, inc, Y0, m, Y); }, controls,
          scale0, inv_l, "mean stress reached zero or tension during the increment", n,
          Yn, err))
    return fail(why, 0.25);

  IntegrationResult result;
  result.n_substeps = n;
  result.error_estimate = err;
  result.step_factor = runge_kutta::step_factor_for_error(err, controls.tolerance);

  if (tangent)
  {
    // Same discrete update, now with its exact derivative with respect to
    // the increment.
    Sensitivity S;
    rk4_with_sensitivity(law, inc, Y0, n, Yn, S);
    copy_tangent(S, *tangent);
  }

  end.set_generalized(Yn);
  end.void_ratio = updated_void_ratio(start.void_ratio, increment);
  end.accumulated_deviatoric_strain =
      start.accumulated_deviatoric_strain + equivalent_deviatoric_strain(increment);
  if (!is_finite(end) || (tangent && !is_finite(*tangent)) ||
      !std::isfinite(result.error_estimate))
    return fail(overflow, 0.25);
  return result;
}

} // namespace cosserat::material
