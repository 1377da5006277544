#include "material/wu_law.h"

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
using Matrix = std::array<Vector, n_y>;

struct LawData
{
  WuConstants C;
  double l2;       // l^2
  double half_il2; // 1/(2 l^2): M^2/l^2 with M:M = m.m
  double min_tr_T; // -3 * minimum pressure
};

LawData make_law_data(const WuConstants& C, double l, const IntegrationControls& c)
{
  return {C, l * l, 0.5 / (l * l), -3.0 * c.minimum_pressure};
}

/// Everything the rate needs that is fixed over one increment.
struct IncrementData
{
  Vector dE; // (dE11, dE22, dE33, dE12, dE21, dk1, dk2)
  double N;  // sqrt(dE:dE + l^2 dk.dk)
  Vector dN; // dN/d(dE_j); zero at N = 0, the central difference of the
             // even function N there
};

IncrementData make_increment(const Vector& dE, double l2)
{
  IncrementData inc;
  inc.dE = dE;
  double sq = 0;
  for (int i = 0; i < 5; ++i)
    sq += dE[i] * dE[i];
  sq += l2 * (dE[5] * dE[5] + dE[6] * dE[6]);
  inc.N = std::sqrt(sq);
  for (int j = 0; j < n_y; ++j)
    inc.dN[j] = inc.N > 0 ? (j < 5 ? 1.0 : l2) * dE[j] / inc.N : 0.0;
  return inc;
}

/// The quadratic part R(Y) = (T^2 - M^2/l^2, (sym T + T33 I) m) of the
/// C3 term (the C4 term is R minus multiples of Y and I), and its Jacobian
/// dR[i][k] = dR_i/dY_k if @p dR is not null.
inline void quadratic(const Vector& Y, double h, Vector& R, Matrix* dR)
{
  const double T11 = Y[0], T22 = Y[1], T33 = Y[2], T12 = Y[3], T21 = Y[4];
  const double m1 = Y[5], m2 = Y[6];
  const double s = T11 + T22, tau = 0.5 * (T12 + T21);
  R[0] = T11 * T11 + T12 * T21 + h * m1 * m1;
  R[1] = T22 * T22 + T12 * T21 + h * m2 * m2;
  R[2] = T33 * T33 + h * (m1 * m1 + m2 * m2);
  R[3] = T12 * s + h * m1 * m2;
  R[4] = T21 * s + h * m1 * m2;
  R[5] = (T11 + T33) * m1 + tau * m2;
  R[6] = tau * m1 + (T22 + T33) * m2;
  if (!dR)
    return;
  Matrix& d = *dR;
  d[0] = {2 * T11, 0, 0, T21, T12, 2 * h * m1, 0};
  d[1] = {0, 2 * T22, 0, T21, T12, 0, 2 * h * m2};
  d[2] = {0, 0, 2 * T33, 0, 0, 2 * h * m1, 2 * h * m2};
  d[3] = {T12, T12, 0, s, 0, h * m2, h * m1};
  d[4] = {T21, T21, 0, 0, s, h * m2, h * m1};
  d[5] = {m1, 0, m1, 0.5 * m2, 0.5 * m2, T11 + T33, tau};
  d[6] = {0, m2, m2, 0.5 * m1, 0.5 * m1, tau, T22 + T33};
}

/// Scalars of the rate at one stage. With them
///   F_i = C1 a_i trT dE_i + beta Y_i + gamma R_i + iso [i < 3],
/// a_i = 1 for the stresses and l^2 for the couple stresses, because
/// T*^2 = T^2 - 2/3 trT T + trT^2/9 I and T*M + MT* = TM + MT - 2/3 trT M.
struct RateScalars
{
  double trT, inv_trT, P, beta, gamma, iso;
  Vector R;
};

/// Returns false when the mean stress is not compressive enough for the
/// rate to be defined.
inline bool rate_scalars(const LawData& law, const IncrementData& inc, const Vector& Y,
                         RateScalars& r, Matrix* dR)
{
  r.trT = Y[0] + Y[1] + Y[2];
  if (!(r.trT < law.min_tr_T))
    return false;
  r.inv_trT = 1.0 / r.trT;
  r.P = 0;
  for (int i = 0; i < n_y; ++i)
    r.P += Y[i] * inc.dE[i];
  const auto& C = law.C;
  r.beta = C.C2 * r.P * r.inv_trT - (2.0 / 3.0) * C.C4 * inc.N;
  r.gamma = (C.C3 + C.C4) * inc.N * r.inv_trT;
  r.iso = (C.C4 / 9.0) * inc.N * r.trT;
  quadratic(Y, law.half_il2, r.R, dR);
  return true;
}

/// Right-hand side of the local ODE dY/dt = F(Y), t in [0, 1], for the
/// strain increment held fixed over the step.
inline bool rhs(const LawData& law, const IncrementData& inc, const Vector& Y, Vector& F)
{
  RateScalars r;
  if (!rate_scalars(law, inc, Y, r, nullptr))
    return false;
  const double a = law.C.C1 * r.trT;
  for (int i = 0; i < n_y; ++i)
    F[i] = (i < 5 ? a : a * law.l2) * inc.dE[i] + r.beta * Y[i] + r.gamma * r.R[i];
  for (int i = 0; i < 3; ++i)
    F[i] += r.iso;
  return true;
}

