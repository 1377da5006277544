#include "material/material_point.h"

#include <algorithm>

#include <cmath>

namespace cosserat::material
{
const std::array<const char*, n_generalized>& stress_component_names()
{
  static const std::array<const char*, n_generalized> names{"T11", "T22", "T33", "T12",
                                                            "T21", "M31", "M32"};
  return names;
}

const std::array<const char*, n_generalized>& strain_component_names()
{
  static const std::array<const char*, n_generalized> names{"E11", "E22", "E33", "E12",
                                                            "E21", "k1",  "k2"};
  return names;
}

double updated_void_ratio(double e0, const StrainIncrement& increment)
{
  const double tr = increment.strain[c11] + increment.strain[c22] + increment.strain[c33];
  return e0 + (1.0 + e0) * std::expm1(tr);
}

double equivalent_deviatoric_strain(const StrainIncrement& increment)
{
  const auto& e = increment.strain;
  const double m = (e[c11] + e[c22] + e[c33]) / 3.0;
  const double s12 = 0.5 * (e[c12] + e[c21]);
  const double sq = (e[c11] - m) * (e[c11] - m) + (e[c22] - m) * (e[c22] - m) +
                    (e[c33] - m) * (e[c33] - m) + 2.0 * s12 * s12;
  return std::sqrt(2.0 / 3.0 * sq);
}

std::array<double, n_generalized>
equivalent_deviatoric_strain_gradient(const StrainIncrement& increment)
{
  std::array<double, n_generalized> g{};
  const double norm = equivalent_deviatoric_strain(increment);
  if (!(norm > 0))
    return g;
  // d/dE of sqrt(2/3 |dev e|^2) = (2/3) dev e : d(e)/dE / norm
  const auto& e = increment.strain;
  const double m = (e[c11] + e[c22] + e[c33]) / 3.0;
  const double s12 = 0.5 * (e[c12] + e[c21]);
  const double f = 2.0 / 3.0 / norm;
  g[c11] = f * (e[c11] - m);
  g[c22] = f * (e[c22] - m);
  g[c33] = f * (e[c33] - m);
  g[c12] = f * s12;
  g[c21] = f * s12;
  return g;
}
void StatusSummary::add(const IntegrationResult& result)
{
  StatusSummary one;
  one.status = result.status;
  one.message = result.message;
  if (result.status == Status::failure)
    one.step_factor = result.step_factor;
  else if (result.status == Status::unreliable)
    one.n_unreliable = 1;
  merge(one);
}

void StatusSummary::merge(const StatusSummary& other)
{
  n_unreliable += other.n_unreliable;
  if (other.status == Status::failure)
  {
    if (status != Status::failure || other.step_factor < step_factor)
      message = other.message;
    status = Status::failure;
    step_factor = std::min(step_factor, other.step_factor);
  }
  else if (other.status == Status::unreliable && status == Status::success)
  {
    status = Status::unreliable;
    message = other.message;
  }
}

bool is_finite(const State& s)
{
  for (double x : s.stress)
    if (!std::isfinite(x))
      return false;
  for (double x : s.couple_stress)
    if (!std::isfinite(x))
      return false;
  for (double x : s.internal)
    if (!std::isfinite(x))
      return false;
  return std::isfinite(s.void_ratio) && std::isfinite(s.accumulated_deviatoric_strain);
}

bool is_finite(const Tangent& t)
{
  for (const auto& row : t.matrix)
    for (double x : row)
      if (!std::isfinite(x))
        return false;
  return true;
}
} // namespace cosserat::material
