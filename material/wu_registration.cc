// Registration of the micropolar Wu law (eqs. 3.24, 4.38-4.40): its entries
// in subsection "Micropolar wu" of a material section.
#include "common/input_error.h"
#include "material/law_registry.h"
#include "material/wu_calibration.h"
#include "material/wu_law.h"

#include <deal.II/base/patterns.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace cosserat::material
{
namespace
{
void declare_wu(ParameterHandler& prm)
{
  prm.declare_entry(
      "Constants given as", "triaxial quantities",
      Patterns::Selection("triaxial quantities|C1 to C4"),
      "How the constants of eq. 3.24 (Wu 1992; C2 multiplies tr(TD)/trT T, C3 "
      "T^2/trT ||D||, C4 T*^2/trT ||D||) are given: calibrated at start-up from "
      "the four quantities below measured in a triaxial compression test "
      "(docs/theory.md, law (d)), or directly as C1..C4.");
  prm.declare_entry("Stiffness ratio", "200", Patterns::Double(),
                    "Initial slope of the sigma1-eps1 curve over the cell pressure, "
                    "E_i/|sigma_c| [-], > 0.");
  prm.declare_entry("Friction angle", "35", Patterns::Double(),
                    "Peak friction angle phi from sigma1/sigma3 at failure in triaxial "
                    "compression [degrees], in (0, 90).");
  prm.declare_entry("Dilatancy angle", "10", Patterns::Double(),
                    "Dilatancy angle psi at failure, tan psi = eps_v_rate/|eps1_rate| "
                    "(eq. 3.37) [degrees], in (-90, 90).");
  prm.declare_entry(
      "Initial Poisson ratio", "0.2", Patterns::Double(),
      "Initial Poisson ratio nu_i = -eps3_rate/eps1_rate [-], in [0, 0.5).");
  for (const char* c : {"C1", "C2", "C3", "C4"})
    prm.declare_entry(c, "0", Patterns::Double(),
                      std::string("Constant ") + c +
                          " of eq. 3.24 / 4.39-4.40 [-], used when 'Constants given as' "
                          "is 'C1 to C4'.");
}

/// The entry a message of check_triaxial_quantities() is about.
const char* entry_of_problem(const std::string& problem)
{
  return problem.rfind("stiffness", 0) == 0   ? "Stiffness ratio"
         : problem.rfind("friction", 0) == 0  ? "Friction angle"
         : problem.rfind("dilatancy", 0) == 0 ? "Dilatancy angle"
                                              : "Initial Poisson ratio";
}

WuConstants parse_wu_constants(ParameterHandler& prm, const std::string& where)
{
  if (prm.get("Constants given as") == "C1 to C4")
  {
    const auto c = read_constants_c1_to_c4(prm, where);
    return {c[0], c[1], c[2], c[3]};
  }
  const auto q = read_test_quantities<TriaxialQuantities>(prm);
  const std::string problem = check_triaxial_quantities(q);
  if (!problem.empty())
    throw InputError("in entry '" + where + "/" + entry_of_problem(problem) +
                     "': " + problem);
  try
  {
    return calibrate_wu(q);
  }
  catch (const std::invalid_argument& e)
  {
    throw InputError("in subsection '" + where + "' (triaxial quantities): " + e.what());
  }
}

std::unique_ptr<MaterialLaw> create_wu(ParameterHandler& prm,
                                       const CommonLawParameters& common)
{
  const std::string where = common.section + "/Micropolar wu";
  return std::make_unique<MicropolarWuLaw>(parse_wu_constants(prm, where),
                                           common.internal_length, common.controls);
}
// The Wu conditions make the calibrated failure state stationary, but the
// triaxial path may stop at an earlier one (docs/theory.md, law (d)).
std::vector<std::string> wu_warnings(ParameterHandler& prm, const MaterialLaw& law,
                                     const std::string& where)
{
  const auto* w = dynamic_cast<const MicropolarWuLaw*>(&law);
  if (!w || prm.get("Constants given as") != "triaxial quantities")
    return {};
  const double R_f = failure_stress_ratio(prm.get_double("Friction angle"));
  const WuTriaxialLimit lim = wu_triaxial_limit(w->constants(), 2.0 * R_f);
  if (lim.found && std::abs(lim.stress_ratio - R_f) <= 1e-3 * R_f)
    return {};
  std::ostringstream msg;
  msg << "'" << where << "': the calibrated failure state sigma1/sigma3 = " << R_f
      << " is not reached in triaxial compression; the path from the isotropic "
         "state becomes stationary ";
  if (lim.found)
    msg << "at sigma1/sigma3 = " << lim.stress_ratio << " (phi = "
        << std::asin((lim.stress_ratio - 1) / (lim.stress_ratio + 1)) * 180.0 /
               3.14159265358979323846
        << " deg, psi = " << lim.dilatancy_angle << " deg)";
  else
    msg << "only above sigma1/sigma3 = " << 2.0 * R_f << " or not at all";
  return {msg.str()};
}
} // namespace
} // namespace cosserat::material

COSSERAT_REGISTER_LAW(wu, {"micropolar wu",
                           "Micropolar form of Wu's (1992) hypoplastic law, eqs. "
                           "4.39-4.40 (reduces to eq. 3.24 without curvature).",
                           cosserat::material::declare_wu, cosserat::material::create_wu,
                           cosserat::material::wu_warnings, nullptr})
