// The loading programme: step control with the switch to path following,
// the response and step logs, fields, checkpoints, interrupts, plot and
// summary.
#include "solver/cosserat_solver.h"

#include "postprocess/postprocessor.h"

#include "common/interrupt.h"
#include "common/run_directory.h"
#include "solver/collective_output.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <regex>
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

std::vector<std::string> split_header(const std::string& header)
{
  std::vector<std::string> names;
  std::stringstream s(header);
  std::string name;
  while (std::getline(s, name, ','))
    names.push_back(name);
  return names;
}

/// "name = value, ..." of a response row.
std::string named_row(const std::vector<std::string>& names,
                      const std::vector<double>& row)
{
  std::ostringstream s;
  s << std::setprecision(6);
  for (std::size_t i = 0; i < row.size() && i < names.size(); ++i)
    s << (i ? ", " : "") << names[i] << " = " << row[i];
  return s.str();
}

/// Remove the fields and profiles of steps after @p step that a killed run
/// left: the restarted run writes its own.
void remove_outputs_after(const std::string& dir, unsigned int step)
{
  namespace fs = std::filesystem;
  const std::regex numbered("(solution|profile)_([0-9]+)[.].*");
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(dir, ec))
  {
    std::smatch m;
    const std::string name = item.path().filename().string();
    if (std::regex_match(name, m, numbered) && std::stoul(m[2].str()) > step)
      fs::remove(item.path(), ec);
  }
}
} // namespace

void CosseratSolver::write_csv_files() const
{
  const std::string dir = settings.output.directory;
  collective_output(comm,
                    [&]()
                    {
                      if (Utilities::MPI::this_mpi_process(comm) != 0)
                        return;
                      write_file_atomically(dir + "/response.csv",
                                            progress.response_text);
                      write_file_atomically(dir + "/steps.csv", progress.steps_text);
                    });
}

