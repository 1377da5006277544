#include "apps/fe_command_line.h"

#include "material/admissibility.h"

#include "common/input_error.h"
#include "common/memory.h"
#include "common/parameter_file.h"
#include "common/run_directory.h"
#include "common/version.h"
#include "material/material_parameters.h"
#include "solver/loading_programme.h"

#include <deal.II/base/multithread_info.h>
#include <deal.II/base/patterns.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace cosserat::apps
{
using dealii::ParameterHandler;
using namespace cosserat::solver;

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

const char* usage =
    "usage: cosserat FILE.prm [--set \"Subsection/Entry=value\"]... [--overwrite] "
    "[--quiet]\n"
    "                         [--force] [--restart DIR]\n"
    "       cosserat --parameters   (print every entry with its help)\n"
    "       cosserat --version\n"
    "  --overwrite    replace the results of an earlier run in Output/Directory\n"
    "  --restart DIR  continue the run in DIR from its last checkpoint\n"
    "  --quiet        print only the progress lines and the summary\n"
    "  --force        run even if the memory estimate exceeds the available memory\n"
    "exit status: 0 done, 1 internal error, 2 bad input, 3 stopped without "
    "convergence, 130/143 interrupted (SIGINT/SIGTERM)\n";

/// Memory of a run: a base (libraries, MPI, Trilinos) and bytes per cell,
/// from peak resident sizes measured at 1,600-25,600 cells with the direct
/// solver (170 MB + 11 kB per cell, docs/performance.md), with a margin for
/// the direct solver's fill, which grows faster than the cell count.
constexpr double base_bytes = 200e6, bytes_per_cell = 16e3;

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
  ParallelParameters::declare_parameters(prm);
  AdaptiveRefinementParameters::declare_parameters(prm);
  postprocess::PostprocessorSet::declare_parameters(prm);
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
    s.parallel.parse_parameters(prm);
    app.refinement.parse_parameters(prm);
    app.postprocessors = std::make_shared<postprocess::PostprocessorSet>();
    app.postprocessors->parse_parameters(prm);
    for (const auto& section : app.problem->material_sections())
    {
      prm.enter_subsection(section);
      try
      {
        const auto m = material::parse_material_section(prm, section);
        app.warnings.insert(app.warnings.end(), m.warnings.begin(), m.warnings.end());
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
    // name the origin of the value: a --set override or the file
    const std::string what = e.what();
    for (const auto& o : overrides)
    {
      const std::string path = o.substr(0, o.find('='));
      if (what.find("'" + path + "'") != std::string::npos)
        throw InputError("in --set \"" + o + "\": " + what);
    }
    throw InputError("in parameter file '" + file + "': " + what);
  }
  app.settings.output.directory = expand_placeholders(
      app.settings.output.directory, "Output/Directory",
      [&](const std::string& path) { return parameter_value(prm, path); });
  return app;
}

int run_application(MPI_Comm comm, const std::vector<std::string>& args)
{
  const bool root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
  std::string file, restart;
  std::vector<std::string> overrides;
  bool overwrite = false, quiet = false, force = false;
  auto flag = [&](bool& f, const std::string& name)
  {
    if (f)
      throw InputError("option " + name + " is given twice\n" + usage);
    f = true;
  };
  for (std::size_t i = 0; i < args.size(); ++i)
  {
    if (take_override(args, i, overrides))
      continue;
    if (args[i] == "--help" || args[i] == "-h")
    {
      if (root)
        std::cout << usage;
      return 0;
    }
    else if (args[i] == "--parameters")
    {
      ParameterHandler prm;
      declare_application_parameters(prm);
      if (root)
        prm.print_parameters(std::cout, ParameterHandler::PRM);
      return 0;
    }
    else if (args[i] == "--version")
    {
      if (root)
        std::cout << version_text("cosserat") << "\n";
      return 0;
    }
    else if (args[i] == "--overwrite")
      flag(overwrite, args[i]);
    else if (args[i] == "--quiet")
      flag(quiet, args[i]);
    else if (args[i] == "--force")
      flag(force, args[i]);
    else if (args[i] == "--restart")
    {
      if (!restart.empty())
        throw InputError("option --restart is given twice\n" + std::string(usage));
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0)
        throw InputError("--restart needs the directory of the run to continue\n" +
                         std::string(usage));
      restart = args[++i];
    }
    else if (args[i].rfind("--", 0) == 0)
      throw InputError("unknown option '" + args[i] + "'\n" + usage);
    else if (file.empty())
      file = args[i];
    else
      throw InputError("unexpected argument '" + args[i] + "' (the parameter file is '" +
                       file + "')\n" + usage);
  }
  if (file.empty())
    throw InputError(std::string("no parameter file given\n") + usage);
  if (!restart.empty() && overwrite)
    throw InputError("--restart continues a run and --overwrite replaces one: give only "
                     "one of them");

  ParameterHandler prm;
  declare_application_parameters(prm);
  Application app = read_application(prm, file, overrides);
  overwrite = overwrite || app.settings.output.overwrite;
  std::ostringstream used;
  used << "# " << version_text("cosserat") << "; see run_info.txt\n";
  prm.print_parameters(used, ParameterHandler::PRM);

  // Everything below is checked before anything is written.
  RunOptions options;
  options.used_parameters = used.str();
  options.quiet = quiet;
  if (!restart.empty())
  {
    if (app.settings.output.overwrite)
      throw InputError("--restart continues a run, but 'Output/Overwrite' = true in '" +
                       file + "' would replace it: set it to false");
    const CheckpointInfo info = read_checkpoint_info(restart);
    ParameterHandler then;
    declare_application_parameters(then);
    try
    {
      then.parse_input_from_string(info.parameters);
    }
    catch (const std::exception& e)
    {
      throw InputError(
          "--restart " + restart +
          ": the checkpoint's parameters do not fit this program: " + deal_ii_message(e));
    }
    const std::string diff = first_parameter_difference(parameters_outside_output(then),
                                                        parameters_outside_output(prm));
    if (!diff.empty())
      throw InputError("--restart " + restart +
                       ": the parameters differ from those of the run: " + diff +
                       "; only the Output subsection may change");
    options.checkpoint = info.folder;
    app.settings.output.directory = restart;
    if (root && info.n_ranks != dealii::Utilities::MPI::n_mpi_processes(comm))
      std::cout << "cosserat: the checkpoint was written by " << info.n_ranks
                << " rank(s), this run has "
                << dealii::Utilities::MPI::n_mpi_processes(comm)
                << ": the mesh is repartitioned, and the results agree to round-off\n";
  }
  else
  {
    const double cells = app.problem->estimated_cells();
    const double need = base_bytes + cells * bytes_per_cell;
    const double have = double(available_memory_bytes());
    if (root && !quiet && cells > 0)
      std::cout << "cosserat: about " << cells << " cells, memory estimate "
                << format_bytes(need) << " (available " << format_bytes(have) << ")\n";
    if (have > 0 && need > have && !force)
      throw InputError("the job needs about " + format_bytes(need) + " for " +
                       std::to_string(static_cast<long long>(cells)) +
                       " cells, set by '" + app.problem->mesh_size_entry() + "', but " +
                       format_bytes(have) +
                       " is available: choose a larger mesh size, or give --force to run "
                       "anyway");
    // rank 0 checks and creates the folder; every rank learns whether that worked
    std::string failure;
    if (root)
      try
      {
        std::vector<std::string> command_line = {"cosserat"};
        command_line.insert(command_line.end(), args.begin(), args.end());
        prepare_output_directory(app.settings.output.directory, "Output/Directory",
                                 overwrite, "cosserat", command_line);
      }
      catch (const InputError& e)
      {
        failure = e.what();
      }
    failure = dealii::Utilities::MPI::broadcast(comm, failure, 0);
    if (!failure.empty())
      throw InputError(failure);
  }
  if (root)
  {
    for (const auto& [line, warning] : app.material_summaries)
      if (warning || !quiet)
        (warning ? std::cerr : std::cout)
            << (warning ? "cosserat: warning: " : "cosserat: ") << line << "\n";
    for (const auto& w : app.warnings)
      std::cerr << "cosserat: warning: " << w << "\n";
  }
  dealii::MultithreadInfo::set_thread_limit(app.settings.parallel.threads_per_rank);
  CosseratSolver solver(comm, app.settings, *app.problem);
  LoadingProgramme programme(solver, *app.postprocessors);
  if (app.refinement.enabled)
    programme.add_hook(std::make_unique<AdaptiveRefinement>(app.refinement));
  return programme.run(options);
}
} // namespace cosserat::apps
