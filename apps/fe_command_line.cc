#include "apps/fe_command_line.h"

#include "common/exit_status.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "common/memory.h"
#include "common/parameter_file.h"
#include "common/run_directory.h"
#include "common/version.h"
#include "element/abaqus_uel.h"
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

const std::string usage =
    "usage: cosserat FILE.prm [--set \"Subsection/Entry=value\"]... [--overwrite] "
    "[--quiet]\n"
    "                         [--force] [--restart DIR [--previous-checkpoint]]\n"
    "       cosserat --parameters   (print every entry with its help)\n"
    "       cosserat --version\n"
    "  --overwrite    replace the results of an earlier run in Output/Directory\n"
    "  --restart DIR  continue the run in DIR from its last checkpoint\n"
    "  --previous-checkpoint  with --restart: from the checkpoint before the last\n"
    "  --quiet        print only the progress lines and the summary\n"
    "  --force        run even if the memory estimate exceeds the available memory\n" +
    exit_status_help();

/// The command line that continues a run in @p dir from its checkpoint.
std::string restart_command(const std::string& program, const std::string& file,
                            const std::vector<std::string>& overrides,
                            const std::string& dir, unsigned int n_ranks)
{
  auto quote = [](const std::string& a)
  { return a.find_first_of(" \t\"'{}") == std::string::npos ? a : "\"" + a + "\""; };
  std::string c;
  if (n_ranks > 1 || under_mpi_launcher())
    c = "mpirun -np " + std::to_string(n_ranks) + " ";
  c += quote(program) + " " + quote(file);
  for (const auto& o : overrides)
    if (o.rfind("Output/", 0) != 0) // the Output subsection may change
      c += " --set " + quote(o);
  return c + " --restart " + quote(dir);
}

/// Refuse arguments after an option that prints and ends (--parameters ...).
void refuse_extra_arguments(const std::vector<std::string>& args, std::size_t i)
{
  if (args.size() > 1)
    throw InputError("option " + args[i] +
                     " prints and ends, and takes no other argument (found '" +
                     args[i == 0 ? 1 : 0] + "')\n" + usage);
}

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
  prm.declare_entry(
      "Acknowledge plane-strain friction angle", "false", dealii::Patterns::Bool(),
      "The start of a run says for each material what its constants do in triaxial "
      "and in plane-strain tests, with a warning when plane strain mobilises another "
      "friction angle than the calibrated one (the Table 6.1 constants: 35 deg in "
      "triaxial compression, 57 deg in plane strain; docs/theory.md). true: the input "
      "knows this, and the line is a note instead of a warning.");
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
  problems::declare_initial_state_parameters(prm);
  element::UelSettings::declare_parameters(prm);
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
    const bool acknowledged = prm.get_bool("Acknowledge plane-strain friction angle");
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
    std::vector<problems::MaterialDefaults> materials;
    for (const auto& section : app.problem->material_sections())
    {
      prm.enter_subsection(section);
      try
      {
        const auto m = material::parse_material_section(
            prm, section, std::filesystem::path(file).parent_path().string());
        app.warnings.insert(app.warnings.end(), m.warnings.begin(), m.warnings.end());
        s.laws.push_back(m.law);
        materials.push_back({section, m.initial_void_ratio, m.law->void_ratio_limits()});
        if (!m.summary.text.empty())
          app.material_summaries.emplace_back(section + ": " + m.summary.text,
                                              m.summary.warning && !acknowledged);
      }
      catch (...)
      {
        prm.leave_subsection();
        throw;
      }
      prm.leave_subsection();
    }
    const auto sections = app.problem->material_sections();
    // an Abaqus UEL integrates its cells; the points only hold its SVARS
    s.uel = element::UelSettings::parse(
        prm, sections.size(), std::filesystem::path(file).parent_path().string());
    if (s.uel && (s.discretization.displacement_degree != 1 ||
                  s.discretization.rotation_degree != 1))
      throw_bad_entry("Discretization/Displacement degree",
                      std::to_string(s.discretization.displacement_degree) +
                          " (rotation " +
                          std::to_string(s.discretization.rotation_degree) + ")",
                      "1 for u and omega with Element/Type = abaqus uel (4 nodes)");
    if (s.uel)
      for (auto& law : s.laws)
        law = std::make_shared<element::UelPointState>(s.uel, law->internal_length());
    // the initial state, and every void ratio in it against the law at its place
    const auto choice = problems::parse_initial_state_parameters(
        prm, std::filesystem::path(file).parent_path().string());
    s.initial_state =
        problems::InitialState(std::move(materials), choice.source, choice.margin);
    const auto& problem = *app.problem;
    s.initial_state.check([&](const dealii::Point<2>& x)
                          { return problem.material_id(x); });
  }
  catch (const InputError& e)
  {
    // name the origin of each value: the file and line, a --set, the default
    throw InputError(name_entry_origins(e.what(), prm, file, overrides));
  }
  app.settings.output.directory = expand_placeholders(
      app.settings.output.directory, "Output/Directory",
      [&](const std::string& path) { return parameter_value(prm, path); });
  return app;
}

