// Parameter entries and registration of the micropolar elastic law of
// eqs. 4.36-4.37 (the verification law).
#include "common/input_error.h"
#include "material/elastic_law.h"
#include "material/law_registry.h"

#include <deal.II/base/patterns.h>

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace cosserat::material
{
namespace
{
void declare_elastic(ParameterHandler& prm)
{
  prm.declare_entry("Lame lambda", "5000", Patterns::Double(),
                    "Lame's first parameter lambda of eq. 4.36 [kPa].");
  prm.declare_entry("Shear modulus", "10000", Patterns::Double(),
                    "Shear modulus mu of eqs. 4.36-4.37 [kPa], > 0.");
  prm.declare_entry("Cosserat shear modulus", "5000", Patterns::Double(),
                    "Cosserat couple modulus mu_c of eqs. 4.36-4.37 [kPa], >= 0.");
}

std::unique_ptr<MaterialLaw> create_elastic(ParameterHandler& prm,
                                            const CommonLawParameters& common)
{
  const std::string where = common.section + "/Micropolar elastic";
  ElasticConstants c;
  c.lambda = prm.get_double("Lame lambda");
  c.mu = prm.get_double("Shear modulus");
  c.mu_c = prm.get_double("Cosserat shear modulus");
  require_finite(where + "/Lame lambda", c.lambda);
  require_positive(where + "/Shear modulus", c.mu);
  require_finite(where + "/Cosserat shear modulus", c.mu_c);
  if (c.mu_c < 0)
    throw_bad_entry(where + "/Cosserat shear modulus", prm.get("Cosserat shear modulus"),
                    ">= 0");
  if (!(c.lambda + c.mu > 0))
    throw_bad_entry(where + "/Lame lambda", prm.get("Lame lambda"),
                    "> -mu (plane-strain bulk modulus lambda + mu must be positive)");
  return std::make_unique<MicropolarElasticLaw>(c, common.internal_length);
}
} // namespace
} // namespace cosserat::material

COSSERAT_REGISTER_LAW(elastic,
                      {"micropolar elastic",
                       "Micropolar linear elasticity, eqs. 4.36-4.37 (verification law).",
                       cosserat::material::declare_elastic,
                       cosserat::material::create_elastic, nullptr, nullptr})
