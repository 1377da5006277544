#pragma once
/**
 * @file
 * The loading programme, in the manner of MOOSE's Transient executioner: it
 * owns the step loop with its step controller (the switch to path following,
 * cutbacks, the stop criteria), the checkpoint schedule, interrupts, the
 * postprocessors called after every converged step, and hooks before and
 * after each step (adaptive refinement goes there). The solver it drives
 * only sets up, assembles, solves, commits and reverts.
 */

#include "postprocess/postprocessor.h"
#include "solver/cosserat_solver.h"
#include "solver/step_controller.h"

#include <chrono>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::solver
{
class LoadingProgramme;

/// A hook into the step loop. Hooks are called in the order they were
/// added; their state goes into checkpoints with save()/load().
class StepHook
{
public:
  virtual ~StepHook() = default;
  /// Name, for checkpoints and logs.
  virtual std::string name() const = 0;
  /// Before the target of the next step is taken (collective).
  virtual void before_step(LoadingProgramme& programme) { (void)programme; }
  /// After a converged and committed step, before the postprocessors.
  virtual void after_step(LoadingProgramme& programme) { (void)programme; }
  virtual void save(std::ostream& out) const { (void)out; }
  virtual void load(std::istream& in) { (void)in; }
};

/// The loading programme of one run.
class LoadingProgramme
{
public:
  LoadingProgramme(CosseratSolver& solver, postprocess::PostprocessorSet& postprocessors);
  ~LoadingProgramme();

  /// Add a hook (before run()).
  void add_hook(std::unique_ptr<StepHook> hook);

  /// Run the whole loading (or its rest, from the checkpoint in
  /// options.checkpoint) into the solver's output directory, which the
  /// caller has prepared. Returns the process exit status: 0 done, 3 stopped
  /// without convergence, 128 + the signal after SIGINT/SIGTERM.
  int run(const RunOptions& options);

  CosseratSolver& solver() { return fe; }
  const StepController& controller() const { return *control; }
  /// Where hooks write their log lines (rank 0, unless quiet).
  std::ostream& detail() { return *detail_stream; }
  /// Number of converged steps so far.
  unsigned int step() const { return progress.step; }

private:
  /// State outside the mechanics, kept in checkpoints.
  struct Progress
  {
    unsigned int step = 0;
    double path_total = 0;
    double wall_time_before = 0; ///< of earlier run segments [s]
    unsigned int restarts = 0;
  };
  std::string archive() const;
  void restore(const std::string& archive);
  void checkpoint(const RunOptions& options);
  /// Execute the postprocessors for the committed state and report.
  void postprocess(const postprocess::StepStatistics& statistics);
  void report(const postprocess::Messages& messages);

  CosseratSolver& fe;
  postprocess::PostprocessorSet& postprocessors;
  std::vector<std::unique_ptr<StepHook>> hooks;
  std::unique_ptr<StepController> control;
  Progress progress;
  std::ostream* detail_stream = nullptr;
  std::vector<std::string> warnings; ///< of the postprocessors, for the summary
  std::chrono::steady_clock::time_point t_start;
};
} // namespace cosserat::solver
