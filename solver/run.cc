// The loading programme: step control with the switch to path following,
// the response and step logs, fields, plot and summary.
#include "solver/cosserat_solver.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

int CosseratSolver::run(const std::string& used_parameters_text)
{
  namespace fs = std::filesystem;
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  const std::string dir = settings.output.directory;
  if (root)
  {
    fs::create_directories(dir);
    std::ofstream(dir + "/used_parameters.prm") << used_parameters_text;
  }
  MPI_Barrier(comm);
  const auto t_start = std::chrono::steady_clock::now();
  setup();
  pcout << "cosserat: " << triangulation.n_global_active_cells() << " cells, "
        << dof_handler.n_dofs() << " DoFs, " << Utilities::MPI::n_mpi_processes(comm)
        << " MPI rank(s), linear solver " << settings.linear.type << ", control "
        << settings.path.control << "\n";

  std::ofstream response_csv, steps_csv;
  if (root)
  {
    response_csv.open(dir + "/response.csv");
    response_csv << problem.response_header() << ",control,path_measure\n"
                 << std::setprecision(10);
    steps_csv.open(dir + "/steps.csv");
    steps_csv << "step,lambda,control,increment,newton_iterations,line_search_halvings,"
                 "linear_iterations,force_residual,moment_residual,cutbacks,wall_time\n"
              << std::setprecision(8);
  }
  double path_total = 0;
  auto write_response = [&](unsigned int step, bool path_control)
  {
    const auto row = problem.response_row(response(step));
    if (root)
    {
      for (std::size_t i = 0; i < row.size(); ++i)
        response_csv << (i ? "," : "") << row[i];
      response_csv << "," << (path_control ? 1 : 0) << "," << path_total << "\n"
                   << std::flush;
    }
  };
  write_response(0, false);
  write_fields(0, 0.0);

  StepController control(step_controller_settings(settings));
  control.start(committed_load);
  bool fields_current = true;
  unsigned int step = 0;
  while (control.stop_reason() == StopReason::none)
  {
    const StepTarget target = control.next();
    const auto t_step = std::chrono::steady_clock::now();
    if (target.kind == ControlKind::load)
      pcout << "  step " << step + 1 << ": load " << lambda_committed << " -> "
            << target.lambda << " (" << problem.progress_text(target.lambda) << ")\n";
    else
      pcout << "  step " << step + 1 << ": arc length, path increment " << std::scientific
            << std::setprecision(3) << target.path_increment << std::defaultfloat
            << std::setprecision(6) << " mm^2 from load " << lambda_committed << "\n";
    NewtonOutcome outcome = solve_step(target);
    if (outcome.converged && target.kind == ControlKind::path)
    {
      if (lambda_trial > 1.0 + 1e-12 && !control.overshoot_allowed())
      {
        pcout << "    the step passed the target (load " << lambda_trial
              << "): the last step goes to load 1 under displacement control\n";
        revert();
        control.overshoot();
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
      const double before = control.increment();
      if (!control.rejected(outcome))
        break;
      pcout << "    cut back (" << outcome.reason
            << "): " << (control.path_active() ? "path increment " : "increment ")
            << before << " -> " << control.increment() << "\n";
      continue;
    }
    path_total += outcome.path;
    commit();
    control.accepted(outcome, lambda_committed, committed_load, outcome.path);
    ++step;
    log.push_back(outcome);
    const double elapsed = seconds_since(t_start);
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
    if (control.switch_step() == step)
      pcout << "  the response softens (dP/dlambda <= "
            << settings.path.switch_stiffness_ratio
            << " x initial): arc-length control from the next step on\n";
    write_response(step, target.kind == ControlKind::path);
    if (root)
      steps_csv << step << "," << lambda_committed << ","
                << (target.kind == ControlKind::path ? "arc_length" : "displacement")
                << ","
                << (target.kind == ControlKind::path
                        ? target.path_increment
                        : target.lambda - target.lambda_start)
                << "," << outcome.iterations << "," << outcome.halvings << ","
                << outcome.linear_iterations << "," << outcome.force_residual << ","
                << outcome.moment_residual << "," << control.cutbacks_in_row() << ","
                << seconds_since(t_step) << "\n"
                << std::flush;
    fields_current = false;
    if (settings.output.every > 0 && step % settings.output.every == 0)
    {
      write_fields(step, lambda_committed);
      fields_current = true;
    }
  }
  if (!fields_current)
    write_fields(step, lambda_committed);
  if (root)
  {
    response_csv.close();
    if (settings.output.plot)
    {
      const std::string gp = dir + "/response.gp";
      std::ofstream(gp) << problem.plot_script(dir + "/response.csv",
                                               dir + "/response.png");
      if (std::system("command -v gnuplot >/dev/null 2>&1") == 0 &&
          std::system(("gnuplot '" + gp + "' 2>/dev/null").c_str()) != 0)
        pcout << "cosserat: gnuplot failed on " << gp << "\n";
      const std::string profile_script =
          problem.profile_plot_script(dir + "/profile.csv", dir + "/profile.png");
      if (!profile_script.empty())
      {
        const std::string pgp = dir + "/profile.gp";
        std::ofstream(pgp) << profile_script;
        if (std::system("command -v gnuplot >/dev/null 2>&1") == 0 &&
            std::system(("gnuplot '" + pgp + "' 2>/dev/null").c_str()) != 0)
          pcout << "cosserat: gnuplot failed on " << pgp << "\n";
      }
    }
  }
  const StopReason reason = control.stop_reason();
  const int status = reason == StopReason::no_convergence ? 3 : 0;
  std::ostringstream summary;
  summary << "cosserat: " << to_string(reason) << " at step " << step << ", load "
          << lambda_committed << " (" << problem.progress_text(lambda_committed)
          << "): " << control.message();
  if (status != 0)
    summary << ". The output holds the last converged step.";
  pcout << summary.str() << "\n";
  if (status != 0 && root)
    std::cerr << summary.str() << "\n";
  pcout << "cosserat: " << step << " steps, " << control.total_cutbacks() << " cutbacks";
  if (control.switch_step() > 0)
    pcout << ", arc-length control from step " << control.switch_step() + 1;
  pcout << ", peak of the generalized load at load " << control.peak_lambda() << " ("
        << problem.progress_text(control.peak_lambda()) << "), "
        << linear_solver->n_hierarchies() << " multigrid hierarchies, "
        << linear_solver->n_fallbacks() << " direct fall-backs, " << std::fixed
        << std::setprecision(1) << seconds_since(t_start) << " s\n"
        << std::defaultfloat;
  timer.print_summary();
  pcout << "Results in " << dir << "/: solution.pvd (open in ParaView), response.csv, "
        << "response.png, "
        << (problem.profile().enabled ? "profile.csv, profile.png, " : "")
        << "steps.csv, used_parameters.prm\n";
  return status;
}
} // namespace cosserat::solver
