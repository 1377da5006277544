#pragma once
/**
 * @file
 * A sparse direct solver of Trilinos Amesos (MUMPS by default) that gives
 * the same bits in every run of the same problem on the same number of
 * ranks, and keeps its symbolic factorization (ordering and analysis) while
 * the sparsity pattern stays the same.
 *
 * On several ranks the matrix and the right-hand sides are gathered onto
 * rank 0, which factorizes and solves alone, and the solution is scattered
 * back: MUMPS fed with a matrix distributed over several ranks gives
 * results that differ in the last bits from run to run (measured with
 * Trilinos 13 and MUMPS 5.5 also when Amesos runs MUMPS on one rank only),
 * while the centralized input is reproducible. MUMPS's numerical pivoting
 * threshold CNTL(1) is set explicitly: Amesos 13 would pass a negative
 * value, which turns pivoting off.
 */

#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <memory>
#include <string>

class Amesos_BaseSolver;
class Epetra_CrsMatrix;
class Epetra_Import;
class Epetra_LinearProblem;
class Epetra_Map;
class Epetra_MpiComm;
class Epetra_MultiVector;

namespace cosserat::solver
{
class DirectSolver
{
public:
  /// @p name: an Amesos solver ("Amesos_Mumps", "Amesos_Klu", ...);
  /// @p pivot_threshold: MUMPS's CNTL(1).
  DirectSolver(const std::string& name, double pivot_threshold);
  ~DirectSolver();

  /// The sparsity pattern is about to change (a new mesh): the solver lets
  /// go of the matrix while it still exists (Amesos refers to it when it is
  /// destroyed), and the next factorization starts with a new analysis.
  void pattern_changed();

  /// Numeric factorization of @p matrix (and the symbolic one when needed).
  /// Throws std::runtime_error on failure.
  void factorize(const dealii::TrilinosWrappers::SparseMatrix& matrix);

  /// x = A^-1 b with the last factorization.
  void solve(dealii::TrilinosWrappers::MPI::Vector& x,
             const dealii::TrilinosWrappers::MPI::Vector& b);

  /// Symbolic factorizations so far.
  unsigned int n_analyses() const { return analyses; }

private:
  void set_up(const Epetra_CrsMatrix& A);
  /// Copy the values of the rank-0 matrix into the rank-local one.
  void copy_values();

  std::string name;
  double pivot_threshold;
  bool symbolic_done = false;
  bool gathered = false; ///< several ranks: the rank-0 copy is used
  unsigned int analyses = 0;
  const Epetra_CrsMatrix* source = nullptr;
  // several ranks: the matrix on rank 0 in the whole communicator, and its
  // copy over a rank-local communicator that the solver sees
  std::unique_ptr<Epetra_Map> serial_map, local_map;
  std::unique_ptr<Epetra_Import> importer;
  std::unique_ptr<Epetra_CrsMatrix> serial_matrix, local_matrix;
  std::unique_ptr<Epetra_MpiComm> self;
  std::unique_ptr<Epetra_MultiVector> local_x, local_b;
  std::unique_ptr<Epetra_LinearProblem> problem;
  std::unique_ptr<Amesos_BaseSolver> solver;
};
} // namespace cosserat::solver