int CosseratSolver::run(const RunOptions& options)
{
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  const std::string dir = settings.output.directory;
  const bool restart = !options.checkpoint.empty();
  used_parameters_text = options.used_parameters;
  install_interrupt_handlers();
  static std::ostream discard(nullptr);
  std::ostream& detail = options.quiet || !root ? discard : std::cout;
  collective_output(comm,
                    [&]()
                    {
                      if (root && !restart)
                        write_file_atomically(dir + "/used_parameters.prm",
                                              options.used_parameters);
                    });
  const auto t_start = std::chrono::steady_clock::now();
  setup(options.checkpoint);
  pcout << "cosserat: " << triangulation.n_global_active_cells() << " cells, "
        << dof_handler.n_dofs() << " DoFs, " << Utilities::MPI::n_mpi_processes(comm)
        << " MPI rank(s), linear solver " << settings.linear.type << ", control "
        << settings.path.control << "\n";

  const auto names = split_header(problem.response_header());
  if (restart)
  {
    ++progress.restarts;
    if (root)
      remove_outputs_after(dir, progress.step);
    pcout << "cosserat: restart " << progress.restarts << " from " << options.checkpoint
          << " at step " << progress.step << ", load " << lambda_committed << " ("
          << problem.progress_text(lambda_committed) << ")\n";
  }
  else
  {
    std::ostringstream r, st;
    r << problem.response_header() << ",control,path_measure\n";
    st << "step,lambda,control,increment,newton_iterations,line_search_halvings,"
          "linear_iterations,force_residual,moment_residual,cutbacks,wall_time\n";
    progress = Progress();
    progress.response_text = r.str();
    progress.steps_text = st.str();
  }
  auto add_response = [&](bool path_control)
  {
    const auto row = problem.response_row(response(progress.step));
    std::ostringstream line;
    line << std::setprecision(10);
    for (std::size_t i = 0; i < row.size(); ++i)
      line << (i ? "," : "") << row[i];
    line << "," << (path_control ? 1 : 0) << "," << progress.path_total << "\n";
    progress.response_text += line.str();
    progress.last_row = row;
    if (committed_load > progress.peak_load)
    {
      progress.peak_load = committed_load;
      progress.peak_row = row;
    }
  };
  if (!restart)
  {
    add_response(false);
    write_csv_files();
    write_fields(0, 0.0);
    control = std::make_unique<StepController>(step_controller_settings(settings));
    control->start(committed_load);
  }
  else
    write_csv_files(); // the rows up to the checkpoint, none after it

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
  while (control->stop_reason() == StopReason::none)
  {
    signal = Utilities::MPI::max(interrupt_signal(), comm);
    if (signal != 0)
      break;
    const StepTarget target = control->next();
    const auto t_step = std::chrono::steady_clock::now();
    if (target.kind == ControlKind::load)
      detail << "  step " << progress.step + 1 << ": load " << lambda_committed << " -> "
             << target.lambda << " (" << problem.progress_text(target.lambda) << ")\n";
    else
      detail << "  step " << progress.step + 1 << ": arc length, path increment "
             << std::scientific << std::setprecision(3) << target.path_increment
             << std::defaultfloat << std::setprecision(6) << " mm^2 from load "
             << lambda_committed << "\n";
    NewtonOutcome outcome = solve_step(target, detail);
    if (outcome.converged && target.kind == ControlKind::path)
    {
      if (lambda_trial > 1.0 + 1e-12 && !control->overshoot_allowed())
      {
        detail << "    the step passed the target (load " << lambda_trial
               << "): the last step goes to load 1 under displacement control\n";
        revert();
        control->overshoot();
        continue;
      }
      const double alignment = path_alignment();
      if (alignment < 0)
      {
        outcome.converged = false;
        std::ostringstream why;
        why << "the step went back along the path (alignment of its strain increments "
               "with the previous step's "
            << alignment << " < 0)";
        outcome.reason = why.str();
      }
    }
    if (!outcome.converged)
    {
      revert();
      const double before = control->increment();
      if (!control->rejected(outcome))
        break;
      detail << "    cut back (" << outcome.reason
             << "): " << (control->path_active() ? "path increment " : "increment ")
             << before << " -> " << control->increment() << "\n";
      continue;
    }
    progress.path_total += outcome.path;
    commit();
    control->accepted(outcome, lambda_committed, committed_load, outcome.path);
    ++progress.step;
    const unsigned int step = progress.step;
    const double elapsed = progress.wall_time_before + seconds_since(t_start);
    pcout << "  step " << std::setw(4) << step << "  "
          << problem.progress_text(lambda_committed)
          << (target.kind == ControlKind::path ? "  [arc length]" : "") << "  iterations "
          << outcome.iterations << "  residual " << std::scientific
          << std::setprecision(2) << outcome.force_residual << std::defaultfloat
          << "  elapsed " << std::fixed << std::setprecision(1) << elapsed << " s";
    if (lambda_committed > 0)
      pcout << "  remaining <~" << elapsed / lambda_committed * (1.0 - lambda_committed)
            << " s";
    pcout << std::defaultfloat << std::setprecision(6) << std::endl;
    if (control->switch_step() == step)
      detail << "  the response softens (dP/dlambda <= "
             << settings.path.switch_stiffness_ratio
             << " x initial): arc-length control from the next step on\n";
    add_response(target.kind == ControlKind::path);
    {
      std::ostringstream line;
      line << std::setprecision(8) << step << "," << lambda_committed << ","
           << (target.kind == ControlKind::path ? "arc_length" : "displacement") << ","
           << (target.kind == ControlKind::path ? target.path_increment
                                                : target.lambda - target.lambda_start)
           << "," << outcome.iterations << "," << outcome.halvings << ","
           << outcome.linear_iterations << "," << outcome.force_residual << ","
           << outcome.moment_residual << "," << control->cutbacks_in_row() << ","
           << seconds_since(t_step) << "\n";
      progress.steps_text += line.str();
    }
    write_csv_files();
    progress.fields_current = false;
    if (settings.output.every > 0 && step % settings.output.every == 0)
    {
      write_fields(step, lambda_committed);
      progress.fields_current = true;
    }
    if (control->stop_reason() == StopReason::none && checkpoint_due())
    {
      progress.wall_time_before += seconds_since(t_start);
      write_checkpoint();
      progress.wall_time_before -= seconds_since(t_start);
      t_checkpoint = std::chrono::steady_clock::now();
      detail << "  checkpoint at step " << step << " in " << dir << "/checkpoint\n";
    }
  }
  const unsigned int step = progress.step;
  if (!progress.fields_current)
  {
    write_fields(step, lambda_committed);
    progress.fields_current = true;
  }
  const double wall = progress.wall_time_before + seconds_since(t_start);
  if (signal != 0)
  {
    progress.wall_time_before = wall;
    write_checkpoint();
    std::ostringstream text;
    text << "cosserat: interrupted at step " << step << " ("
         << problem.progress_text(lambda_committed) << ") by "
         << interrupt_description(signal)
         << "; the output holds the last converged step, and '"
         << (options.restart_command.empty() ? "cosserat FILE.prm --restart " + dir
                                             : options.restart_command)
         << "' continues the run";
    pcout << text.str() << std::endl;
    if (root)
      std::cerr << text.str() << std::endl;
    return interrupt_exit_status(signal);
  }
  // figures and other products of the finished outputs (postprocess/)
  const postprocess::RunOutput run_output{problem, dir, settings.output.plot};
  collective_output(comm,
                    [&]()
                    {
                      if (root)
                        pcout << postprocess::run_all(run_output);
                    });
  const StopReason reason = control->stop_reason();
  const int status = reason == StopReason::no_convergence ? 3 : 0;
  std::ostringstream summary;
  summary << "cosserat: " << to_string(reason) << " at step " << step << ", load "
          << lambda_committed << " (" << problem.progress_text(lambda_committed)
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
  summary << ", " << linear_solver->n_hierarchies() << " multigrid hierarchies, "
          << linear_solver->n_fallbacks() << " direct fall-backs";
  if (progress.restarts > 0)
    summary << ", " << progress.restarts << " restart(s)";
  summary << ", " << std::fixed << std::setprecision(1) << wall << " s wall time\n"
          << std::defaultfloat << std::setprecision(6);
  summary << "cosserat: peak of the generalized load at load " << control->peak_lambda()
          << " (" << problem.progress_text(control->peak_lambda())
          << "): " << named_row(names, progress.peak_row) << "\n";
  summary << "cosserat: last step: " << named_row(names, progress.last_row) << "\n";
  summary << "cosserat: results in " << dir
          << "/: solution.pvd (open in ParaView; its time is the load factor), "
             "response.csv, "
          << (problem.profile().enabled ? "profile.csv, " : "");
  for (const auto& e : postprocess::postprocessor_registry().entries())
    for (const auto& f : e.create()->files(run_output))
      summary << f << ", ";
  summary << "steps.csv, summary.txt, used_parameters.prm, run_info.txt\n";
  pcout << summary.str();
  collective_output(comm,
                    [&]()
                    {
                      if (root)
                        write_file_atomically(dir + "/summary.txt", summary.str());
                    });
  if (!options.quiet)
    timer.print_summary();
  return status;
}
} // namespace cosserat::solver
