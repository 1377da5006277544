#pragma once
/**
 * @file
 * The linear solver of the Newton corrections: a sparse direct solver
 * (Trilinos Amesos), or GMRES preconditioned by Trilinos ML smoothed
 * aggregation with the rigid-body modes of the (u1, u2, omega) system as
 * near-null space. The multigrid hierarchy is built at the first iteration
 * of a step and rebuilt when GMRES needs more than a set factor of the
 * iterations it needed right after the last rebuild (the tangent changes
 * quickly once a band forms); when GMRES still fails, the direct solver
 * takes over before the step is cut. The direct solver is
 * solver/direct_solver.h (reproducible bits, analysis kept while the
 * pattern is the same).
 */

#include "solver/direct_solver.h"
#include "solver/fe_parameters.h"
#include "solver/linear_solve_result.h"

#include <deal.II/base/timer.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <memory>
#include <vector>

class Epetra_MultiVector;

namespace cosserat::solver
{
class LinearSolver
{
public:
  LinearSolver(const LinearSolverParameters& parameters,
               const dealii::DoFHandler<2>& dof_handler, dealii::TimerOutput& timer);
  ~LinearSolver();

  /// A new load step starts: the next solve builds a fresh hierarchy.
  void new_step() { fresh_hierarchy_wanted = true; }
  /// The mesh (and the sparsity pattern) changed.
  void pattern_changed()
  {
    fresh_hierarchy_wanted = true;
    amg.reset(); // built on the old matrix
    null_space.reset();
    if (direct)
      direct->pattern_changed();
  }

  /// Solve matrix * x[i] = b[i] for every pair, with one factorization or
  /// one hierarchy. The constraints are not applied here.
  LinearSolveResult
  solve(const dealii::TrilinosWrappers::SparseMatrix& matrix,
        const std::vector<dealii::TrilinosWrappers::MPI::Vector*>& x,
        const std::vector<const dealii::TrilinosWrappers::MPI::Vector*>& b);

  /// Hierarchies built so far, and direct fall-backs (for the log and tests).
  unsigned int n_hierarchies() const { return hierarchies; }
  unsigned int n_fallbacks() const { return fallbacks; }

private:
  void build_hierarchy(const dealii::TrilinosWrappers::SparseMatrix& matrix);
  LinearSolveResult
  solve_direct(const dealii::TrilinosWrappers::SparseMatrix& matrix,
               const std::vector<dealii::TrilinosWrappers::MPI::Vector*>& x,
               const std::vector<const dealii::TrilinosWrappers::MPI::Vector*>& b);
  /// GMRES on all right-hand sides; false if one did not converge.
  bool gmres(const dealii::TrilinosWrappers::SparseMatrix& matrix,
             const std::vector<dealii::TrilinosWrappers::MPI::Vector*>& x,
             const std::vector<const dealii::TrilinosWrappers::MPI::Vector*>& b,
             unsigned int& iterations, unsigned int& worst);

  const LinearSolverParameters& p;
  const dealii::DoFHandler<2>& dof_handler;
  dealii::TimerOutput& timer;
  std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
  std::unique_ptr<DirectSolver> direct;
  std::unique_ptr<Epetra_MultiVector> null_space;
  bool fresh_hierarchy_wanted = true;
  unsigned int iterations_after_rebuild = 0; ///< worst GMRES count with a fresh hierarchy
  unsigned int hierarchies = 0, fallbacks = 0;
};
} // namespace cosserat::solver
