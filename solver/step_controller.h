#pragma once
/**
 * @file
 * Automatic step control of a loading programme, with the switch from load
 * (displacement) control to path following and the stop criteria. It sees
 * only scalars: the load factor lambda, the generalized load P conjugate to
 * it, the path measure of each step and the Newton statistics, so it is
 * tested without a mesh.
 */

#include "solver/bordered_newton.h"

#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace cosserat::solver
{
/// Settings of the step controller (subsections Step control and Path following).
struct StepControllerSettings
{
  double initial_increment = 0.01; ///< first load increment [-]
  double minimum_increment = 1e-5; ///< smallest load increment [-]
  double maximum_increment = 0.02; ///< largest |load increment| [-]
  double cutback_factor = 0.25;
  double growth_factor = 1.5;
  unsigned int growth_iterations = 4;
  unsigned int max_cutbacks = 5; ///< cutbacks in a row before the run stops
  unsigned int max_steps = 0;    ///< 0: no limit

  bool path_following = false;         ///< Control = arc length
  bool switch_at_start = false;        ///< from the second step on, not at softening
  double switch_stiffness_ratio = 0.0; ///< switch when dP/dlambda <= ratio * initial
  double minimum_path_factor = 1e-4;   ///< smallest tau / tau at the switch
  double maximum_path_factor = 4.0;    ///< largest tau / tau at the switch

  bool stop_at_residual_state = true;
  double residual_stiffness_ratio = 0.1; ///< |dP/dlambda| <= ratio * initial ...
  double residual_interval = 0.1;        ///< ... over this lambda interval
};

/// Why the loading ended.
enum class StopReason
{
  none,
  target_reached,
  residual_state,
  step_limit,
  no_convergence
};

/// Text of a stop reason, for the log and the summary.
std::string to_string(StopReason r);

/**
 * The controller. Call next() for the target of the next step, then
 * accepted() or rejected() with the outcome.
 */
class StepController
{
public:
  explicit StepController(const StepControllerSettings& settings);

  /// Record the generalized load of the initial state (lambda = 0).
  void start(double load);

  /// Target of the next step from the committed load factor.
  StepTarget next() const;

  /// The step converged at load factor @p lambda with generalized load
  /// @p load and path measure @p path (the step's g).
  void accepted(const NewtonOutcome& outcome, double lambda, double load, double path);

  /// The step failed; returns false when the run must stop (the reason is
  /// then no_convergence and message() says why).
  bool rejected(const NewtonOutcome& outcome);

  /// A path step overshot the target lambda = 1: the caller reverts it, and
  /// the next step goes to lambda = 1 under load control.
  void overshoot();
  /// True once that final load-controlled step has failed: path steps may
  /// then end beyond lambda = 1.
  bool overshoot_allowed() const { return final_load_failed; }

  /// Reason to stop after the last accepted step, none to go on.
  StopReason stop_reason() const { return reason; }
  const std::string& message() const { return stop_message; }

  bool path_active() const { return path_mode; }
  double lambda() const { return lambda_committed; }
  unsigned int steps() const { return n_steps; }
  unsigned int cutbacks_in_row() const { return n_cutbacks_in_row; }
  unsigned int total_cutbacks() const { return n_cutbacks; }
  /// Current load increment (load control) or path increment tau (path control).
  double increment() const { return path_mode ? tau : dlambda; }
  /// Slope dP/dlambda of the first step (the initial stiffness).
  double initial_stiffness() const { return initial_slope; }
  /// Largest load seen and the lambda at which it was reached.
  double peak_load() const { return peak; }
  double peak_lambda() const { return lambda_at_peak; }
  /// Step at which path following took over (0: not yet).
  unsigned int switch_step() const { return step_of_switch; }

  /// Write / read the whole state (not the settings) for a checkpoint; a
  /// controller restored from save() continues exactly as the saved one.
  void save(std::ostream& out) const;
  void load(std::istream& in);

private:
  void check_residual_state();

  StepControllerSettings s;
  bool path_mode = false;
  bool final_load_step = false;   ///< next step goes to lambda = 1 under load control
  bool final_load_failed = false; ///< then path steps may overshoot
  double lambda_committed = 0;
  double dlambda; ///< load increment
  double tau = 0; ///< path increment
  double tau_at_switch = 0;
  unsigned int n_steps = 0, n_cutbacks = 0, n_cutbacks_in_row = 0;
  unsigned int step_of_switch = 0;
  double initial_slope = 0, peak = -1e300, lambda_at_peak = 0;
  std::vector<double> lambdas, loads; ///< committed path, starting at lambda = 0
  StopReason reason = StopReason::none;
  std::string stop_message;
};
} // namespace cosserat::solver
