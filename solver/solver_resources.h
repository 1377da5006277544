#pragma once
/**
 * @file
 * Failures of the linear solvers that no smaller step cures: the direct
 * solver could not allocate its work space (MUMPS reports INFOG(1) = -13
 * through Amesos). They stop the run with a message (exit 3) instead of
 * being retried as cut-backs.
 */

#include <string>

namespace cosserat::solver
{
/// Whether @p message (of a failed direct solve) reports an allocation
/// failure of the solver.
bool is_out_of_memory(const std::string& message);

/// Throw a ResourceError (common/exit_status.h) naming @p solver if
/// @p message reports an allocation failure.
void throw_if_out_of_memory(const std::string& solver, const std::string& message);
} // namespace cosserat::solver
