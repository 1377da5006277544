#include "material/hypoplastic_law.h"
#include "material/runge_kutta.h"

#include <algorithm>
#include <cmath>

namespace cosserat::material
{
namespace
{
using runge_kutta::n_y;
using runge_kutta::Sensitivity;
using runge_kutta::Vector;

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
  Vector dE;
  for (unsigned int i = 0; i < n_generalized; ++i)
    dE[i] = increment[i];
  const auto inc = make_increment(dE, law.l2, start.void_ratio);
  return runge_kutta::integrate_increment(
      [&](const Vector& y, double t, Vector& F) { return rhs(law, inc, y, t, F); },
      [&](const Vector& y, const Sensitivity& dy, double t, Vector& F, Sensitivity& dF)
      { return rhs_with_sensitivity(law, inc, y, dy, t, F, dF); },
      [&](const Vector& Y, Tangent& K) {
        linear_tangent(law, Y, std::isfinite(start.void_ratio) ? start.void_ratio : 0.6,
                       K);
      },
      std::abs(C.C1), l, controls, start, increment, end, tangent, fixed_substeps);
}

} // namespace cosserat::material
