#include "material/elastic_law.h"

#include <cmath>

namespace cosserat::material
{
MicropolarElasticLaw::MicropolarElasticLaw(const ElasticConstants& c,
                                           double internal_length)
    : constants(c), l(internal_length)
{
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
      D(i, j) = c.lambda;
    D(i, i) += 2.0 * c.mu;
  }
  // T12 = mu (E12 + E21) + mu_c (E12 - E21), T21 = mu (E12 + E21) - mu_c (E12 - E21)
  D(c12, c12) = c.mu + c.mu_c;
  D(c12, c21) = c.mu - c.mu_c;
  D(c21, c12) = c.mu - c.mu_c;
  D(c21, c21) = c.mu + c.mu_c;
  D(c31, c31) = l * l * (c.mu + c.mu_c);
  D(c32, c32) = l * l * (c.mu + c.mu_c);
}

IntegrationResult MicropolarElasticLaw::integrate(const State& start,
                                                  const StrainIncrement& increment,
                                                  State& end,
                                                  Tangent* tangent) const noexcept
{
  if (tangent)
    *tangent = D;
  end = start;
  bool finite = true;
  for (unsigned int i = 0; i < n_generalized; ++i)
    finite = finite && std::isfinite(increment[i]);
  auto failure = [&](const char* reason)
  {
    end = start;
    IntegrationResult r;
    r.status = Status::failure;
    r.message = reason;
    r.step_factor = 0.25;
    return r;
  };
  if (!finite || !is_finite(start))
    return failure("non-finite value in the start state or the strain increment");
  for (unsigned int i = 0; i < n_generalized; ++i)
  {
    double ds = 0;
    for (unsigned int j = 0; j < n_generalized; ++j)
      ds += D(i, j) * increment[j];
    if (i < n_stress)
      end.stress[i] += ds;
    else
      end.couple_stress[i - n_stress] += ds;
  }
  end.void_ratio = updated_void_ratio(start.void_ratio, increment);
  end.accumulated_deviatoric_strain =
      start.accumulated_deviatoric_strain + equivalent_deviatoric_strain(increment);
  if (!is_finite(end))
    return failure("the update overflowed: a non-finite stress or void ratio at the end "
                   "of the increment");
  IntegrationResult r;
  r.n_substeps = 1;
  return r;
}
} // namespace cosserat::material
