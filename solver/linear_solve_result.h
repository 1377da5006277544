#pragma once
/**
 * @file
 * What a linear solve reports to Newton's loop (solver/bordered_newton.h)
 * and what the linear solvers (solver/linear_solver.h) return.
 */

#include <string>

namespace cosserat::solver
{
/// Outcome of a linear solve.
struct LinearSolveResult
{
  bool ok = true;
  unsigned int iterations = 0; ///< Krylov iterations, summed over right-hand sides
  std::string error;           ///< why it failed
  std::string note;            ///< e.g. "hierarchy rebuilt", "direct fall-back"
};
} // namespace cosserat::solver
