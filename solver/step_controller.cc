#include "solver/step_controller.h"

#include "common/archive_io.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cosserat::solver
{
std::string to_string(StopReason r)
{
  switch (r)
  {
  case StopReason::none:
    return "running";
  case StopReason::target_reached:
    return "target reached";
  case StopReason::residual_state:
    return "residual state reached";
  case StopReason::step_limit:
    return "step limit reached";
  case StopReason::no_convergence:
    return "no convergence";
  }
  return "";
}

StepController::StepController(const StepControllerSettings& settings)
    : s(settings), dlambda(settings.initial_increment)
{
}

void StepController::start(double load)
{
  lambdas.assign(1, 0.0);
  loads.assign(1, load);
  peak = load;
}

StepTarget StepController::next() const
{
  StepTarget t;
  t.lambda_start = lambda_committed;
  if (path_mode && !final_load_step)
  {
    t.kind = ControlKind::path;
    t.path_increment = tau;
    return t;
  }
  t.kind = ControlKind::load;
  t.lambda = final_load_step ? 1.0 : std::min(lambda_committed + dlambda, 1.0);
  return t;
}

void StepController::accepted(const NewtonOutcome& outcome, double lambda, double load,
                              double path)
{
  const double step_dlambda = lambda - lambda_committed;
  const double slope = step_dlambda != 0 ? (load - loads.back()) / step_dlambda : 0.0;
  lambdas.push_back(lambda);
  loads.push_back(load);
  lambda_committed = lambda;
  ++n_steps;
  n_cutbacks_in_row = 0;
  if (n_steps == 1)
    initial_slope = slope;
  if (load > peak)
  {
    peak = load;
    lambda_at_peak = lambda;
  }
  const bool quick = outcome.iterations <= s.growth_iterations;
  if (!path_mode || final_load_step)
  {
    if (quick)
      dlambda = std::min(dlambda * s.growth_factor, s.maximum_increment);
    const bool softening = slope <= s.switch_stiffness_ratio * initial_slope;
    if (s.path_following && !path_mode && path > 0 &&
        (s.switch_at_start || (n_steps > 1 && softening)))
    {
      path_mode = true;
      step_of_switch = n_steps;
      // the first path increment continues the last step at the size the
      // load control would have taken next
      tau = path * dlambda / std::abs(step_dlambda);
      tau_at_switch = tau;
    }
  }
  else
  {
    if (quick)
      tau = std::min(tau * s.growth_factor, s.maximum_path_factor * tau_at_switch);
    if (std::abs(step_dlambda) > s.maximum_increment)
      tau *= s.maximum_increment / std::abs(step_dlambda);
  }
  final_load_step = false;

  if (lambda >= 1.0 - 1e-12)
  {
    reason = StopReason::target_reached;
    stop_message = "the target of the loading is reached";
  }
  else if (s.max_steps > 0 && n_steps >= s.max_steps)
  {
    reason = StopReason::step_limit;
    stop_message =
        "Step control/Maximum steps = " + std::to_string(s.max_steps) + " reached";
  }
  else if (s.stop_at_residual_state)
    check_residual_state();
}

void StepController::check_residual_state()
{
  // only after the peak, over a window in which lambda grows monotonically
  const std::size_t last = lambdas.size() - 1;
  if (loads[last] >= peak || last < 2 || !(initial_slope > 0))
    return;
  std::size_t first = last;
  while (first > 0 && lambdas[first - 1] < lambdas[first] &&
         lambdas[last] - lambdas[first] < s.residual_interval)
    --first;
  if (lambdas[last] - lambdas[first] < s.residual_interval ||
      lambdas[first] < lambda_at_peak)
    return;
  double steepest = 0;
  for (std::size_t i = first; i < last; ++i)
    steepest = std::max(
        steepest, std::abs((loads[i + 1] - loads[i]) / (lambdas[i + 1] - lambdas[i])));
  if (steepest <= s.residual_stiffness_ratio * initial_slope)
  {
    reason = StopReason::residual_state;
    std::ostringstream m;
    m << "the residual state is reached: |dP/dlambda| <= " << steepest / initial_slope
      << " x the initial stiffness over the last " << lambdas[last] - lambdas[first]
      << " of the loading (Step control/Residual stiffness ratio = "
      << s.residual_stiffness_ratio << ", Residual interval = " << s.residual_interval
      << ")";
    stop_message = m.str();
  }
}

bool StepController::rejected(const NewtonOutcome& outcome)
{
  ++n_cutbacks;
  ++n_cutbacks_in_row;
  const double factor = std::min(s.cutback_factor, outcome.step_factor);
  if (final_load_step)
  {
    // the final load-controlled step failed: go on along the path instead
    final_load_step = false;
    final_load_failed = true;
    n_cutbacks_in_row = 0;
    return true;
  }
  std::ostringstream m;
  bool stop = false;
  if (path_mode)
  {
    tau *= factor;
    if (tau < s.minimum_path_factor * tau_at_switch)
    {
      stop = true;
      m << "the path increment would fall below Path following/Minimum path factor = "
        << s.minimum_path_factor << " of its first value";
    }
  }
  else
  {
    dlambda *= factor;
    if (dlambda < s.minimum_increment)
    {
      stop = true;
      m << "the increment would fall below Step control/Minimum increment = "
        << s.minimum_increment;
    }
  }
  if (!stop && n_cutbacks_in_row > s.max_cutbacks)
  {
    stop = true;
    m << "more than Step control/Maximum cutbacks = " << s.max_cutbacks
      << " cutbacks in a row";
  }
  if (stop)
  {
    reason = StopReason::no_convergence;
    stop_message = outcome.reason + "; " + m.str();
  }
  return !stop;
}

void StepController::overshoot()
{
  final_load_step = true;
}
void StepController::save(std::ostream& out) const
{
  using binary::put;
  put(out, path_mode);
  put(out, final_load_step);
  put(out, final_load_failed);
  put(out, lambda_committed);
  put(out, dlambda);
  put(out, tau);
  put(out, tau_at_switch);
  put(out, n_steps);
  put(out, n_cutbacks);
  put(out, n_cutbacks_in_row);
  put(out, step_of_switch);
  put(out, initial_slope);
  put(out, peak);
  put(out, lambda_at_peak);
  put(out, lambdas);
  put(out, loads);
  put(out, int(reason));
  put(out, stop_message);
}

void StepController::load(std::istream& in)
{
  using binary::get;
  get(in, path_mode);
  get(in, final_load_step);
  get(in, final_load_failed);
  get(in, lambda_committed);
  get(in, dlambda);
  get(in, tau);
  get(in, tau_at_switch);
  get(in, n_steps);
  get(in, n_cutbacks);
  get(in, n_cutbacks_in_row);
  get(in, step_of_switch);
  get(in, initial_slope);
  get(in, peak);
  get(in, lambda_at_peak);
  get(in, lambdas);
  get(in, loads);
  int r = 0;
  get(in, r);
  reason = StopReason(r);
  get(in, stop_message);
}
} // namespace cosserat::solver
