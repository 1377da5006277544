#include "material/material_parameters.h"

#include <cmath>
#include <sstream>

#include "common/input_error.h"
#include "material/law_registry.h"

#include <deal.II/base/patterns.h>

#include <iomanip>
#include <sstream>

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace cosserat::material
{
void declare_material_section(ParameterHandler& prm)
{
  std::string laws = "Material law. Available:";
  for (const auto& e : registered_laws())
    laws += " '" + e.name + "': " + e.description;
  prm.declare_entry("Law", "micropolar hypoplastic", Patterns::Selection(law_selection()),
                    laws);
  prm.declare_entry(
      "Internal length", "1.0", Patterns::Double(),
      "Internal (characteristic) length l of the micropolar law [mm], > 0.");
  prm.declare_entry("Initial void ratio", "0.6", Patterns::Double(),
                    "Void (pore) ratio e at the start [-], > 0.");
  prm.enter_subsection("Integration");
  {
    prm.declare_entry(
        "Tolerance", "1e-4", Patterns::Double(),
        "Relative local error accepted for the stress of one increment [-], "
        "in (0, 0.1].");
    prm.declare_entry("Maximum substeps", "512", Patterns::Integer(1),
                      "Most Runge-Kutta substeps per increment before the increment is "
                      "refused [-].");
    prm.declare_entry("Minimum mean pressure", "1e-3", Patterns::Double(),
                      "Mean pressure -tr(T)/3 below which the hypoplastic rate is not "
                      "evaluated and the increment is refused [kPa], > 0.");
  }
  prm.leave_subsection();
  for (const auto& e : registered_laws())
  {
    prm.enter_subsection(law_subsection(e.name));
    e.declare_parameters(prm);
    prm.leave_subsection();
  }
}

MaterialSection parse_material_section(ParameterHandler& prm,
                                       const std::string& section_path,
                                       const std::string& input_directory)
{
  MaterialSection m;
  m.law_name = prm.get("Law");
  m.internal_length = prm.get_double("Internal length");
  m.initial_void_ratio = prm.get_double("Initial void ratio");
  require_positive(section_path + "/Internal length", m.internal_length);
  require_positive(section_path + "/Initial void ratio", m.initial_void_ratio);

  CommonLawParameters common;
  common.internal_length = m.internal_length;
  common.section = section_path;
  common.input_directory = input_directory;
  prm.enter_subsection("Integration");
  try
  {
    common.controls.tolerance = prm.get_double("Tolerance");
    common.controls.max_substeps = prm.get_integer("Maximum substeps");
    common.controls.minimum_pressure = prm.get_double("Minimum mean pressure");
    const std::string where = section_path + "/Integration/";
    if (!(common.controls.tolerance > 0 && common.controls.tolerance <= 0.1))
      throw_bad_entry(where + "Tolerance", prm.get("Tolerance"), "in (0, 0.1]");
    require_positive(where + "Minimum mean pressure", common.controls.minimum_pressure);
  }
  catch (...)
  {
    prm.leave_subsection();
    throw;
  }
  prm.leave_subsection();

  const LawEntry* entry = find_law(m.law_name);
  if (!entry) // the Selection pattern makes this unreachable from files
    throw_bad_entry(section_path + "/Law", m.law_name, "one of " + law_selection());
  prm.enter_subsection(law_subsection(entry->name));
  try
  {
    m.law = entry->create(prm, common);
    if (entry->warnings)
      for (auto& w :
           entry->warnings(prm, *m.law, section_path + "/" + law_subsection(entry->name)))
        m.warnings.push_back(std::move(w));
    if (entry->summary)
      m.summary = entry->summary(prm, *m.law);
    const auto limits = m.law->void_ratio_limits();
    if (std::isfinite(limits.second) && m.initial_void_ratio > limits.second)
    {
      std::ostringstream w;
      w << "'" << section_path << "/Initial void ratio' = " << m.initial_void_ratio
        << " is above the critical void ratio e_c = " << limits.second
        << " of the law: the material is looser than critical and only contracts";
      m.warnings.push_back(w.str());
    }
  }
  catch (...)
  {
    prm.leave_subsection();
    throw;
  }
  prm.leave_subsection();
  return m;
}

std::string hypoplastic_material_section(const std::string& section_name,
                                         const HypoplasticConstants& c,
                                         const TriaxialQuantities& q,
                                         double internal_length)
{
  std::ostringstream s;
  s << std::setprecision(10);
  s << "subsection " << section_name << "\n"
    << "  set Law             = micropolar hypoplastic\n"
    << "  set Internal length = " << internal_length << "   # [mm]\n"
    << "  subsection Micropolar hypoplastic\n"
    << "    # calibrated from E_i/|sigma_c| = " << q.stiffness_ratio
    << ", phi = " << q.friction_angle << " deg, psi = " << q.dilatancy_angle
    << " deg, nu_i = " << q.poisson_ratio << "\n"
    << "    set Constants given as = C1 to C4\n"
    << "    set C1 = " << c.C1 << "\n"
    << "    set C2 = " << c.C2 << "\n"
    << "    set C3 = " << c.C3 << "\n"
    << "    set C4 = " << c.C4 << "\n"
    << "  end\n"
    << "end\n";
  return s.str();
}

std::string hypoplastic_material_section(const std::string& section_name,
                                         const HypoplasticConstants& c,
                                         CalibrationTest test,
                                         const TriaxialQuantities& q,
                                         double internal_length)
{
  if (test == CalibrationTest::none)
    return hypoplastic_material_section(section_name, c, q, internal_length);
  const bool biaxial = test == CalibrationTest::biaxial;
  std::ostringstream s;
  s << std::setprecision(10);
  s << "subsection " << section_name << "\n"
    << "  set Law             = micropolar hypoplastic\n"
    << "  set Internal length = " << internal_length << "   # [mm]\n"
    << "  subsection Micropolar hypoplastic\n"
    << "    # measured in a "
    << (biaxial ? "plane-strain biaxial test (sin psi = eps_v_rate/|eps1_rate - "
                  "eps2_rate|, in-plane nu)"
                : "triaxial compression test (eq. 3.43)")
    << "; calibrated at start-up to\n"
    << "    # C1 = " << c.C1 << ", C2 = " << c.C2 << ", C3 = " << c.C3
    << ", C4 = " << c.C4 << "\n"
    << "    set Constants given as    = "
    << (biaxial ? "biaxial quantities" : "triaxial quantities") << "\n"
    << "    set Stiffness ratio       = " << q.stiffness_ratio << "\n"
    << "    set Friction angle        = " << q.friction_angle << "\n"
    << "    set Dilatancy angle       = " << q.dilatancy_angle << "\n"
    << "    set Initial Poisson ratio = " << q.poisson_ratio << "\n"
    << "  end\n"
    << "end\n";
  return s.str();
}
} // namespace cosserat::material
