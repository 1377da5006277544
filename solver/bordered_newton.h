#pragma once
/**
 * @file
 * Newton-Raphson for one load step of a system whose load factor lambda is
 * an unknown, with one scalar constraint that fixes it (a bordered system):
 *
 *   r(u, lambda) = 0,        c(u, lambda) = 0.
 *
 * Two constraints are offered (see docs/theory.md, "Path following"):
 *  - load control (displacement control for prescribed displacements):
 *    c = lambda - lambda_target;
 *  - path control: c = g(u0) + n.(u - u0) - tau, the plane through the
 *    predictor u0 normal to n = dg/du(u0), where g is a path measure of the
 *    step (in the FE solver the volume integral of the equivalent
 *    deviatoric strain increment) and tau the prescribed path increment.
 *
 * Every iteration solves K a = r and K b = f_lambda with one matrix and one
 * preconditioner, and takes
 *
 *   dlambda = (-c - n.a) / (n.b + dc/dlambda),   du = a + dlambda b,
 *
 * followed by a backtracking line search on every correction. The
 * algorithm is independent of the discretisation: the FE solver and the
 * unit test's chain of springs implement the same System interface.
 *
 * System interface (a class with these members):
 *   Evaluation evaluate();                 residual, tangent, f_lambda and
 *                                          the path gradient at the iterate
 *   double lambda() const;                 load factor of the iterate
 *   LinearSolveResult solve(bool need_b);  a (and b if asked)
 *   void fix_plane(double g);              store the path gradient n and the
 *                                          iterate u0 of the predictor, g = g(u0)
 *   double plane_measure() const;          g(u0) + n.(u - u0)
 *   double gradient_dot_a() const;         n.a
 *   double gradient_dot_b() const;         n.b
 *   void start_correction(double dlambda); base := iterate, d := a + dlambda b
 *   void set_step_length(double alpha);    iterate := base + alpha d
 *   double relative_correction(double alpha) const;  |alpha d| / |u - u_start|
 */

#include "solver/linear_solve_result.h"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

