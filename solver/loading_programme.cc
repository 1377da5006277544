// The step loop: step control with the switch to path following,
// postprocessors, hooks, checkpoints, interrupts and the summary.
#include "solver/loading_programme.h"

#include "common/archive_io.h"
#include "common/collective_output.h"
#include "common/interrupt.h"
#include "common/run_directory.h"

#include <deal.II/base/mpi.h>

#include <iomanip>
#include <iostream>
#include <sstream>

namespace cosserat::solver
{
using namespace dealii;

namespace
{
double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

LoadingProgramme::LoadingProgramme(CosseratSolver& solver,
                                   postprocess::PostprocessorSet& postprocessors)
    : fe(solver), postprocessors(postprocessors)
{
}

LoadingProgramme::~LoadingProgramme() = default;

void LoadingProgramme::add_hook(std::unique_ptr<StepHook> hook)
{
  hooks.push_back(std::move(hook));
}

std::string LoadingProgramme::archive() const
{
  using binary::put;
  std::ostringstream out;
  put(out, progress.step);
  put(out, progress.path_total);
  put(out, progress.wall_time_before);
  put(out, progress.restarts);
  put(out, warnings);
  std::ostringstream c;
  control->save(c);
  put(out, c.str());
  std::ostringstream p;
  postprocessors.save(p);
  put(out, p.str());
  put(out, std::uint64_t(hooks.size()));
  for (const auto& h : hooks)
  {
    std::ostringstream s;
    h->save(s);
    put(out, h->name());
    put(out, s.str());
  }
  return out.str();
}

void LoadingProgramme::restore(const std::string& text)
{
  using binary::get;
  std::istringstream in(text);
  get(in, progress.step);
  get(in, progress.path_total);
  get(in, progress.wall_time_before);
  get(in, progress.restarts);
  get(in, warnings);
  std::string c;
  get(in, c);
  std::istringstream cs(c);
  control =
      std::make_unique<StepController>(step_controller_settings(fe.solver_settings()));
  control->load(cs);
  std::string p;
  get(in, p);
  std::istringstream ps(p);
  postprocessors.load(ps);
  std::uint64_t n = 0;
  get(in, n);
  if (n != hooks.size())
    throw std::runtime_error("the checkpoint has " + std::to_string(n) +
                             " step hooks, the run " + std::to_string(hooks.size()));
  for (auto& h : hooks)
  {
    std::string name, blob;
    get(in, name);
    get(in, blob);
    if (name != h->name())
      throw std::runtime_error("the checkpoint's step hook '" + name +
                               "' is not this run's '" + h->name() + "'");
    std::istringstream s(blob);
    h->load(s);
  }
}

void LoadingProgramme::checkpoint(const RunOptions& options)
{
  progress.wall_time_before += seconds_since(t_start);
  t_start = std::chrono::steady_clock::now();
  fe.write_checkpoint(options.used_parameters, progress.step, archive());
}

void LoadingProgramme::report(const postprocess::Messages& messages)
{
  for (const auto& n : messages.notes)
    detail() << "  " << n << "\n";
  const bool root = Utilities::MPI::this_mpi_process(fe.mpi_communicator()) == 0;
  for (const auto& w : messages.warnings)
  {
    if (root)
      std::cerr << "cosserat: warning: " << w << std::endl;
    warnings.push_back(w);
  }
}

void LoadingProgramme::postprocess(const postprocess::StepStatistics& statistics)
{
  fe.set_statistics(statistics);
  postprocess::Messages messages;
  postprocessors.execute(fe, messages);
  report(messages);
}

int LoadingProgramme::run(const RunOptions& options)
{
  const MPI_Comm comm = fe.mpi_communicator();
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  const auto& settings = fe.solver_settings();
  const std::string dir = settings.output.directory;
  const bool restart = !options.checkpoint.empty();
  ConditionalOStream pcout(std::cout, root);
  install_interrupt_handlers();
  static std::ostream discard(nullptr);
  detail_stream = options.quiet || !root ? &discard : &std::cout;
  collective_output(comm,
                    [&]()
                    {
                      if (root && !restart)
                        write_file_atomically(dir + "/used_parameters.prm",
                                              options.used_parameters);
                    });
  t_start = std::chrono::steady_clock::now();
  fe.setup(options.checkpoint);
  pcout << "cosserat: " << fe.n_cells() << " cells, " << fe.n_dofs() << " DoFs, "
        << Utilities::MPI::n_mpi_processes(comm) << " MPI rank(s), linear solver "
        << settings.linear.type << ", control " << settings.path.control << "\n";

  postprocess::StepStatistics statistics;
  if (restart)
  {
    restore(fe.checkpoint_programme_archive());
    ++progress.restarts;
    statistics.step = progress.step;
    statistics.lambda = fe.committed_lambda();
    statistics.generalized_load = fe.generalized_load();
    statistics.path_total = progress.path_total;
    fe.set_statistics(statistics);
    postprocessors.resume(fe);
    pcout << "cosserat: restart " << progress.restarts << " from " << options.checkpoint
          << " at step " << progress.step << ", load " << fe.committed_lambda() << " ("
          << fe.problem().progress_text(fe.committed_lambda()) << ")\n";
  }
  else
  {
    progress = Progress();
    control = std::make_unique<StepController>(step_controller_settings(settings));
    control->start(fe.generalized_load());
    statistics.generalized_load = fe.generalized_load();
    fe.set_statistics(statistics);
    postprocessors.initialize(fe);
    postprocess(statistics);
  }

  auto t_checkpoint = std::chrono::steady_clock::now();
  auto checkpoint_due = [&]()
  {
    const auto& o = settings.output;
    bool due =
        o.checkpoint_every_steps > 0 && progress.step % o.checkpoint_every_steps == 0;
    // the decision of rank 0, so that all ranks take part
    double minutes = seconds_since(t_checkpoint) / 60.0;
    MPI_Bcast(&minutes, 1, MPI_DOUBLE, 0, comm);
    due =
        due || (o.checkpoint_every_minutes > 0 && minutes >= o.checkpoint_every_minutes);
    return due;
  };
  int signal = 0;
  unsigned int cutbacks = 0, failed_iterations = 0;
  auto t_step = std::chrono::steady_clock::now();
  while (control->stop_reason() == StopReason::none)
  {
    signal = Utilities::MPI::max(interrupt_signal(), comm);
    if (signal != 0)
      break;
    for (auto& h : hooks)
      h->before_step(*this);
    const StepTarget target = control->next();
    if (target.kind == ControlKind::load)
      detail() << "  step " << progress.step + 1 << ": load " << fe.committed_lambda()
               << " -> " << target.lambda << " ("
               << fe.problem().progress_text(target.lambda) << ")\n";
    else
      detail() << "  step " << progress.step + 1 << ": arc length, path increment "
               << std::scientific << std::setprecision(3) << target.path_increment
               << std::defaultfloat << std::setprecision(6) << " mm^2 from load "
               << fe.committed_lambda() << "\n";
    NewtonOutcome outcome = fe.solve_step(target, detail());
    if (outcome.converged && target.kind == ControlKind::path)
    {
      if (fe.lambda() > 1.0 + 1e-12 && !control->overshoot_allowed())
      {
        detail() << "    the step passed the target (load " << fe.lambda()
                 << "): the last step goes to load 1 under displacement control\n";
        fe.revert();
        control->overshoot();
        continue;
      }
      const double alignment = fe.path_alignment();
      const double power = fe.active_zone_power();
      if (alignment < 0)
      {
        outcome.converged = false;
        std::ostringstream why;
        why << "the step went back along the path (alignment of its strain increments "
               "with the previous step's "
            << alignment << " < 0)";
        outcome.reason = why.str();
      }
      else if (power < 0)
      {
        // the zone that carries the step unloads: a branch of global
        // unloading, not the loading branch
        outcome.converged = false;
        std::ostringstream why;
        why << "the step left the loading branch (the stress power of its active zone, "
               "where the strain increment is at least half its largest value, is "
            << power << " kPa*mm^2 < 0: that zone unloads)";
        outcome.reason = why.str();
      }
    }
    if (!outcome.converged)
    {
      fe.revert();
      ++cutbacks;
      failed_iterations += outcome.iterations;
      const double before = control->increment();
      if (!control->rejected(outcome))
        break;
      detail() << "    cut back (" << outcome.reason
               << "): " << (control->path_active() ? "path increment " : "increment ")
               << before << " -> " << control->increment() << "\n";
      continue;
    }
    progress.path_total += outcome.path;
    fe.commit();
    control->accepted(outcome, fe.committed_lambda(), fe.generalized_load(),
                      outcome.path);
    ++progress.step;
    const unsigned int step = progress.step;
    const double lambda = fe.committed_lambda();
    const double elapsed = progress.wall_time_before + seconds_since(t_start);
    pcout << "  step " << std::setw(4) << step << "  "
          << fe.problem().progress_text(lambda)
          << (target.kind == ControlKind::path ? "  [arc length]" : "") << "  iterations "
          << outcome.iterations << "  residual " << std::scientific
          << std::setprecision(2) << outcome.force_residual << std::defaultfloat
          << "  elapsed " << std::fixed << std::setprecision(1) << elapsed << " s";
    if (lambda > 0)
      pcout << "  remaining <~" << elapsed / lambda * (1.0 - lambda) << " s";
    pcout << std::defaultfloat << std::setprecision(6) << std::endl;
    if (control->switch_step() == step)
      detail() << "  the response softens (dP/dlambda <= "
               << settings.path.switch_stiffness_ratio
               << " x initial): arc-length control from the next step on\n";
    if (outcome.unreliable_points > 0)
      detail() << "    " << outcome.unreliable_points
               << " material point(s) returned an unreliable state ("
               << outcome.unreliable_reason << ")\n";

    statistics = postprocess::StepStatistics();
    statistics.step = step;
    statistics.lambda = lambda;
    statistics.generalized_load = fe.generalized_load();
    statistics.path_control = target.kind == ControlKind::path;
    statistics.increment = target.kind == ControlKind::path
                               ? target.path_increment
                               : target.lambda - target.lambda_start;
    statistics.newton_iterations = outcome.iterations;
    statistics.line_search_halvings = outcome.halvings;
    statistics.linear_iterations = outcome.linear_iterations;
    statistics.force_residual = outcome.force_residual;
    statistics.moment_residual = outcome.moment_residual;
    statistics.cutbacks = cutbacks;
    statistics.failed_iterations = failed_iterations;
    statistics.unreliable_points = outcome.unreliable_points;
    statistics.wall_time = seconds_since(t_step);
    statistics.path_total = progress.path_total;
    for (auto& h : hooks)
      h->after_step(*this);
    postprocess(statistics);
    cutbacks = failed_iterations = 0;
    t_step = std::chrono::steady_clock::now();

    if (control->stop_reason() == StopReason::none && checkpoint_due())
    {
      checkpoint(options);
      t_checkpoint = std::chrono::steady_clock::now();
      detail() << "  checkpoint at step " << step << " in " << dir << "/checkpoint\n";
    }
  }
  const unsigned int step = progress.step;
  const double lambda = fe.committed_lambda();
  postprocess::Messages messages;
  postprocessors.finalize(fe, signal != 0, messages);
  report(messages);
  const double wall = progress.wall_time_before + seconds_since(t_start);
  if (signal != 0)
  {
    checkpoint(options);
    std::ostringstream text;
    text << "cosserat: interrupted at step " << step << " ("
         << fe.problem().progress_text(lambda) << ") by " << interrupt_description(signal)
         << "; the output holds the last converged step, and '"
         << (options.restart_command.empty() ? "cosserat FILE.prm --restart " + dir
                                             : options.restart_command)
         << "' continues the run";
    pcout << text.str() << std::endl;
    if (root)
      std::cerr << text.str() << std::endl;
    return interrupt_exit_status(signal);
  }
  const StopReason reason = control->stop_reason();
  const int status = reason == StopReason::no_convergence ? 3 : 0;
  std::ostringstream summary;
  summary << "cosserat: " << to_string(reason) << " at step " << step << ", load "
          << lambda << " (" << fe.problem().progress_text(lambda)
          << "): " << control->message();
  if (status != 0)
    summary << ". The output holds the last converged step.";
  summary << "\n";
  if (status != 0 && root)
    std::cerr << summary.str();
  summary << "cosserat: " << step << " steps, " << control->total_cutbacks()
          << " cutbacks";
  if (control->switch_step() > 0)
    summary << ", arc-length control from step " << control->switch_step() + 1;
  summary << ", " << fe.n_assemblies() << " assemblies, " << fe.n_linear_solves()
          << " linear solves, " << fe.n_hierarchies() << " multigrid hierarchies, "
          << fe.n_fallbacks() << " direct fall-backs";
  if (progress.restarts > 0)
    summary << ", " << progress.restarts << " restart(s)";
  summary << ", " << std::fixed << std::setprecision(1) << wall << " s wall time\n"
          << std::defaultfloat << std::setprecision(6);
  for (const auto& line : postprocessors.summary())
    summary << "cosserat: " << line << "\n";
  for (const auto& w : warnings)
    summary << "cosserat: warning: " << w << "\n";
  summary << "cosserat: results in " << dir << "/: ";
  for (const auto& f : postprocessors.files())
    summary << f << ", ";
  summary << "summary.txt, used_parameters.prm, run_info.txt\n";
  pcout << summary.str();
  collective_output(comm,
                    [&]()
                    {
                      if (root)
                        write_file_atomically(dir + "/summary.txt", summary.str());
                    });
  if (!options.quiet)
    fe.print_timer_summary();
  return status;
}
} // namespace cosserat::solver