/// The same right-hand side and its derivative along the sensitivity:
/// dF_j = dF/dY S_j + dF/d(dE_j), with the 7x7 Jacobian dF/dY written out.
inline bool rhs_with_sensitivity(const LawData& law, const IncrementData& inc,
                                 const Vector& Y, const Sensitivity& S, Vector& F,
                                 Sensitivity& dF)
{
  RateScalars r;
  Matrix dR;
  if (!rate_scalars(law, inc, Y, r, &dR))
    return false;
  const auto& C = law.C;
  const double a = C.C1 * r.trT;
  for (int i = 0; i < n_y; ++i)
    F[i] = (i < 5 ? a : a * law.l2) * inc.dE[i] + r.beta * Y[i] + r.gamma * r.R[i];
  for (int i = 0; i < 3; ++i)
    F[i] += r.iso;

  // J[i][k] = dF_i/dY_k; trT depends on Y_0..Y_2, P on all Y
  const double inv2 = r.inv_trT * r.inv_trT;
  const double c34N = (C.C3 + C.C4) * inc.N;
  Matrix J;
  for (int i = 0; i < n_y; ++i)
  {
    const double ai = i < 5 ? 1.0 : law.l2;
    for (int k = 0; k < n_y; ++k)
    {
      const bool k_tr = k < 3;
      double v = C.C2 * inc.dE[k] * r.inv_trT * Y[i] + r.gamma * dR[i][k];
      if (k_tr)
        v += C.C1 * ai * inc.dE[i] - C.C2 * r.P * inv2 * Y[i] - c34N * r.R[i] * inv2 +
             (i < 3 ? (C.C4 / 9.0) * inc.N : 0.0);
      J[i][k] = v;
    }
    J[i][i] += r.beta;
  }
  // explicit dependence on the increment: dE itself, P and N
  Vector Nfactor;
  for (int i = 0; i < n_y; ++i)
    Nfactor[i] = (C.C3 + C.C4) * r.R[i] * r.inv_trT - (2.0 / 3.0) * C.C4 * Y[i] +
                 (i < 3 ? (C.C4 / 9.0) * r.trT : 0.0);
  for (int j = 0; j < n_y; ++j)
  {
    const Vector& s = S[j];
    Vector& d = dF[j];
    const double cP = C.C2 * Y[j] * r.inv_trT;
    for (int i = 0; i < n_y; ++i)
    {
      double v = cP * Y[i] + inc.dN[j] * Nfactor[i];
      for (int k = 0; k < n_y; ++k)
        v += J[i][k] * s[k];
      d[i] = v;
    }
    d[j] += j < 5 ? a : a * law.l2;
  }
  return true;
}

/// Tangent of a zero increment (the linear part of the rate) at @p Y:
/// C1 trT I(l^2) + C2 Y (x) Y / trT. Used as the fallback tangent.
void linear_tangent(const LawData& law, const Vector& Y, Tangent& tangent)
{
  const auto inc = make_increment(Vector{}, law.l2);
  Sensitivity zero{}, dF;
  Vector F;
  rhs_with_sensitivity(law, inc, Y, zero, F, dF);
  for (int i = 0; i < n_y; ++i)
    for (int j = 0; j < n_y; ++j)
      tangent(i, j) = dF[j][i];
}

} // namespace

MicropolarWuLaw::MicropolarWuLaw(const WuConstants& constants, double internal_length,
                                 const IntegrationControls& integration_controls)
    : C(constants), l(internal_length), controls(integration_controls)
{
}

void MicropolarWuLaw::rate(const std::array<double, n_generalized>& stress,
                           const StrainIncrement& increment,
                           std::array<double, n_generalized>& stress_rate) const
{
  const LawData law = make_law_data(C, l, controls);
  Vector dE;
  for (unsigned int i = 0; i < n_generalized; ++i)
    dE[i] = increment[i];
  const auto inc = make_increment(dE, law.l2);
  if (!rhs(law, inc, stress, stress_rate))
    stress_rate.fill(0.0);
}

IntegrationResult MicropolarWuLaw::integrate(const State& start,
                                             const StrainIncrement& increment, State& end,
                                             Tangent* tangent) const noexcept
{
  return integrate_with_substeps(start, increment, end, tangent, 0);
}

IntegrationResult MicropolarWuLaw::integrate_with_substeps(
    const State& start, const StrainIncrement& increment, State& end, Tangent* tangent,
    unsigned int fixed_substeps) const noexcept
{
  const LawData law = make_law_data(C, l, controls);
  Vector dE;
  for (unsigned int i = 0; i < n_generalized; ++i)
    dE[i] = increment[i];
  const auto inc = make_increment(dE, law.l2);
  // the rate does not depend on t
  return runge_kutta::integrate_increment(
      [&](const Vector& y, double, Vector& F) { return rhs(law, inc, y, F); },
      [&](const Vector& y, const Sensitivity& dy, double, Vector& F, Sensitivity& dF)
      { return rhs_with_sensitivity(law, inc, y, dy, F, dF); },
      [&](const Vector& Y, Tangent& K) { linear_tangent(law, Y, K); }, std::abs(C.C1), l,
      controls, start, increment, end, tangent, fixed_substeps);
}

} // namespace cosserat::material
