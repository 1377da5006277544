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

#include "element/cell_kernel.h"
#include "element/point_history.h"
#include "material/material_point.h"
#include "postprocess/simulation_view.h"
#include "problems/initial_state.h"
#include "problems/problem.h"
#include "solver/bordered_newton.h"
#include "solver/fe_parameters.h"
#include "solver/linear_solver.h"
#include "solver/step_controller.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_lib.h>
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
  ParallelParameters parallel;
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

/// The solver. One object per run. It implements the postprocessors' view
/// of the simulation (postprocess/simulation_view.h).
class CosseratSolver : public postprocess::SimulationView
{
public:
  CosseratSolver(MPI_Comm comm, const SolverSettings& settings,
                 problems::Problem& problem);
  ~CosseratSolver() override;

  /// Set up mesh, DoFs and history; from the checkpoint in folder
  /// @p checkpoint if given (its programme archive is then
  /// checkpoint_programme_archive()).
  void setup(const std::string& checkpoint = "");

  /// Write a checkpoint of the committed state into the output directory's
  /// checkpoint/ folder (collective): the mesh, the solution, the history, the
  /// solver's scalars and the loading programme's @p programme_archive.
  void write_checkpoint(const std::string& used_parameters, unsigned int step,
                        const std::string& programme_archive);
  /// The programme archive of the checkpoint read by setup().
  const std::string& checkpoint_programme_archive() const { return programme_archive; }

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

  /// Global response of the committed state (collective).
  problems::ResponseData response(unsigned int step);
  /// Generalized load P = sum over prescribed DoFs of the internal force
  /// times d(prescribed value)/d(lambda), of the committed state.
  double generalized_load() const { return committed_load; }
  /// Load factor of the committed state.
  double committed_lambda() const { return lambda_committed; }
  /// Path measure of the last solved step.
  double last_path_measure() const { return last_path; }

  /// Cosine between the strain-increment field of the last solved step and
  /// the previous committed step, measured by the path gradient (negative:
  /// the step went back along the path).
  double path_alignment() const;

  /// Stress power T:dE of the last solved step over the points of its
  /// active zone, where the equivalent deviatoric strain increment is at
  /// least half its largest value [kPa*mm^2]. Positive when the zone that
  /// carries the step's deformation goes on loading (a band that keeps
  /// shearing, as on the loading branch past a snap-back); negative when it
  /// unloads, as on a branch of global elastic unloading, which the strain-
  /// based path measure cannot tell from the loading branch. Collective.
  double active_zone_power() const;

  /// Refine the cells whose refine flag is set (and those p4est adds for its
  /// 2:1 balance), transferring the committed solution, the last increment
  /// and the branch references by interpolation and the history by
  /// injection (every point of a child takes the state of the parent's
  /// nearest point); then set up DoFs and constraints with hanging nodes on
  /// the new mesh. Collective. The mesh is not in equilibrium afterwards:
  /// call restore_equilibrium().
  void refine_flagged_cells();
  /// Newton at the committed load factor on the current mesh, committed if it
  /// converges; the predictor of the next step stays that of the last
  /// converged step.
  NewtonOutcome restore_equilibrium(std::ostream& log);
  /// The triangulation, to flag cells for refinement.
  dealii::parallel::distributed::Triangulation<2>& mesh() { return triangulation_; }
  /// Refinements so far.
  unsigned int n_refinements() const { return refinements; }

  /// Set the statistics of the step just committed and compute its response
  /// (collective); the postprocessors read both through the view.
  void set_statistics(const postprocess::StepStatistics& statistics);

  dealii::types::global_dof_index n_dofs() const;
  unsigned int n_cells() const;
  const SolverSettings& solver_settings() const { return settings; }
  /// Counters of the run so far: assemblies with a tangent, linear solves
  /// (one factorization or one Krylov solve set), multigrid hierarchies and
  /// direct fall-backs.
  unsigned int n_assemblies() const { return assemblies; }
  unsigned int n_linear_solves() const { return linear_solves; }
  unsigned int n_hierarchies() const;
  unsigned int n_fallbacks() const;
  /// Wall times per phase (TimerOutput), on rank 0's standard output.
  void print_timer_summary() const;