int run_application(MPI_Comm comm, const std::vector<std::string>& args, bool& running,
                    const std::string& program)
{
  const bool root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
  std::string file, restart;
  std::vector<std::string> overrides;
  bool overwrite = false, quiet = false, force = false, previous_checkpoint = false;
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
      refuse_extra_arguments(args, i);
      if (root)
        std::cout << usage;
      return 0;
    }
    else if (args[i] == "--parameters")
    {
      refuse_extra_arguments(args, i);
      ParameterHandler prm;
      declare_application_parameters(prm);
      if (root)
        prm.print_parameters(std::cout, ParameterHandler::PRM);
      return 0;
    }
    else if (args[i] == "--version")
    {
      refuse_extra_arguments(args, i);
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
    else if (args[i] == "--previous-checkpoint")
      flag(previous_checkpoint, args[i]);
    else if (args[i] == "--restart")
    {
      if (!restart.empty())
        throw InputError("option --restart is given twice\n" + usage);
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0)
        throw InputError("--restart needs the directory of the run to continue\n" +
                         usage);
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
  if (previous_checkpoint && restart.empty())
    throw InputError("--previous-checkpoint chooses the checkpoint of a --restart: give "
                     "--restart DIR too");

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
  options.restart_command = restart_command(
      program, file, overrides, restart.empty() ? app.settings.output.directory : restart,
      dealii::Utilities::MPI::n_mpi_processes(comm));
  if (!restart.empty())
  {
    if (app.settings.output.overwrite)
      throw InputError("--restart continues a run, but 'Output/Overwrite' = true in '" +
                       file + "' would replace it: set it to false");
    // rank 0 takes the folder's lock and verifies the checkpoint before
    // anything is read; every rank learns the outcome
    CheckpointInfo info;
    std::string failure;
    if (root)
      try
      {
        lock_run_directory(restart, "--restart", "cosserat");
        info = read_checkpoint_info(restart, previous_checkpoint);
      }
      catch (const InputError& e)
      {
        failure = e.what();
      }
    failure = dealii::Utilities::MPI::broadcast(comm, failure, 0);
    if (!failure.empty())
      throw InputError(failure);
    info.folder = dealii::Utilities::MPI::broadcast(comm, info.folder, 0);
    info.parameters = dealii::Utilities::MPI::broadcast(comm, info.parameters, 0);
    info.n_ranks = dealii::Utilities::MPI::broadcast(comm, info.n_ranks, 0);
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
            << (warning ? "cosserat: warning: " : "cosserat: note: ") << line << "\n";
    for (const auto& w : app.warnings)
      std::cerr << "cosserat: warning: " << w << "\n";
  }
  dealii::MultithreadInfo::set_thread_limit(app.settings.parallel.threads_per_rank);
  running = true;
  // a failure ends the solver before it travels on: deal.II's TimerOutput
  // prints a banner about skipped output when it dies during an exception
  auto solver = std::make_unique<CosseratSolver>(comm, app.settings, *app.problem);
  std::exception_ptr failure;
  int status = exit_done;
  try
  {
    LoadingProgramme programme(*solver, *app.postprocessors);
    if (app.refinement.enabled)
      programme.add_hook(std::make_unique<AdaptiveRefinement>(app.refinement));
    status = programme.run(options);
  }
  catch (...)
  {
    failure = std::current_exception();
  }
  solver.reset();
  if (failure)
    std::rethrow_exception(failure);
  if (root)
    release_run_directory();
  return status;
}
} // namespace cosserat::apps
