#pragma once
/**
 * @file
 * The finite-element solver of the 2D micropolar continuum: weak form of
 * eq. 5.2 (no inertia, body forces or couples) on an FESystem (u1, u2, omega)
 * over a p4est mesh, Newton-Raphson with the material point's consistent
 * tangent, Trilinos linear solvers, and Abaqus-like automatic step control.
 */

#include "material/material_point.h"
#include "problems/problem.h"
#include "solver/fe_parameters.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include "element/point_history.h"

#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace cosserat::solver
{
/// Everything the solver needs besides the mesh and the problem.
struct SolverSettings
{
  DiscretizationParameters discretization;
  NewtonParameters newton;
  LinearSolverParameters linear;
  StepControlParameters steps;
  OutputParameters output;
  /// One law per material id of the problem.
  std::vector<std::shared_ptr<const material::MaterialLaw>> laws;
  /// Initial void ratio per material id.
  std::vector<double> initial_void_ratio;
};

/// Statistics of one Newton solve.
struct NewtonOutcome
{
  bool converged = false;
  unsigned int iterations = 0;
  double force_residual = 0;  ///< relative, last iteration
  double moment_residual = 0; ///< relative, last iteration
  double material_factor = 1; ///< smallest suggested factor of failing points
  std::string reason;
  std::vector<double> force_history; ///< relative force residual per iteration
};

/// The solver. One object per run.
class CosseratSolver
{
public:
  CosseratSolver(MPI_Comm comm, const SolverSettings& settings,
                 problems::Problem& problem);
  ~CosseratSolver();

  /// Set up mesh, DoFs and history. Called by run(); public for tests.
  void setup();

  /// Run the whole loading programme; returns the process exit status
  /// (0 done, 3 stopped at the minimum increment). @p used_parameters is
  /// written into the output directory by rank 0.
  int run(const std::string& used_parameters_text);

  /// Solve one step from the committed state to load factor @p lambda.
  NewtonOutcome solve_step(double lambda_old, double lambda_new);
  /// Accept the last solved step / go back to the committed state.
  void commit();
  void revert();

  /// Global response of the committed state.
  problems::ResponseData response(double lambda, unsigned int step);

  /// Committed history of all locally owned quadrature points (for tests).
  std::vector<material::State> local_states() const;

  /// Newton statistics of all steps so far (for tests and benchmarks).
  const std::vector<NewtonOutcome>& step_log() const { return log; }

  /// Assemble the residual and the tangent at the current trial solution
  /// once and return the wall time (for benchmarks).
  double time_one_assembly();
  /// One linear solve with the current matrix; returns the wall time.
  double time_one_solve(unsigned int& iterations);

  dealii::types::global_dof_index n_dofs() const;
  unsigned int n_cells() const;

  /// Per locally owned cell: centre, material id, mean accumulated
  /// deviatoric strain and mean |omega| of the committed state.
  struct CellSummary
  {
    dealii::Point<2> center;
    unsigned int material_id;
    double deviatoric_strain;
    double abs_omega;
  };
  std::vector<CellSummary> cell_summaries() const;

  /// Values of the committed solution at the locally owned DoFs of one
  /// component on one boundary (for tests).
  std::vector<double> boundary_values(dealii::types::boundary_id id,
                                      unsigned int component) const;

private:
  struct AssemblyStatus
  {
    bool material_ok = true;
    double material_factor = 1.0;
    const char* reason = "";
  };

  void make_constraints(double lambda, bool inhomogeneous);
  AssemblyStatus assemble(bool with_matrix);
  unsigned int solve_linear(bool new_preconditioner);
  void residual_norms(double& force, double& moment) const;
  void write_fields(unsigned int step, double lambda);
  void build_preconditioner();

  MPI_Comm comm;
  SolverSettings settings;
  problems::Problem& problem;
  dealii::ConditionalOStream pcout;
  dealii::TimerOutput timer;

  dealii::parallel::distributed::Triangulation<2> triangulation;
  dealii::FESystem<2> fe;
  dealii::DoFHandler<2> dof_handler;
  dealii::IndexSet locally_owned, locally_relevant;
  dealii::AffineConstraints<double> constraints;
  std::vector<bool> is_force_dof;
  std::unordered_map<dealii::types::global_dof_index, unsigned char> relevant_component;
  std::map<std::pair<dealii::types::boundary_id, unsigned int>, dealii::IndexSet>
      owned_boundary_dofs; // by locally owned index offset: u1/u2 versus omega
  dealii::TrilinosWrappers::SparseMatrix matrix;
  dealii::TrilinosWrappers::MPI::Vector solution;  // trial, ghosted
  dealii::TrilinosWrappers::MPI::Vector committed; // ghosted
  dealii::TrilinosWrappers::MPI::Vector rhs, update, f_int;
  std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
  std::unique_ptr<Epetra_MultiVector> null_space;
  dealii::CellDataStorage<typename dealii::Triangulation<2>::cell_iterator,
                          element::PointHistory>
      history;
  std::vector<NewtonOutcome> log;
  std::vector<std::pair<double, std::string>> pvd_records;
  dealii::TrilinosWrappers::MPI::Vector previous_increment; // of the last converged step
  double previous_increment_lambda = 0; // its load increment (0: none yet)
  double last_lambda_old = 0, last_lambda_new = 0;
  double current_lambda = 0; // load factor of the boundary loads being assembled
  double initial_area = 0;
  double moment_scale_length = 1.0;
  bool is_setup = false;
};
} // namespace cosserat::solver
