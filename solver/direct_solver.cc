#include "solver/direct_solver.h"

#include <Amesos.h>
#include <Amesos_BaseSolver.h>
#include <Epetra_CrsMatrix.h>
#include <Epetra_Import.h>
#include <Epetra_LinearProblem.h>
#include <Epetra_Map.h>
#include <Epetra_MpiComm.h>
#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <stdexcept>
#include <vector>

namespace cosserat::solver
{
DirectSolver::DirectSolver(const std::string& name, double pivot_threshold)
    : name(name), pivot_threshold(pivot_threshold)
{
}

DirectSolver::~DirectSolver()
{
  // the solver refers to the problem, the problem to the matrices
  solver.reset();
  problem.reset();
}

void DirectSolver::pattern_changed()
{
  solver.reset();
  problem.reset();
  symbolic_done = false;
  source = nullptr;
}

void DirectSolver::copy_values()
{
  std::vector<int> columns;
  for (int i = 0; i < serial_map->NumMyElements(); ++i)
  {
    int count = 0;
    double* values = nullptr;
    int* indices = nullptr;
    serial_matrix->ExtractMyRowView(i, count, values, indices);
    columns.resize(count);
    for (int k = 0; k < count; ++k)
      columns[k] = serial_matrix->ColMap().GID(indices[k]);
    if (local_matrix->Filled())
      local_matrix->ReplaceGlobalValues(serial_map->GID(i), count, values,
                                        columns.data());
    else
      local_matrix->InsertGlobalValues(serial_map->GID(i), count, values, columns.data());
  }
}

void DirectSolver::set_up(const Epetra_CrsMatrix& A)
{
  solver.reset();
  problem.reset();
  const Epetra_Comm& comm = A.Comm();
  gathered = comm.NumProc() > 1;
  const int n = A.NumGlobalRows();
  const Epetra_CrsMatrix* operator_matrix = &A;
  if (gathered)
  {
    const bool root = comm.MyPID() == 0;
    // every row on rank 0, in the global index order
    serial_map = std::make_unique<Epetra_Map>(n, root ? n : 0, 0, comm);
    importer = std::make_unique<Epetra_Import>(*serial_map, A.RowMap());
    serial_matrix = std::make_unique<Epetra_CrsMatrix>(Copy, *serial_map, 0);
    if (serial_matrix->Import(A, *importer, Insert) != 0 ||
        serial_matrix->FillComplete(*serial_map, *serial_map) != 0)
      throw std::runtime_error("cannot gather the matrix onto rank 0");
    self = std::make_unique<Epetra_MpiComm>(MPI_COMM_SELF);
    local_map = std::make_unique<Epetra_Map>(root ? n : 0, root ? n : 0, 0, *self);
    if (root)
    {
      std::vector<int> lengths(n);
      for (int i = 0; i < n; ++i)
        lengths[i] = serial_matrix->NumMyEntries(i);
      local_matrix =
          std::make_unique<Epetra_CrsMatrix>(Copy, *local_map, lengths.data(), true);
      copy_values();
      local_matrix->FillComplete();
      local_x = std::make_unique<Epetra_MultiVector>(*local_map, 1);
      local_b = std::make_unique<Epetra_MultiVector>(*local_map, 1);
      operator_matrix = local_matrix.get();
    }
  }
  if (!gathered || comm.MyPID() == 0)
  {
    problem = std::make_unique<Epetra_LinearProblem>();
    problem->SetOperator(const_cast<Epetra_CrsMatrix*>(operator_matrix));
    Amesos factory;
    solver.reset(factory.Create(name, *problem));
    if (!solver)
      throw std::runtime_error("Amesos has no solver " + name);
    Teuchos::ParameterList list;
    double cntl[5] = {pivot_threshold, 1.49e-8, 0.0, -1.0, 0.0};
    if (name == "Amesos_Mumps")
      list.sublist("mumps").set("CNTL", static_cast<double*>(cntl));
    solver->SetParameters(list);
    if (solver->SymbolicFactorization() != 0)
      throw std::runtime_error(name + ": the symbolic factorization failed");
  }
  ++analyses;
  symbolic_done = true;
  source = &A;
}

void DirectSolver::factorize(const dealii::TrilinosWrappers::SparseMatrix& matrix)
{
  const Epetra_CrsMatrix& A = matrix.trilinos_matrix();
  if (!symbolic_done || source != &A)
    set_up(A);
  else if (gathered)
  {
    // the same pattern: new values only
    serial_matrix->PutScalar(0.0);
    if (serial_matrix->Import(A, *importer, Add) != 0)
      throw std::runtime_error("cannot gather the matrix onto rank 0");
    if (local_matrix)
      copy_values();
  }
  int status = 0;
  if (solver)
    status = solver->NumericFactorization();
  const Epetra_Comm& comm = A.Comm();
  int worst = 0;
  comm.MinAll(&status, &worst, 1);
  if (worst != 0)
    throw std::runtime_error(name + ": the numeric factorization failed (status " +
                             std::to_string(worst) + ")");
}

void DirectSolver::solve(dealii::TrilinosWrappers::MPI::Vector& x,
                         const dealii::TrilinosWrappers::MPI::Vector& b)
{
  Epetra_MultiVector& X = x.trilinos_vector();
  const Epetra_MultiVector& B = b.trilinos_vector();
  int status = 0;
  if (!gathered)
  {
    problem->SetLHS(&X);
    problem->SetRHS(const_cast<Epetra_MultiVector*>(&B));
    status = solver->Solve();
  }
  else
  {
    Epetra_MultiVector serial_b(*serial_map, 1), serial_x(*serial_map, 1);
    serial_b.Import(B, *importer, Insert);
    if (solver)
    {
      // the rank-0 values, viewed over the local communicator
      for (int i = 0; i < serial_map->NumMyElements(); ++i)
        (*local_b)[0][i] = serial_b[0][i];
      problem->SetLHS(local_x.get());
      problem->SetRHS(local_b.get());
      status = solver->Solve();
      for (int i = 0; i < serial_map->NumMyElements(); ++i)
        serial_x[0][i] = (*local_x)[0][i];
    }
    X.Export(serial_x, *importer, Insert);
  }
  int worst = 0;
  B.Comm().MinAll(&status, &worst, 1);
  if (worst != 0)
    throw std::runtime_error(name + ": the solve failed (status " +
                             std::to_string(worst) + ")");
}
} // namespace cosserat::solver
