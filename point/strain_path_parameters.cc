#include "point/strain_path_parameters.h"

#include "common/input_error.h"
#include "common/void_ratio_range.h"

#include <deal.II/base/patterns.h>

#include <cmath>
#include <limits>
#include <sstream>

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace cosserat::point
{
namespace
{
const char* test_types = "triaxial compression|triaxial extension|biaxial|oedometric|"
                         "isotropic|simple shear|mixed";

std::string trim(const std::string& s)
{
  const auto b = s.find_first_not_of(" \t\n");
  if (b == std::string::npos)
    return "";
  return s.substr(b, s.find_last_not_of(" \t\n") - b + 1);
}
} // namespace

void StrainPathParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Strain path");
  {
    prm.declare_entry(
        "Test type", "triaxial compression", Patterns::Selection(test_types),
        "Loading path of the material point. triaxial compression/extension: "
        "eps11 controlled, sig22 = sig33 = confining stress; biaxial: plane "
        "strain eps33 = 0, sig22 constant; oedometric: eps22 = eps33 = 0; "
        "isotropic: sig11 = sig22 = sig33 ramped; simple shear: gamma12 "
        "controlled, eps11 = eps33 = 0, sig22 constant, skew12 = 0; mixed: the "
        "stages of 'Mixed stages'.");
    prm.declare_entry("Confining pressure", "100", Patterns::Double(),
                      "Initial isotropic pressure and cell pressure p_c [kPa], > 0 (a "
                      "pressure: the stresses are sigma_c = -p_c, compression "
                      "negative).");
    prm.declare_entry(
        "Targets", "-0.2", Patterns::List(Patterns::Double(), 1),
        "End values of the consecutive stages: axial strain eps11 [-] "
        "(negative = compression) for the axial tests, gamma12 [-] for simple "
        "shear, isotropic stress [kPa] for the isotropic test. Several values "
        "give loading-unloading, e.g. -0.05, -0.03, -0.1.");
    prm.declare_entry("Maximum increment", "1e-4", Patterns::Double(),
                      "Largest strain increment of one step [-] (for the isotropic test: "
                      "largest stress step as a fraction of |sigma_c|), in (0, 0.05].");
    prm.declare_entry(
        "Mixed stages", "", Patterns::Anything(),
        "For Test type = mixed: stages separated by ';', each a list of "
        "name=value, with strain names eps11 eps22 eps33 gamma12 rot12 kappa1 "
        "kappa2 [-, 1/mm] or stress names sig11 sig22 sig33 tau12 skew12 m31 "
        "m32 [kPa, kPa*mm] (absolute end values), and n=<increments>. Strains "
        "not named are held. Example: 'eps11=-0.05 sig22=-100 sig33=-100 "
        "n=500; eps11=-0.02 sig22=-100 sig33=-100 n=300'.");
  }
  prm.leave_subsection();
  prm.enter_subsection("Output");
  {
    prm.declare_entry(
        "Directory", "results/strain_path", Patterns::Anything(),
        "Directory for response.csv, response.png, summary.txt, run_info.txt and "
        "used_parameters.prm. {Subsection/Entry} is replaced by that entry's value, "
        "e.g. results/triaxial_{Strain path/Confining pressure}.");
    prm.declare_entry("Plot", "true", Patterns::Bool(),
                      "Make response.png with gnuplot.");
    prm.declare_entry(
        "Overwrite", "false", Patterns::Bool(),
        "Replace the results of an earlier run in Directory (it must hold that run's "
        "run_info.txt; everything in it is removed first). Without it a non-empty "
        "Directory is refused. Same as --overwrite.");
  }
  prm.leave_subsection();
  prm.enter_subsection("Material");
  material::declare_material_section(prm);
  prm.leave_subsection();
}

void StrainPathParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Strain path");
  {
    test_type_name = prm.get("Test type");
    mixed = test_type_name == "mixed";
    const std::vector<std::pair<std::string, TestType>> types = {
        {"triaxial compression", TestType::triaxial_compression},
        {"triaxial extension", TestType::triaxial_extension},
        {"biaxial", TestType::biaxial},
        {"oedometric", TestType::oedometric},
        {"isotropic", TestType::isotropic},
        {"simple shear", TestType::simple_shear}};
    for (const auto& [name, type] : types)
      if (name == test_type_name)
        test_type = type;
    const double pressure = prm.get_double("Confining pressure");
    if (!std::isfinite(pressure) || !(pressure > 0))
      throw_bad_entry("Strain path/Confining pressure", prm.get("Confining pressure"),
                      "a finite number > 0 (a pressure)");
    confining_stress = -pressure;
    targets.clear();
    for (const auto& t : dealii::Utilities::split_string_list(prm.get("Targets")))
      targets.push_back(dealii::Utilities::string_to_double(t));
    for (double t : targets)
      require_finite("Strain path/Targets", t);
    max_increment = prm.get_double("Maximum increment");
    if (!(max_increment > 0 && max_increment <= 0.05))
      throw_bad_entry("Strain path/Maximum increment", prm.get("Maximum increment"),
                      "in (0, 0.05]");
    mixed_stages = prm.get("Mixed stages");
    if (!mixed)
    {
      const bool compression_test = test_type == TestType::triaxial_compression ||
                                    test_type == TestType::biaxial ||
                                    test_type == TestType::oedometric;
      if (compression_test && !(targets.front() < 0))
        throw_bad_entry("Strain path/Targets", prm.get("Targets"),
                        "negative for " + test_type_name +
                            " (compression is negative): the first stage must compress");
      if (test_type == TestType::triaxial_extension && !(targets.front() > 0))
        throw_bad_entry("Strain path/Targets", prm.get("Targets"),
                        "positive for triaxial extension: the first stage must extend");
      if (test_type == TestType::isotropic)
        for (double t : targets)
          if (!(t < 0))
            throw_bad_entry("Strain path/Targets", prm.get("Targets"),
                            "negative stresses [kPa] for the isotropic test");
    }
    else if (trim(mixed_stages).empty())
      throw_bad_entry("Strain path/Mixed stages", "''",
                      "at least one stage when Test type = mixed");
  }
  prm.leave_subsection();
  if (mixed)
    parse_mixed_stages(mixed_stages); // validate now, before any output
  prm.enter_subsection("Output");
  output_directory = prm.get("Directory");
  plot = prm.get_bool("Plot");
  overwrite = prm.get_bool("Overwrite");
  if (trim(output_directory).empty())
    throw_bad_entry("Output/Directory", "''", "a non-empty path");
  prm.leave_subsection();
  prm.enter_subsection("Material");
  try
  {
    material = material::parse_material_section(prm, "Material", input_directory);
  }
  catch (...)
  {
    prm.leave_subsection();
    throw;
  }
  prm.leave_subsection();
  // the same range check as every initial void ratio of the FE program
  check_void_ratio(material.initial_void_ratio, material.law->void_ratio_limits(),
                   default_void_ratio_margin, "entry 'Material/Initial void ratio'", "",
                   "Material");
  // strains far beyond any test: legal, but the results mean little
  const double limit =
      test_type == TestType::simple_shear ? 2 * large_strain : large_strain;
  if (!mixed && test_type != TestType::isotropic)
    for (const double t : targets)
      if (std::abs(t) > limit)
      {
        std::ostringstream w;
        w << "'Strain path/Targets' = " << t << " drives the material point to "
          << 100 * std::abs(t) << " % " << (limit > large_strain ? "shear" : "axial")
          << " strain: legal, but far beyond the strains of the element tests its "
             "constants come from, where the results of a rate law mean little";
        warnings.push_back(w.str());
        break;
      }
}

std::vector<Stage> parse_mixed_stages(const std::string& text)
{
  std::vector<Stage> stages;
  std::stringstream all(text);
  std::string stage_text;
  unsigned int index = 0;
  while (std::getline(all, stage_text, ';'))
  {
    ++index;
    if (trim(stage_text).empty())
      continue;
    Stage s;
    s.target.fill(std::numeric_limits<double>::quiet_NaN());
    s.label = "mixed stage " + std::to_string(index);
    std::array<bool, n_controls> named{};
    std::stringstream words(stage_text);
    std::string w;
    while (words >> w)
    {
      const auto eq = w.find('=');
      const std::string where =
          "Strain path/Mixed stages, stage " + std::to_string(index);
      if (eq == std::string::npos)
        throw InputError("entry '" + where + "': '" + w +
                         "' is not of the form name=value");
      const std::string name = w.substr(0, eq);
      const std::string v = w.substr(eq + 1);
      double x = 0;
      try
      {
        std::size_t used = 0;
        x = std::stod(v, &used);
        if (used != v.size())
          throw std::invalid_argument(v);
      }
      catch (const std::exception&)
      {
        throw InputError("entry '" + where + "': value '" + v + "' of '" + name +
                         "' is not a number");
      }
      if (!std::isfinite(x))
        throw InputError("entry '" + where + "': value of '" + name + "' is not finite");
      if (name == "n")
      {
        if (!(x >= 1 && x <= 1e8 && std::floor(x) == x))
          throw InputError("entry '" + where + "': n=" + v +
                           " is not allowed: it must be a whole number >= 1");
        s.n_increments = static_cast<unsigned int>(x);
        continue;
      }
      bool found = false;
      for (unsigned int c = 0; c < n_controls; ++c)
        for (bool stress : {false, true})
          if ((stress ? stress_control_names() : strain_control_names())[c] == name)
          {
            if (named[c])
              throw InputError("entry '" + where + "': component " +
                               std::to_string(c + 1) + " is given twice ('" + name +
                               "')");
            named[c] = true;
            s.stress_controlled[c] = stress;
            s.target[c] = x;
            found = true;
          }
      if (!found)
        throw InputError(
            "entry '" + where + "': unknown component '" + name +
            "'; allowed: eps11 eps22 eps33 gamma12 rot12 kappa1 kappa2, sig11 "
            "sig22 sig33 tau12 skew12 m31 m32, n");
    }
    stages.push_back(s);
  }
  if (stages.empty())
    throw InputError("entry 'Strain path/Mixed stages' holds no stage");
  return stages;
}

LoadingProgramme StrainPathParameters::programme() const
{
  if (!mixed)
  {
    auto p = standard_programme(test_type, confining_stress, material.initial_void_ratio,
                                targets, max_increment);
    return p;
  }
  LoadingProgramme p;
  p.initial_state.stress = {
      {confining_stress, confining_stress, confining_stress, 0.0, 0.0}};
  p.initial_state.void_ratio = material.initial_void_ratio;
  p.stages = parse_mixed_stages(mixed_stages);
  return p;
}
} // namespace cosserat::point
