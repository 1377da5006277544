#pragma once
/**
 * @file
 * The substepping the rate-type laws share: n classical Runge-Kutta (RK4)
 * steps of the local ODE dY/dt = F(Y, t) over t in [0, 1], where Y is the
 * generalized stress (T, m) and F the law's rate for the whole increment,
 * optionally carrying the exact derivative of the discrete update with
 * respect to the increment (seed eqs. 5.8-5.14), and the small helpers
 * around it. Used by laws (a), (b) and (d); a law supplies its rate as a
 * callable.
 */

#include "material/material_point.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace cosserat::material::runge_kutta
{
constexpr int n_y = n_generalized; ///< (T11, T22, T33, T12, T21, M31, M32)
using Vector = std::array<double, n_y>;
/// Sensitivity d(Y)/d(increment), stored direction-major: S[j][i] = dY_i/d(dE_j).
using Sensitivity = std::array<Vector, n_y>;

/**
 * n RK4 steps from @p Y0. @p rate(Y, t, F) writes F(Y, t) and returns false
 * where the rate is undefined; then this returns false too, as it does for a
 * non-finite result.
 */
template <class Rate>
bool integrate(const Rate& rate, const Vector& Y0, unsigned int n, Vector& Y)
{
  Y = Y0;
  const double h = 1.0 / n;
  Vector k1, k2, k3, k4, tmp;
  for (unsigned int s = 0; s < n; ++s)
  {
    const double t = s * h;
    if (!rate(Y, t, k1))
      return false;
    for (int i = 0; i < n_y; ++i)
      tmp[i] = Y[i] + (0.5 * h) * k1[i];
    if (!rate(tmp, t + 0.5 * h, k2))
      return false;
    for (int i = 0; i < n_y; ++i)
      tmp[i] = Y[i] + (0.5 * h) * k2[i];
    if (!rate(tmp, t + 0.5 * h, k3))
      return false;
    for (int i = 0; i < n_y; ++i)
      tmp[i] = Y[i] + h * k3[i];
    if (!rate(tmp, t + h, k4))
      return false;
    for (int i = 0; i < n_y; ++i)
      Y[i] += (h / 6.0) * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
  }
  for (int i = 0; i < n_y; ++i)
    if (!std::isfinite(Y[i]))
      return false;
  return true;
}

/**
 * The same n steps, also propagating the exact derivative S of the discrete
 * update with respect to the increment (Y0 does not depend on it).
 * @p rate(Y, S, t, F, dF) writes F and its total derivative dF given
 * dY/d(increment) = S.
 */
template <class RateWithSensitivity>
bool integrate_with_sensitivity(const RateWithSensitivity& rate, const Vector& Y0,
                                unsigned int n, Vector& Y, Sensitivity& S)
{
  Y = Y0;
  for (auto& s : S)
    s.fill(0.0);
  const double h = 1.0 / n;
  Vector k1, k2, k3, k4, tmp;
  Sensitivity d1, d2, d3, d4, dtmp;
  auto stage_input = [&](double f, const Vector& k, const Sensitivity& dk)
  {
    for (int i = 0; i < n_y; ++i)
      tmp[i] = Y[i] + f * k[i];
    for (int j = 0; j < n_y; ++j)
      for (int i = 0; i < n_y; ++i)
        dtmp[j][i] = S[j][i] + f * dk[j][i];
  };
  for (unsigned int s = 0; s < n; ++s)
  {
    const double t = s * h;
    if (!rate(Y, S, t, k1, d1))
      return false;
    stage_input(0.5 * h, k1, d1);
    if (!rate(tmp, dtmp, t + 0.5 * h, k2, d2))
      return false;
    stage_input(0.5 * h, k2, d2);
    if (!rate(tmp, dtmp, t + 0.5 * h, k3, d3))
      return false;
    stage_input(h, k3, d3);
    if (!rate(tmp, dtmp, t + h, k4, d4))
      return false;
    const double w = h / 6.0;
    for (int i = 0; i < n_y; ++i)
      Y[i] += w * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    for (int j = 0; j < n_y; ++j)
      for (int i = 0; i < n_y; ++i)
        S[j][i] += w * (d1[j][i] + 2.0 * (d2[j][i] + d3[j][i]) + d4[j][i]);
  }
  return true;
}

/// Norm with couple stresses scaled by 1/l, so both parts are stresses.
inline double weighted_norm(const Vector& y, double inv_l)
{
  double s = 0;
  for (int i = 0; i < 5; ++i)
    s += y[i] * y[i];
  s += inv_l * inv_l * (y[5] * y[5] + y[6] * y[6]);
  return std::sqrt(s);
}

/// Whether the start state and the increment are finite.
inline bool finite_input(const State& s, const StrainIncrement& inc)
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

/// The tangent from a sensitivity: K(i, j) = S[j][i].
inline void copy_tangent(const Sensitivity& S, Tangent& tangent)
{
  for (int i = 0; i < n_y; ++i)
    for (int j = 0; j < n_y; ++j)
      tangent(i, j) = S[j][i];
}

/// Fraction of the tolerance the step-doubling estimate must stay below [-].
constexpr double error_safety = 0.5;

/**
 * Step doubling from @p n substeps: the RK4 error of Y_n is about 16/15 of
 * its distance to Y_2n (far from the asymptotic regime that estimate can be
 * low by a factor of a few, hence error_safety). @p step(m, Y) integrates
 * the increment with m substeps into Y and returns false where the rate is
 * undefined. On success returns nullptr with @p n the accepted count, @p Yn
 * its result and @p err its relative error estimate (over max(@p scale0,
 * |Y_n|)); otherwise the reason: @p step_failure, or the tolerance not
 * reached within controls.max_substeps.
 */
template <class Step>
const char* step_doubling(const Step& step, const IntegrationControls& controls,
                          double scale0, double inv_l, const char* step_failure,
                          unsigned int& n, Vector& Yn, double& err)
{
  Vector Y2n;
  if (!step(n, Yn))
    return step_failure;
  err = 0;
  while (true)
  {
    if (!step(2 * n, Y2n))
      return step_failure;
    Vector diff;
    for (int i = 0; i < n_y; ++i)
      diff[i] = Y2n[i] - Yn[i];
    const double scale = std::max(scale0, weighted_norm(Yn, inv_l));
    err = (16.0 / 15.0) * weighted_norm(diff, inv_l) / scale;
    if (err <= error_safety * controls.tolerance)
      return nullptr;
    if (2 * n > controls.max_substeps)
      return "substepping did not reach the tolerance";
    n *= 2;
    Yn = Y2n;
  }
}

/// The step factor suggested by a step-doubling error @p err (at most 2).
inline double step_factor_for_error(double err, double tolerance)
{
  return err > 0 ? std::min(2.0, 0.9 * std::pow(error_safety * tolerance / err, 0.2))
                 : 2.0;
}

/// A refused increment: failure, @p message, @p step_factor.
inline IntegrationResult failure(const char* message, double step_factor)
{
  IntegrationResult r;
  r.status = Status::failure;
  r.message = message;
  r.step_factor = step_factor;
  return r;
}

/**
 * One increment of a rate-type law (laws (a), (b), (d)): the checks of the
 * input, the first guess of the substep count, the frozen count of a Newton
 * step (MaterialLaw::integrate_with_substeps()), step doubling, the exact
 * tangent of the accepted pass, the variables every law updates (void ratio
 * by eq. 4.32, accumulated deviatoric strain) and the last guard against
 * non-finite values. On failure end = start and the tangent is the linear
 * part at the start state (or at an isotropic state of the same norm when
 * the start is not compressive), or a positive diagonal when even that
 * overflows.
 *
 * The law supplies its rate for this increment, @p rate(Y, t, F) and
 * @p rate_with_sensitivity(Y, S, t, F, dF) as for integrate() and
 * integrate_with_sensitivity(); @p linear_tangent(Y, K), the tangent of a
 * zero increment at Y; @p stiffness (|C1|) for the diagonal of the last
 * resort and @p l its internal length [mm].
 */
template <class Rate, class RateWithSensitivity, class LinearTangent>
IntegrationResult
integrate_increment(const Rate& rate, const RateWithSensitivity& rate_with_sensitivity,
                    const LinearTangent& linear_tangent, double stiffness, double l,
                    const IntegrationControls& controls, const State& start,
                    const StrainIncrement& increment, State& end, Tangent* tangent,
                    unsigned int fixed_substeps) noexcept
{
  const Vector Y0 = start.generalized();
  const double inv_l = 1.0 / l;
  const double min_tr_T = -3.0 * controls.minimum_pressure;
  end = start;

  auto fail = [&](const char* reason, double factor)
  {
    end = start;
    if (tangent)
    {
      // Linear part at the start state, or at an isotropic state of the
      // same magnitude when the start state itself is not compressive.
      Vector Yf = Y0;
      if (!(Y0[0] + Y0[1] + Y0[2] < min_tr_T) || !finite_input(start, increment))
      {
        const double norm = weighted_norm(Y0, inv_l);
        const double p = std::max(controls.minimum_pressure,
                                  std::isfinite(norm) ? norm / std::sqrt(3.0)
                                                      : controls.minimum_pressure);
        Yf = {-p, -p, -p, 0, 0, 0, 0};
      }
      linear_tangent(Yf, *tangent);
      if (!is_finite(*tangent))
      {
        // stresses near the overflow limit: any finite matrix will do, the
        // host cuts the step
        *tangent = Tangent{};
        for (unsigned int i = 0; i < n_generalized; ++i)
          (*tangent)(i, i) = stiffness * (i < n_stress ? 1.0 : l * l);
      }
    }
    return failure(reason, factor);
  };
  const char* tension = "mean stress reached zero or tension during the increment";
  // the last guard: no non-finite value leaves the law
  const char* overflow = "the update overflowed: a non-finite stress, void ratio or "
                         "tangent at the end of the increment";

  if (!finite_input(start, increment))
    return fail("non-finite value in the start state or the strain increment", 0.25);
  if (!(Y0[0] + Y0[1] + Y0[2] < min_tr_T))
    return fail("mean stress at the start of the increment is not compressive", 0.25);

  const double scale0 =
      std::max(weighted_norm(Y0, inv_l), 3.0 * controls.minimum_pressure);

  auto finish = [&](const Vector& Yn, IntegrationResult result)
  {
    end.set_generalized(Yn);
    end.void_ratio = updated_void_ratio(start.void_ratio, increment);
    end.accumulated_deviatoric_strain =
        start.accumulated_deviatoric_strain + equivalent_deviatoric_strain(increment);
    if (!is_finite(end) || (tangent && !is_finite(*tangent)) ||
        !std::isfinite(result.error_estimate))
      return fail(overflow, 0.25);
    return result;
  };
  auto passes = [&](unsigned int m, Vector& Y) { return integrate(rate, Y0, m, Y); };
  auto passes_with_tangent = [&](unsigned int m, Vector& Y)
  {
    Sensitivity S;
    if (!integrate_with_sensitivity(rate_with_sensitivity, Y0, m, Y, S))
      return false;
    copy_tangent(S, *tangent);
    return true;
  };

  // First guess of the substep count from the relative rate at the start:
  // one RK4 step per relative stress change of about 0.1 keeps the local
  // error near the default tolerance.
  Vector F0{}; // written: the start state is compressive (checked above)
  rate(Y0, 0.0, F0);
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
    if (!(tangent ? passes_with_tangent(fixed_substeps, Yn) : passes(fixed_substeps, Yn)))
      return fail(tension, 0.25);
    return finish(Yn, result);
  }
  unsigned int n = std::max(1u, static_cast<unsigned int>(std::ceil(first_guess)));
  // within a step the count only grows
  n = std::min(std::max(n, fixed_substeps), controls.max_substeps);

  Vector Yn;
  double err = 0;
  if (const char* why =
          step_doubling(passes, controls, scale0, inv_l, tension, n, Yn, err))
    return fail(why, 0.25);

  IntegrationResult result;
  result.n_substeps = n;
  result.error_estimate = err;
  result.step_factor = step_factor_for_error(err, controls.tolerance);
  // the same discrete update, now with its exact derivative
  if (tangent && !passes_with_tangent(n, Yn))
    return fail(tension, 0.25);
  return finish(Yn, result);
}
} // namespace cosserat::material::runge_kutta
