// Parameter entries and registration of the two micropolar hypoplastic laws
// (a) and (b): the constants given directly or calibrated from a triaxial or
// a biaxial test, and the void-ratio dependence of eqs. 4.30-4.32.
#include "common/input_error.h"
#include "material/admissibility.h"
#include "material/calibration.h"
#include "material/hypoplastic_law.h"
#include "material/law_registry.h"

#include <deal.II/base/patterns.h>

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace cosserat::material
{
namespace
{
void declare_hypoplastic_constants(ParameterHandler& prm)
{
  prm.declare_entry(
      "Constants given as", "triaxial quantities",
      Patterns::Selection("triaxial quantities|biaxial quantities|C1 to C4"),
      "How the constants of eq. 3.27 are given: calibrated at start-up from "
      "the four quantities below measured in a triaxial compression test "
      "(eq. 3.43) or in a plane-strain biaxial test at constant lateral stress "
      "(docs/theory.md), or directly as C1..C4.");
  prm.declare_entry("Stiffness ratio", "200", Patterns::Double(),
                    "Initial slope of the sigma1-eps1 curve over the lateral stress, "
                    "E_i/|sigma_c| [-], > 0.");
  prm.declare_entry("Friction angle", "35", Patterns::Double(),
                    "Peak friction angle phi from sigma1/sigma3 (triaxial) or "
                    "sigma1/sigma2 (biaxial) at failure [degrees], in (0, 90).");
  prm.declare_entry("Dilatancy angle", "10", Patterns::Double(),
                    "Dilatancy angle psi at failure [degrees], in (-90, 90): tan psi = "
                    "eps_v_rate/|eps1_rate| (triaxial, eq. 3.37), sin psi = "
                    "eps_v_rate/|eps1_rate - eps2_rate| (biaxial, plane strain).");
  prm.declare_entry("Initial Poisson ratio", "0.2", Patterns::Double(),
                    "Initial Poisson ratio: nu_i = -eps3_rate/eps1_rate in [0, 0.5) "
                    "(triaxial), in-plane nu_i = -eps2_rate/eps1_rate in [0, 1) "
                    "(biaxial) [-].");
  for (const char* c : {"C1", "C2", "C3", "C4"})
    prm.declare_entry(
        c, "0", Patterns::Double(),
        std::string("Constant ") + c +
            " of eq. 3.27 [-], used when 'Constants given as' is 'C1 to C4'.");
}

HypoplasticConstants parse_hypoplastic_constants(ParameterHandler& prm,
                                                 const std::string& where)
{
  if (prm.get("Constants given as") == "C1 to C4")
  {
    const auto c = read_constants_c1_to_c4(prm, where);
    return {c[0], c[1], c[2], c[3]};
  }
  if (prm.get("Constants given as") == "biaxial quantities")
  {
    const auto q = read_test_quantities<BiaxialQuantities>(prm);
    const std::string problem = check_biaxial_quantities(q);
    if (!problem.empty())
      throw InputError("in subsection '" + where + "': " + problem);
    try
    {
      return calibrate_biaxial_unique(q).constants;
    }
    catch (const std::invalid_argument& e)
    {
      throw InputError("in subsection '" + where + "' (biaxial quantities): " + e.what());
    }
  }
  const auto q = read_test_quantities<TriaxialQuantities>(prm);
  const std::string problem = check_triaxial_quantities(q);
  if (!problem.empty())
    throw InputError("in subsection '" + where + "': " + problem);
  return calibrate(q);
}

void declare_void_ratio_dependence(ParameterHandler& prm)
{
  prm.declare_entry("Critical void ratio", "0.8", Patterns::Double(),
                    "Critical void ratio e_c of eqs. 4.30-4.31 [-].");
  prm.declare_entry("Minimum void ratio", "0.5", Patterns::Double(),
                    "Minimum void ratio e_min of eqs. 4.30-4.31 [-], below e_c.");
  prm.declare_entry(
      "a", "0.5", Patterns::Double(),
      "Value a of the factor (1-a)(e-e_min)/(e_c-e_min)+a at e = e_min [-].");
}

std::unique_ptr<MaterialLaw> create_hypoplastic(ParameterHandler& prm,
                                                const CommonLawParameters& common)
{
  const std::string where = common.section + "/Micropolar hypoplastic";
  return std::make_unique<MicropolarHypoplasticLaw>(
      parse_hypoplastic_constants(prm, where), common.internal_length, common.controls);
}

std::unique_ptr<MaterialLaw>
create_void_ratio_hypoplastic(ParameterHandler& prm, const CommonLawParameters& common)
{
  const std::string where = common.section + "/Micropolar hypoplastic void ratio";
  const auto constants = parse_hypoplastic_constants(prm, where);
  VoidRatioDependence vr;
  vr.critical_void_ratio = prm.get_double("Critical void ratio");
  vr.minimum_void_ratio = prm.get_double("Minimum void ratio");
  vr.a = prm.get_double("a");
  require_positive(where + "/Critical void ratio", vr.critical_void_ratio);
  require_finite(where + "/Minimum void ratio", vr.minimum_void_ratio);
  require_finite(where + "/a", vr.a);
  if (!(vr.minimum_void_ratio >= 0 && vr.minimum_void_ratio < vr.critical_void_ratio))
    throw_bad_entry(where + "/Minimum void ratio", prm.get("Minimum void ratio"),
                    "in [0, e_c) with e_c = " + prm.get("Critical void ratio"));
  return std::make_unique<MicropolarHypoplasticLaw>(constants, common.internal_length, vr,
                                                    common.controls);
}

/// The test the constants were calibrated for (none when given as C1..C4).
CalibrationTest calibrated_test(ParameterHandler& prm)
{
  const std::string given = prm.get("Constants given as");
  return given == "triaxial quantities"  ? CalibrationTest::triaxial
         : given == "biaxial quantities" ? CalibrationTest::biaxial
                                         : CalibrationTest::none;
}

std::vector<std::string> hypoplastic_warnings(ParameterHandler& prm, const MaterialLaw&,
                                              const std::string& where)
{
  if (calibrated_test(prm) == CalibrationTest::none ||
      !(prm.get_double("Dilatancy angle") > prm.get_double("Friction angle")))
    return {};
  return {"'" + where + "/Dilatancy angle' = " + prm.get("Dilatancy angle") +
          " exceeds the friction angle " + prm.get("Friction angle") +
          " deg: legal, but no sand dilates that much"};
}

// The admissibility of the constants in use, against the test they were
// calibrated for (material/admissibility.h).
LawSummary hypoplastic_summary(ParameterHandler& prm, const MaterialLaw& law)
{
  const auto* h = dynamic_cast<const MicropolarHypoplasticLaw*>(&law);
  if (!h)
    return {};
  const CalibrationTest test = calibrated_test(prm);
  LawSummary s;
  s.text = admissibility_summary(
      h->constants(), s.warning, test,
      test == CalibrationTest::none ? 0.0 : prm.get_double("Friction angle"));
  return s;
}
} // namespace
} // namespace cosserat::material

COSSERAT_REGISTER_LAW(hypoplastic,
                      {"micropolar hypoplastic",
                       "Micropolar hypoplastic law, eqs. 4.28-4.29 (reduces to eq. 3.27 "
                       "without curvature).",
                       cosserat::material::declare_hypoplastic_constants,
                       cosserat::material::create_hypoplastic,
                       cosserat::material::hypoplastic_warnings,
                       cosserat::material::hypoplastic_summary})
COSSERAT_REGISTER_LAW(hypoplastic_void_ratio,
                      {"micropolar hypoplastic void ratio",
                       "Micropolar hypoplastic law with void-ratio dependence, eqs. "
                       "4.30-4.32.",
                       [](dealii::ParameterHandler& prm)
                       {
                         cosserat::material::declare_hypoplastic_constants(prm);
                         cosserat::material::declare_void_ratio_dependence(prm);
                       },
                       cosserat::material::create_void_ratio_hypoplastic,
                       cosserat::material::hypoplastic_warnings,
                       cosserat::material::hypoplastic_summary})