  // The postprocessors' view (postprocess/simulation_view.h).
  MPI_Comm mpi_communicator() const override { return comm; }
  const problems::Problem& problem() const override { return problem_; }
  const std::string& output_directory() const override
  {
    return settings.output.directory;
  }
  bool plots_wanted() const override { return settings.output.plot; }
  const dealii::parallel::distributed::Triangulation<2>& triangulation() const override
  {
    return triangulation_;
  }
  const dealii::DoFHandler<2>& dof_handler() const override { return dof_handler_; }
  const dealii::Quadrature<2>& quadrature() const override { return quadrature_; }
  const dealii::TrilinosWrappers::MPI::Vector& solution() const override
  {
    return committed;
  }
  const dealii::TrilinosWrappers::MPI::Vector& last_increment() const override
  {
    return previous_increment;
  }
  std::vector<std::shared_ptr<const element::PointHistory>>
  point_history(const dealii::Triangulation<2>::cell_iterator& cell) const override
  {
    return history.get_data(cell);
  }
  unsigned int n_materials() const override { return settings.laws.size(); }
  const material::MaterialLaw& law(unsigned int material_id) const override
  {
    return *settings.laws.at(material_id);
  }
  bool bbar() const override { return settings.discretization.bbar; }
  const postprocess::StepStatistics& statistics() const override { return stats; }
  const problems::ResponseData& response() const override { return response_data; }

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

  /// Constraints with the prescribed values at @p lambda (total), their
  /// secant slope over [lambda, lambda + h] (direction), or zero.
  void make_constraints(dealii::AffineConstraints<double>& c, ConstraintValues values,
                        double lambda, double h = 1.0) const;
  /// DoFs, constraints, sparsity, matrix and vectors for the current mesh.
  void setup_system();
  /// The material of every active cell from Problem::material_id at its
  /// centre: after setup, a refinement and a repartition (a cell that moves
  /// to another rank arrives with its coarse cell's id).
  void assign_material_ids();
  /// The direction constraints and d(u_D)/d(lambda) for a step from the
  /// committed load factor over @p h.
  void set_load_direction(double h);
  /// Assemble in @p mode with deal.II's mesh_loop (solver/assembly.cc);
  /// the status summed over all ranks.
  material::StatusSummary assemble(element::CellMode mode);
  void residual_norms(double& force, double& moment) const;
  double load_of_forces() const;
  /// The rank-0 archive of a checkpoint: the solver's scalars.
  std::string checkpoint_archive(const std::string& used_parameters,
                                 unsigned int step) const;
  void read_checkpoint_archive(const std::string& folder);
  /// Restore the committed solution and history after triangulation.load().
  void deserialize_checkpoint();

  MPI_Comm comm;
  SolverSettings settings;
  problems::Problem& problem_;
  dealii::ConditionalOStream pcout;
  mutable dealii::TimerOutput timer;

  dealii::parallel::distributed::Triangulation<2> triangulation_;
  dealii::FESystem<2> fe;
  dealii::DoFHandler<2> dof_handler_;
  dealii::QGauss<2> quadrature_;
  dealii::IndexSet locally_owned, locally_relevant;
  /// Same lines and entries; zero or d/dlambda inhomogeneities.
  dealii::AffineConstraints<double> constraints, direction_constraints, value_constraints;
  std::vector<bool> is_force_dof;
  std::map<std::pair<dealii::types::boundary_id, unsigned int>, dealii::IndexSet>
      owned_boundary_dofs;
  std::unique_ptr<LinearSolver> linear_solver;
  dealii::TrilinosWrappers::SparseMatrix matrix;
  dealii::TrilinosWrappers::MPI::Vector solution_; // trial, ghosted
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
  dealii::TrilinosWrappers::MPI::Vector previous_increment; // of the last converged step
  double previous_dlambda = 0, previous_path = 0, last_path = 0;
  bool have_previous = false;
  double lambda_committed = 0, lambda_trial = 0, lambda_base = 0, direction_dlambda = 0;
  double committed_load = 0;
  double load_step = 1.0; ///< lambda interval of the load direction's secant
  double initial_area = 0;
  double moment_scale_length = 1.0;
  unsigned int assemblies = 0, linear_solves = 0, refinements = 0;
  /// Number of the last committed step (the UMAT's KINC is this plus one).
  unsigned int current_step_ = 0;
  double assembled_path = 0; ///< path measure of the last assembly
  std::string programme_archive;
  postprocess::StepStatistics stats;
  problems::ResponseData response_data;
};
} // namespace cosserat::solver
