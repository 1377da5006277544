#include "solver/fe_application.h"

#include "material/admissibility.h"

#include "common/input_error.h"
#include "common/parameter_file.h"
#include "material/material_parameters.h"

#include <deal.II/base/patterns.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace cosserat::solver
{
using dealii::ParameterHandler;

namespace
{
std::vector<std::string> all_material_sections()
{
  std::vector<std::string> names;
  for (const auto& e : problems::registered_problems())
    for (const auto& s : e.create()->material_sections())
      if (std::find(names.begin(), names.end(), s) == names.end())
        names.push_back(s);
  return names;
}

const char* usage = "usage: cosserat FILE.prm [--set \"Subsection/Entry=value\"]...\n"
                    "       cosserat --parameters   (print every entry with its help)\n";
} // namespace

void declare_application_parameters(ParameterHandler& prm)
{
  std::string text = "Boundary-value problem. Available:";
  for (const auto& e : problems::registered_problems())
    text += " '" + e.name + "': " + e.description + ".";
  prm.declare_entry("Problem", "biaxial",
                    dealii::Patterns::Selection(problems::problem_selection()), text);
  for (const auto& e : problems::registered_problems())
  {
    prm.enter_subsection(e.subsection);
    e.create()->declare_parameters(prm);
    prm.leave_subsection();
  }
  DiscretizationParameters::declare_parameters(prm);
  NewtonParameters::declare_parameters(prm);
  LinearSolverParameters::declare_parameters(prm);
  StepControlParameters::declare_parameters(prm);
  PathFollowingParameters::declare_parameters(prm);
  OutputParameters::declare_parameters(prm);
  problems::VoidRatioField::declare_parameters(prm);
  for (const auto& s : all_material_sections())
  {
    prm.enter_subsection(s);
    material::declare_material_section(prm);
    prm.leave_subsection();
  }
}

Application read_application(ParameterHandler& prm, const std::string& file,
                             const std::vector<std::string>& overrides)
{
  parse_parameter_file(prm, file);
  apply_overrides(prm, overrides);
  Application app;
  try
  {
    const std::string name = prm.get("Problem");
    for (const auto& e : problems::registered_problems())
      if (e.name == name)
      {
        app.problem = e.create();
        prm.enter_subsection(e.subsection);
        try
        {
          app.problem->parse_parameters(prm);
        }
        catch (...)
        {
          prm.leave_subsection();
          throw;
        }
        prm.leave_subsection();
      }
    auto& s = app.settings;
    s.discretization.parse_parameters(prm);
    s.newton.parse_parameters(prm);
    s.linear.parse_parameters(prm);
    s.steps.parse_parameters(prm);
    s.path.parse_parameters(prm);
    s.output.parse_parameters(prm);
    for (const auto& section : app.problem->material_sections())
    {
      prm.enter_subsection(section);
      try
      {
        const auto m = material::parse_material_section(prm, section);
        s.laws.push_back(m.law);
        s.initial_void_ratio.push_back(m.initial_void_ratio);
        if (m.hypoplastic)
        {
          bool warning = false;
          const std::string line = material::admissibility_summary(
              m.constants, warning, m.calibrated_test, m.calibrated_friction_angle);
          app.material_summaries.emplace_back(section + ": " + line, warning);
        }
      }
      catch (...)
      {
        prm.leave_subsection();
        throw;
      }
      prm.leave_subsection();
    }
    const auto sections = app.problem->material_sections();
    s.void_ratio_field = problems::VoidRatioField::parse(
        prm, std::filesystem::path(file).parent_path().string());
    if (s.void_ratio_field->overrides_materials())
    {
      // every value that defines the field against the law at its place
      const auto& problem = *app.problem;
      auto id = [&](const dealii::Point<2>& x)
      { return std::min<std::size_t>(problem.material_id(x), s.laws.size() - 1); };
      s.void_ratio_field->check(
          [&](const dealii::Point<2>& x) { return s.laws[id(x)]->void_ratio_limits(); },
          [&](const dealii::Point<2>& x) { return sections[id(x)]; });
    }
  }
  catch (const InputError& e)
  {
    throw InputError("in parameter file '" + file + "': " + e.what());
  }
  return app;
}

int run_application(MPI_Comm comm, const std::vector<std::string>& args)
{
  std::string file;
  std::vector<std::string> overrides;
  for (std::size_t i = 0; i < args.size(); ++i)
  {
    if (take_override(args, i, overrides))
      continue;
    if (args[i] == "--help" || args[i] == "-h")
    {
      if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
        std::cout << usage;
      return 0;
    }
    else if (args[i] == "--parameters")
    {
      ParameterHandler prm;
      declare_application_parameters(prm);
      if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
        prm.print_parameters(std::cout, ParameterHandler::PRM);
      return 0;
    }
    else if (file.empty())
      file = args[i];
    else
      throw InputError("unexpected argument '" + args[i] + "'\n" + usage);
  }
  if (file.empty())
    throw InputError(std::string("no parameter file given\n") + usage);

  ParameterHandler prm;
  declare_application_parameters(prm);
  Application app = read_application(prm, file, overrides);
  std::ostringstream used;
  prm.print_parameters(used, ParameterHandler::PRM);
  if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
    for (const auto& [line, warning] : app.material_summaries)
      (warning ? std::cerr : std::cout)
          << (warning ? "cosserat: warning: " : "cosserat: ") << line << "\n";
  CosseratSolver solver(comm, app.settings, *app.problem);
  return solver.run(used.str());
}
} // namespace cosserat::solver
