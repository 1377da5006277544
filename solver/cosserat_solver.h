#pragma once
/**
 * @file
 * The finite-element solver of the 2D micropolar continuum: weak form of
 * eq. 5.2 (no inertia, body forces or couples) on an FESystem (u1, u2, omega)
 * over a p4est mesh, Newton-Raphson with the material point's consistent
 * tangent on a bordered system in which the load factor is an unknown
 * (displacement control or path following, solver/bordered_newton.h),
 * Trilinos linear solvers (solver/linear_solver.h) and automatic step
 * control (solver/step_controller.h).
 *
 * Prescribed values (Dirichlet and periodic offsets) and pressures are any
 * functions of the load factor lambda. Their secant slope over the step is
 * the second right-hand side of the bordered system, and every iterate is
 * put back on the prescribed values at its own lambda, so loading and
 * unloading programmes work as well as monotone ones.
 */

#include "element/point_history.h"
#include "material/material_point.h"
#include "problems/initial_state.h"
#include "problems/problem.h"
#include "solver/bordered_newton.h"
#include "solver/fe_parameters.h"
#include "solver/linear_solver.h"
#include "solver/step_controller.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::element
{
struct UelSettings; // element/abaqus_uel.h
}

namespace cosserat::solver
{
/// Everything the solver needs besides the mesh and the problem.
struct SolverSettings
{
  DiscretizationParameters discretization;
  NewtonParameters newton;
  LinearSolverParameters linear;
  StepControlParameters steps;
  PathFollowingParameters path;
  OutputParameters output;
  /// One law per material id of the problem.
  std::vector<std::shared_ptr<const material::MaterialLaw>> laws;
  /// The initial state: the problem's stress, the void ratio of the
  /// initial-state source or of the material sections (problems/initial_state.h).
  problems::InitialState initial_state;
  /// An Abaqus user element on every cell in place of the cell kernel
  /// (element/abaqus_uel.h); null: the project's element.
  std::shared_ptr<const element::UelSettings> uel;
};

/// The settings of the step controller from the parameter subsections.
StepControllerSettings step_controller_settings(const SolverSettings& s);
/// The settings of the Newton loop from the parameter subsection.
NewtonSettings newton_settings(const NewtonParameters& p);

/// How run() starts and reports.
struct RunOptions
{
  /// Text written to used_parameters.prm (a new run) and into checkpoints.
  std::string used_parameters;
  /// Checkpoint folder to continue from; empty for a new run.
  std::string checkpoint;
  /// Only the progress lines and the summary on standard output.
  bool quiet = false;
  /// The command that continues the run, for the message after an interrupt
  /// (e.g. "mpirun -np 2 cosserat biaxial.prm --restart results/biaxial").
  std::string restart_command;
};

/// What a checkpoint says about itself, readable without a solver.
struct CheckpointInfo
{
  std::string folder;     ///< the folder read (see read_checkpoint_info)
  std::string parameters; ///< the used parameters of the run
  unsigned int step = 0;
  unsigned int n_ranks = 0;
  double lambda = 0;
};

/// The folders of the checkpoints inside a run directory.
namespace checkpoint_folders
{
inline constexpr const char* current = "checkpoint";
inline constexpr const char* next = "checkpoint.new";          ///< being written
inline constexpr const char* previous = "checkpoint.previous"; ///< the one before
} // namespace checkpoint_folders

/// Find, verify and read the checkpoint of the run in @p run_directory: its
/// checkpoint/ folder (or, when a kill hit the swap, the complete
/// checkpoint.new/ or checkpoint.previous/), or with @p previous the earlier
/// one in checkpoint.previous/. Every file is checked against the manifest
/// (sizes, checksums, format) before anything is read. Throws InputError
/// naming the file if there is none or it is damaged.
CheckpointInfo read_checkpoint_info(const std::string& run_directory,
                                    bool previous = false);

/// The solver. One object per run.
class CosseratSolver
{
public:
  CosseratSolver(MPI_Comm comm, const SolverSettings& settings,
                 problems::Problem& problem);
  ~CosseratSolver();

  /// Set up mesh, DoFs and history; from the checkpoint in folder
  /// @p checkpoint if given. Called by run(); public for tests.
  void setup(const std::string& checkpoint = "");

  /// Run the whole loading programme (or its rest, from a checkpoint) into
  /// the output directory, which the caller has prepared. Returns the
  /// process exit status: 0 done, 3 stopped without convergence, 128 + the
  /// signal after SIGINT/SIGTERM.
  int run(const RunOptions& options);

  /// Write a checkpoint of the committed state into the output directory's
  /// checkpoint/ folder (collective). Public for tests.
  void write_checkpoint();

  /// Solve one step from the committed state to @p target, starting from the
  /// extrapolated predictor.
  NewtonOutcome solve_step(const StepTarget& target);
  /// The same, with Newton's log on @p log.
  NewtonOutcome solve_step(const StepTarget& target, std::ostream& log);
  /// Load-controlled step from the committed load factor to @p lambda_new.
  NewtonOutcome solve_step(double lambda_old, double lambda_new);
  /// Accept the last solved step / go back to the committed state.
  void commit();
  void revert();

  /// Global response of the committed state.
  problems::ResponseData response(unsigned int step);
  /// Generalized load P = sum over prescribed DoFs of the internal force
  /// times d(prescribed value)/d(lambda), of the committed state.
  double generalized_load() const { return committed_load; }
  /// Load factor of the committed state.
  double committed_lambda() const { return lambda_committed; }

  /// Cosine between the strain-increment field of the last solved step and
  /// the previous committed step, measured by the path gradient (negative:
  /// the step went back along the path).
  double path_alignment() const;