namespace cosserat::solver
{
/// Which constraint closes the bordered system of a step.
enum class ControlKind
{
  load, ///< c = lambda - lambda_target (displacement control)
  path  ///< c = g(u) - tau (path following)
};

/// What one step is asked to reach.
struct StepTarget
{
  ControlKind kind = ControlKind::load;
  double lambda = 0;         ///< used by load control
  double path_increment = 0; ///< tau, used by path control
  double lambda_start = 0;   ///< committed load factor (scale of c under load control)
};

/// One evaluation of the residual at the current iterate.
struct Evaluation
{
  bool material_ok = true;
  double step_factor = 1.0;           ///< smallest step factor asked by failing points
  std::string reason;                 ///< why a material point failed
  double force = 0;                   ///< relative force residual
  double moment = 0;                  ///< relative moment residual
  double path = 0;                    ///< g(u), the path measure of the step so far
  unsigned int unreliable_points = 0; ///< material points with an unchecked accuracy
  std::string unreliable_reason;      ///< the message of one of them
};

/// Settings of the Newton loop.
struct NewtonSettings
{
  unsigned int max_iterations = 15; ///< linear solves
  unsigned int max_halvings = 4;    ///< line-search halvings per correction
  double force_tolerance = 1e-6;
  double moment_tolerance = 1e-6;
  double correction_tolerance = 1e-4;
  double path_tolerance = 1e-6; ///< |g - tau| / tau
  /// Stop when the residual, still above 100 times the force tolerance, has
  /// not fallen below this fraction of its value three Newton iterations
  /// before (0: never): Newton no longer contracts, and a smaller step is
  /// cheaper than the iteration limit.
  double minimum_contraction = 0;
};

/// Statistics of one Newton solve.
struct NewtonOutcome
{
  bool converged = false;
  unsigned int iterations = 0;        ///< linear solves (Newton corrections)
  unsigned int halvings = 0;          ///< line-search halvings, all corrections
  unsigned int linear_iterations = 0; ///< Krylov iterations, all solves
  double force_residual = 0;          ///< relative, last evaluation
  double moment_residual = 0;         ///< relative, last evaluation
  double constraint_residual = 0;     ///< relative, last evaluation
  double step_factor = 1;             ///< smallest suggested factor of failing points
  double lambda = 0;                  ///< load factor reached
  double path = 0;                    ///< path measure g reached
  unsigned int unreliable_points = 0; ///< of the last evaluation (material points)
  std::string unreliable_reason;      ///< the message of one of them
  std::string reason;                 ///< why it failed, with the numbers
  std::vector<double> force_history;  ///< relative force residual per iteration
};

namespace detail
{
inline std::string sci(double x)
{
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", x);
  return buffer;
}
} // namespace detail

/// Relative residual of the constraint of @p target at @p e.
template <class System>
double constraint_residual(const System& system, const StepTarget& target)
{
  if (target.kind == ControlKind::load)
  {
    const double scale = std::abs(target.lambda - target.lambda_start);
    return std::abs(system.lambda() - target.lambda) / (scale > 0 ? scale : 1.0);
  }
  return std::abs(system.plane_measure() - target.path_increment) /
         std::abs(target.path_increment);
}

/**
 * Solve one step from the system's current iterate (the predictor) to the
 * target. Progress goes to @p log, one line per evaluation.
 */
template <class System>
NewtonOutcome solve_bordered(System& system, const StepTarget& target,
                             const NewtonSettings& s, std::ostream& log)
{
  NewtonOutcome out;
  std::vector<double> merits; ///< after each accepted correction
  double previous_merit = 0, alpha = 1.0, last_correction = 0;
  unsigned int halvings_now = 0;
  bool have_correction = false;
  while (true)
  {
    const Evaluation e = system.evaluate();
    // the path constraint is linearised once, at the predictor: a normal
    // plane through it (Riks), so that it is met exactly after one
    // correction whatever the kinks of g
    if (target.kind == ControlKind::path && !have_correction && out.iterations == 0)
      system.fix_plane(e.path);
    const double c = constraint_residual(system, target);
    const bool finite = e.material_ok && std::isfinite(e.force) &&
                        std::isfinite(e.moment) && std::isfinite(c);
    const double merit = finite ? e.force + e.moment + c : INFINITY;

    // Backtrack while the last correction made things worse.
    if (have_correction && merit > previous_merit && halvings_now < s.max_halvings)
    {
      ++halvings_now;
      ++out.halvings;
      alpha *= 0.5;
      log << "      line search: residual "
          << (finite ? detail::sci(merit)
                     : std::string(e.material_ok ? "nan" : "(material failed)"))
          << " > " << detail::sci(previous_merit) << ", step length " << alpha << "\n";
      system.set_step_length(alpha);
      continue;
    }
    out.lambda = system.lambda();
    out.path = e.path;
    out.unreliable_points = e.unreliable_points;
    out.unreliable_reason = e.unreliable_reason;
    if (!e.material_ok)
    {
      out.step_factor = e.step_factor;
      out.reason = "material point failed: " + e.reason;
      return out;
    }
    out.force_residual = e.force;
    out.moment_residual = e.moment;
    out.constraint_residual = c;
    out.force_history.push_back(e.force);
    log << "      iteration " << out.iterations << "  force residual "
        << detail::sci(e.force) << "  moment residual " << detail::sci(e.moment);
    if (target.kind == ControlKind::path)
      log << "  path residual " << detail::sci(c) << "  lambda " << system.lambda();
    if (!finite)
    {
      log << std::endl;
      out.reason = "the residual is not finite";
      return out;
    }
    if (have_correction)
    {
      last_correction = system.relative_correction(alpha);
      log << "  correction " << detail::sci(last_correction);
      const bool forces_ok = e.force <= s.force_tolerance;
      const bool moments_ok = e.moment <= s.moment_tolerance;
      const bool constraint_ok =
          target.kind == ControlKind::load ? c <= 1e-10 : c <= s.path_tolerance;
      const bool correction_ok = last_correction <= s.correction_tolerance ||
                                 e.force <= 1e-3 * s.force_tolerance;
      if (forces_ok && moments_ok && constraint_ok && correction_ok)
      {
        log << std::endl;
        out.converged = true;
        return out;
      }
      merits.push_back(merit);
      const std::size_t k = merits.size();
      // near the tolerance a slow contraction still ends within a few
      // iterations: only a residual far above it is given up
      if (s.minimum_contraction > 0 && k >= 4 &&
          merits[k - 1] > 100 * s.force_tolerance &&
          !(merits[k - 1] <= s.minimum_contraction * merits[k - 4]))
      {
        log << "\n";
        out.reason = "Newton stopped contracting: the residual went from " +
                     detail::sci(merits[k - 4]) + " to " + detail::sci(merits[k - 1]) +
                     " over 3 iterations (more than Newton/Minimum contraction = " +
                     detail::sci(s.minimum_contraction) + " of it)";
        return out;
      }
      // no decrease after all halvings: go on from the shortest step (the
      // residual of a direction-dependent law is not smooth where strain
      // increments reverse), unless it grew by orders of magnitude
      if (merit > 1e3 * std::max(previous_merit, s.force_tolerance))
      {
        log << "\n";
        out.reason = "Newton diverges: the residual grew to " + detail::sci(merit) +
                     " from " + detail::sci(previous_merit) + " after " +
                     std::to_string(halvings_now) + " line-search halvings";
        return out;
      }
    }
    log << std::endl;
    if (out.iterations == s.max_iterations)
    {
      std::string why;
      auto add = [&why](const char* what, double value, double tolerance)
      {
        if (value > tolerance)
          why += std::string(why.empty() ? "" : ", ") + what + " " + detail::sci(value) +
                 " > " + detail::sci(tolerance);
      };
      add("force residual", e.force, s.force_tolerance);
      add("moment residual", e.moment, s.moment_tolerance);
      add("constraint residual", c,
          target.kind == ControlKind::load ? 1e-10 : s.path_tolerance);
      if (e.force > 1e-3 * s.force_tolerance)
        add("correction", last_correction, s.correction_tolerance);
      out.reason = "Newton did not converge in " + std::to_string(s.max_iterations) +
                   " iterations (" + why + ")";
      return out;
    }

    // Bordered correction: two right-hand sides, one matrix.
    const bool need_b =
        target.kind == ControlKind::path || std::abs(system.lambda() - target.lambda) > 0;
    const LinearSolveResult linear = system.solve(need_b);
    out.linear_iterations += linear.iterations;
    if (!linear.ok)
    {
      out.reason = "the linear solver failed (" + linear.error + ")";
      return out;
    }
    if (linear.iterations > 0 || !linear.note.empty())
      log << "      (linear solver: " << linear.iterations << " iterations"
          << (linear.note.empty() ? "" : ", " + linear.note) << ")\n";
    double dlambda = 0;
    if (target.kind == ControlKind::load)
      dlambda = target.lambda - system.lambda();
    else
    {
      const double gb = system.gradient_dot_b();
      if (!(std::abs(gb) > 0) || !std::isfinite(gb))
      {
        out.reason = "the path constraint is singular (g.b = " + detail::sci(gb) + ")";
        return out;
      }
      dlambda =
          (target.path_increment - system.plane_measure() - system.gradient_dot_a()) / gb;
    }
    ++out.iterations;
    system.start_correction(dlambda);
    alpha = 1.0;
    halvings_now = 0;
    have_correction = true;
    previous_merit = merit;
    system.set_step_length(alpha);
  }
}
} // namespace cosserat::solver
