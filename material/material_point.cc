#include "material/material_point.h"

#include <algorithm>

#include <cmath>
#include <sstream>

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
void MaterialLaw::initialize_state(State& s) const
{
  const auto vars = internal_variables();
  s.internal.resize(vars.size());
  for (std::size_t i = 0; i < vars.size(); ++i)
    s.internal[i] = vars[i].initial_value;
}

void serialize(const State& s, std::vector<double>& out)
{
  out.insert(out.end(), s.stress.begin(), s.stress.end());
  out.insert(out.end(), s.couple_stress.begin(), s.couple_stress.end());
  out.push_back(s.void_ratio);
  out.push_back(s.accumulated_deviatoric_strain);
  out.push_back(static_cast<double>(s.internal.size()));
  out.insert(out.end(), s.internal.begin(), s.internal.end());
}

bool deserialize(const std::vector<double>& in, std::size_t& k, State& s)
{
  const std::size_t fixed = n_generalized + 3;
  if (k + fixed > in.size())
    return false;
  const double count = in[k + fixed - 1];
  if (!(count >= 0 && count == std::floor(count) && k + fixed + count <= in.size()))
    return false;
  for (unsigned int i = 0; i < n_stress; ++i)
    s.stress[i] = in[k + i];
  for (unsigned int i = 0; i < n_couple; ++i)
    s.couple_stress[i] = in[k + n_stress + i];
  s.void_ratio = in[k + n_generalized];
  s.accumulated_deviatoric_strain = in[k + n_generalized + 1];
  const auto first = in.begin() + static_cast<std::ptrdiff_t>(k + fixed);
  s.internal.assign(first, first + static_cast<std::ptrdiff_t>(count));
  k += fixed + static_cast<std::size_t>(count);
  return true;
}

void StatusSummary::add(const IntegrationResult& result, const PointContext& where)
{
  if (result.status == Status::success)
    return;
  StatusSummary one;
  one.status = result.status;
  one.message = result.message;
  one.element = where.element;
  one.point = where.point;
  one.x = {where.coordinates[0], where.coordinates[1]};
  if (result.status == Status::failure)
    one.step_factor = result.step_factor;
  else
    one.n_unreliable = 1;
  merge(one);
}

void StatusSummary::add_failure(double factor, const std::string& why,
                                unsigned int element_number,
                                const std::array<double, 2>& centre)
{
  StatusSummary one;
  one.status = Status::failure;
  one.step_factor = factor;
  one.message = why;
  one.element = element_number;
  one.point = 0;
  one.x = centre;
  merge(one);
}

void StatusSummary::merge(const StatusSummary& other)
{
  n_unreliable += other.n_unreliable;
  const auto take_place = [&]()
  {
    message = other.message;
    element = other.element;
    point = other.point;
    x = other.x;
  };
  if (other.status == Status::failure)
  {
    if (status != Status::failure || other.step_factor < step_factor ||
        (other.step_factor == step_factor && other.element < element))
      take_place();
    status = Status::failure;
    step_factor = std::min(step_factor, other.step_factor);
  }
  else if (other.status == Status::unreliable && status == Status::success)
  {
    status = Status::unreliable;
    take_place();
  }
}

std::string StatusSummary::describe() const
{
  if (status == Status::success)
    return "";
  std::ostringstream text;
  text << "element " << element;
  if (point > 0)
    text << ", point " << point;
  text << " at (" << x[0] << ", " << x[1] << "): " << message;
  return text.str();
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