  /// Committed history of all locally owned quadrature points (for tests).
  std::vector<material::State> local_states() const;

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

  /// Nodal (coordinate, u1, u2, omega) of the committed solution at the
  /// vertices on boundary @p id, ordered by the coordinate (0: x, 1: y), on
  /// every rank.
  std::vector<std::array<double, 4>> profile(dealii::types::boundary_id id,
                                             unsigned int coordinate) const;

  /// Values of the committed solution at the locally owned DoFs of one
  /// component on one boundary (for tests).
  std::vector<double> boundary_values(dealii::types::boundary_id id,
                                      unsigned int component) const;

  // The System interface of solve_bordered() (solver/bordered_newton.h).
  Evaluation evaluate();
  double lambda() const { return lambda_trial; }
  LinearSolveResult solve(bool need_b);
  void fix_plane(double path);
  double plane_measure() const;
  double gradient_dot_a() const;
  double gradient_dot_b() const;
  void start_correction(double dlambda);
  void set_step_length(double alpha);
  double relative_correction(double alpha) const;

private:
  enum class ConstraintValues
  {
    homogeneous, ///< zero inhomogeneities: the Newton correction a
    direction,   ///< d(prescribed values)/d(lambda): the correction b
    total        ///< the prescribed values at a load factor
  };
  enum class AssemblyMode
  {
    newton,          ///< residual, tangent, load direction, path gradient
    residual,        ///< residual only
    committed_forces ///< internal forces of the committed stresses, no integration
  };
  struct AssemblyStatus
  {
    bool material_ok = true;
    double step_factor = 1.0;      ///< smallest factor a material point asked for
    std::string reason;            ///< where and why a material point failed
    unsigned int n_unreliable = 0; ///< material points with an unchecked accuracy
    double path = 0; ///< integral of the equivalent deviatoric strain increment
  };

  /// Constraints with the prescribed values at @p lambda (total), their
  /// secant slope over [lambda, lambda + h] (direction), or zero.
  void make_constraints(dealii::AffineConstraints<double>& c, ConstraintValues values,
                        double lambda, double h = 1.0) const;
  /// The direction constraints and d(u_D)/d(lambda) for a step from the
  /// committed load factor over @p h.
  void set_load_direction(double h);
  AssemblyStatus assemble(AssemblyMode mode);
  void residual_norms(double& force, double& moment) const;
  double load_of_forces() const;
  void write_fields(unsigned int step, double lambda);
  /// profile_NNNNN.csv and profile.csv when the problem asks for a profile.
  void write_profile(unsigned int step);
  void set_trial(const dealii::TrilinosWrappers::MPI::Vector& owned_values);

  /// State of the loading programme outside the mechanics, kept in
  /// checkpoints so a restart continues the files where they were.
  struct Progress
  {
    unsigned int step = 0;
    double path_total = 0;
    std::string response_text, steps_text; ///< the CSV files' whole texts
    bool fields_current = true;
    double wall_time_before = 0; ///< of earlier run segments [s]
    unsigned int restarts = 0;
    double peak_load = -1e300;
    std::vector<double> peak_row, last_row; ///< response rows at the peak, last
  };
  /// The rank-0 archive of a checkpoint: scalars, controller, progress.
  std::string checkpoint_archive() const;
  void read_checkpoint_archive(const std::string& folder);
  /// Restore the committed solution and history after triangulation.load().
  void deserialize_checkpoint();
  void write_csv_files() const;

  MPI_Comm comm;
  SolverSettings settings;
  problems::Problem& problem;
  dealii::ConditionalOStream pcout;
  dealii::TimerOutput timer;

  dealii::parallel::distributed::Triangulation<2> triangulation;
  dealii::FESystem<2> fe;
  dealii::DoFHandler<2> dof_handler;
  dealii::IndexSet locally_owned, locally_relevant;
  /// Same lines and entries; zero or d/dlambda inhomogeneities.
  dealii::AffineConstraints<double> constraints, direction_constraints, value_constraints;
  std::vector<bool> is_force_dof;
  std::map<std::pair<dealii::types::boundary_id, unsigned int>, dealii::IndexSet>
      owned_boundary_dofs;
  std::unique_ptr<LinearSolver> linear_solver;
  dealii::TrilinosWrappers::SparseMatrix matrix;
  dealii::TrilinosWrappers::MPI::Vector solution;  // trial, ghosted
  dealii::TrilinosWrappers::MPI::Vector committed; // ghosted
  dealii::TrilinosWrappers::MPI::Vector rhs, load_direction, path_gradient, f_int;
  dealii::TrilinosWrappers::MPI::Vector correction_a, correction_b;
  dealii::TrilinosWrappers::MPI::Vector base, direction; // owned, of the line search
  dealii::TrilinosWrappers::MPI::Vector plane_normal, plane_origin; // owned, path plane
  double plane_value = 0;
  dealii::TrilinosWrappers::MPI::Vector prescribed_direction; // owned: d u_D / d lambda
  dealii::CellDataStorage<typename dealii::Triangulation<2>::cell_iterator,
                          element::PointHistory>
      history;
  std::vector<std::pair<double, std::string>> pvd_records;
  dealii::TrilinosWrappers::MPI::Vector previous_increment; // of the last converged step
  double previous_dlambda = 0, previous_path = 0, last_path = 0;
  bool have_previous = false;
  double lambda_committed = 0, lambda_trial = 0, lambda_base = 0, direction_dlambda = 0;
  double committed_load = 0;
  double load_step = 1.0; ///< lambda interval of the load direction's secant
  double initial_area = 0;
  double moment_scale_length = 1.0;
  bool is_setup = false;
  Progress progress;
  std::unique_ptr<StepController> control;
  std::string used_parameters_text;
};
} // namespace cosserat::solver
