#include "solver/fe_parameters.h"

#include "common/input_error.h"

#include <deal.II/base/patterns.h>

#include <Amesos.h>

namespace cosserat::solver
{
using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

void DiscretizationParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Discretization");
  prm.declare_entry("Displacement degree", "1", Patterns::Integer(1, 4),
                    "Polynomial degree of the FE_Q elements of u1, u2 [-].");
  prm.declare_entry(
      "Rotation degree", "1", Patterns::Integer(1, 4),
      "Polynomial degree of the FE_Q element of the Cosserat rotation [-].");
  prm.declare_entry("B-bar", "true", Patterns::Bool(),
                    "Selective reduced integration of the volumetric strain, eq. 5.6.");
  prm.leave_subsection();
}

void DiscretizationParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Discretization");
  displacement_degree = prm.get_integer("Displacement degree");
  rotation_degree = prm.get_integer("Rotation degree");
  bbar = prm.get_bool("B-bar");
  prm.leave_subsection();
}

void NewtonParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Newton");
  prm.declare_entry("Maximum iterations", "15", Patterns::Integer(1, 100),
                    "Newton iterations before the increment is cut [-].");
  prm.declare_entry("Force tolerance", "1e-6", Patterns::Double(),
                    "Force residual relative to the norm of the internal forces "
                    "(reactions included) [-], in (0, 1).");
  prm.declare_entry("Moment tolerance", "1e-6", Patterns::Double(),
                    "Moment residual relative to the internal moments plus l times the "
                    "force scale [-], in (0, 1).");
  prm.declare_entry("Correction tolerance", "1e-4", Patterns::Double(),
                    "Size of the last correction relative to the step's displacement "
                    "increment [-], in (0, 1).");
  prm.declare_entry("Path tolerance", "1e-6", Patterns::Double(),
                    "Residual of the path-following constraint relative to the path "
                    "increment [-], in (0, 1).");
  prm.declare_entry(
      "Line search halvings", "4", Patterns::Integer(0, 20),
      "Halvings of a Newton correction (every one, the first included) while the "
      "residual grows, before the step is cut [-].");
  prm.declare_entry(
      "Minimum contraction", "0", Patterns::Double(0, 1),
      "Cut the step when the residual (force + moment + constraint), still above 100 "
      "times the force tolerance, has not fallen "
      "below this fraction of its value three iterations before: Newton has stopped "
      "contracting [-], in [0, 1) (0: only the iteration limit cuts).");
  prm.declare_entry(
      "Freeze material substeps", "true", Patterns::Bool(),
      "Keep each quadrature point's Runge-Kutta substep count fixed within a load "
      "step (it only grows when the increment outgrows it), so that the update is "
      "a smooth function of the increment and Newton converges quadratically at "
      "any material tolerance.");
  prm.leave_subsection();
}

void NewtonParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Newton");
  max_iterations = prm.get_integer("Maximum iterations");
  force_tolerance = prm.get_double("Force tolerance");
  moment_tolerance = prm.get_double("Moment tolerance");
  correction_tolerance = prm.get_double("Correction tolerance");
  path_tolerance = prm.get_double("Path tolerance");
  line_search_halvings = prm.get_integer("Line search halvings");
  freeze_substeps = prm.get_bool("Freeze material substeps");
  minimum_contraction = prm.get_double("Minimum contraction");
  prm.leave_subsection();
  if (!(minimum_contraction >= 0 && minimum_contraction < 1))
    throw_bad_entry("Newton/Minimum contraction", std::to_string(minimum_contraction),
                    "in [0, 1)");
  for (auto [name, v] : {std::pair{"Force tolerance", force_tolerance},
                         {"Moment tolerance", moment_tolerance},
                         {"Correction tolerance", correction_tolerance},
                         {"Path tolerance", path_tolerance}})
    if (!(v > 0 && v < 1))
      throw_bad_entry(std::string("Newton/") + name, std::to_string(v), "in (0, 1)");
}

void LinearSolverParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Linear solver");
  prm.declare_entry(
      "Type", "direct", Patterns::Selection("direct|amg"),
      "direct: a sparse direct solver through Trilinos Amesos; amg: GMRES "
      "preconditioned by Trilinos ML algebraic multigrid with the rigid-body "
      "modes (two translations, rigid rotation) as near-null space.");
  // only the solvers this Trilinos was built with
  std::string available;
  Amesos factory;
  for (const char* name :
       {"Amesos_Mumps", "Amesos_Klu", "Amesos_Superludist", "Amesos_Umfpack"})
    if (factory.Query(name))
      available += (available.empty() ? "" : "|") + std::string(name);
  const std::string default_solver =
      factory.Query("Amesos_Mumps") ? "Amesos_Mumps" : "Amesos_Klu";
  prm.declare_entry("Direct solver", default_solver, Patterns::Selection(available),
                    "Amesos solver used by Type = direct; the list holds the solvers "
                    "of this Trilinos build. On several ranks the matrix is gathered "
                    "onto rank 0 and factorized there, so that every run gives the "
                    "same bits.");
  prm.declare_entry("Pivot threshold", "0.01", Patterns::Double(0, 1),
                    "Relative threshold of MUMPS's numerical pivoting, CNTL(1) [-], in "
                    "[0, 1] (0: no pivoting).");
  prm.declare_entry("Reuse analysis", "true", Patterns::Bool(),
                    "Keep the direct solver's ordering and symbolic factorization while "
                    "the mesh is the same (false: a new analysis at every solve).");
  prm.declare_entry("Relative tolerance", "1e-8", Patterns::Double(),
                    "GMRES tolerance relative to the right-hand side [-], in (0, 1).");
  prm.declare_entry("Maximum iterations", "1000", Patterns::Integer(1),
                    "GMRES iterations [-].");
  prm.declare_entry(
      "Reuse preconditioner", "true", Patterns::Bool(),
      "Keep the multigrid hierarchy of a load step's first Newton iteration for "
      "the later ones; rebuilt when GMRES then fails or needs more than Rebuild "
      "factor times the iterations it needed with a fresh hierarchy.");
  prm.declare_entry("Aggregation threshold", "0.02", Patterns::Double(0, 1),
                    "ML smoothed-aggregation drop threshold [-], in [0, 1].");
  prm.declare_entry(
      "Rebuild factor", "2", Patterns::Double(1),
      "A reused hierarchy is rebuilt for the next solve when GMRES needs more than "
      "this factor times the iterations (at least 10) of the last fresh one [-], >= 1.");
  prm.declare_entry(
      "Direct fall-back", "true", Patterns::Bool(),
      "When GMRES fails even with a fresh hierarchy, solve with the Direct solver "
      "before cutting the step.");
  prm.leave_subsection();
}

void LinearSolverParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Linear solver");
  type = prm.get("Type");
  direct_solver = prm.get("Direct solver");
  pivot_threshold = prm.get_double("Pivot threshold");
  reuse_analysis = prm.get_bool("Reuse analysis");
  relative_tolerance = prm.get_double("Relative tolerance");
  max_iterations = prm.get_integer("Maximum iterations");
  reuse_preconditioner = prm.get_bool("Reuse preconditioner");
  aggregation_threshold = prm.get_double("Aggregation threshold");
  rebuild_factor = prm.get_double("Rebuild factor");
  direct_fallback = prm.get_bool("Direct fall-back");
  prm.leave_subsection();
  if (!(relative_tolerance > 0 && relative_tolerance < 1))
    throw_bad_entry("Linear solver/Relative tolerance",
                    std::to_string(relative_tolerance), "in (0, 1)");
}

void StepControlParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Step control");
  prm.declare_entry(
      "Initial increment", "0.01", Patterns::Double(),
      "First load increment as a fraction of the whole loading [-], in (0, 1].");
  prm.declare_entry("Minimum increment", "1e-5", Patterns::Double(),
                    "Smallest increment; reaching it stops the run [-], > 0.");
  prm.declare_entry("Maximum increment", "0.02", Patterns::Double(),
                    "Largest increment [-], in [Initial increment, 1].");
  prm.declare_entry(
      "Cutback factor", "0.25", Patterns::Double(),
      "Factor applied to the increment after a failed step [-], in (0, 1).");
  prm.declare_entry("Growth factor", "1.5", Patterns::Double(),
                    "Factor applied to the increment after a quick step [-], >= 1.");
  prm.declare_entry(
      "Iterations for growth", "4", Patterns::Integer(1),
      "A step that converges in at most this many Newton iterations grows the "
      "next increment [-].");
  prm.declare_entry("Maximum cutbacks", "5", Patterns::Integer(0),
                    "Cutbacks in a row before the run stops [-].");
  prm.declare_entry("Maximum steps", "0", Patterns::Integer(0),
                    "Stop after this many converged steps (0: no limit) [-].");
  prm.declare_entry(
      "Stop at residual state", "true", Patterns::Bool(),
      "After the peak, stop when the generalized load P conjugate to the load "
      "factor (for the biaxial test: the top force times the target displacement) "
      "has |dP/dlambda| <= Residual stiffness ratio times its initial value over "
      "every step of the last Residual interval of increasing lambda.");
  prm.declare_entry("Residual stiffness ratio", "0.1", Patterns::Double(0, 1),
                    "See Stop at residual state [-], in [0, 1]. P includes the "
                    "growth of the loaded area (for the biaxial test the widening "
                    "specimen), so a flat stress ratio still has a small slope of P.");
  prm.declare_entry(
      "Residual interval", "0.1", Patterns::Double(0, 1),
      "Interval of the load factor (a fraction of the whole loading; for the "
      "biaxial test, of the target axial strain) over which the residual state "
      "must hold [-], in (0, 1].");
  prm.leave_subsection();
}

void StepControlParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Step control");
  initial_increment = prm.get_double("Initial increment");
  minimum_increment = prm.get_double("Minimum increment");
  maximum_increment = prm.get_double("Maximum increment");
  cutback_factor = prm.get_double("Cutback factor");
  growth_factor = prm.get_double("Growth factor");
  growth_iterations = prm.get_integer("Iterations for growth");
  max_cutbacks = prm.get_integer("Maximum cutbacks");
  max_steps = prm.get_integer("Maximum steps");
  stop_at_residual_state = prm.get_bool("Stop at residual state");
  residual_stiffness_ratio = prm.get_double("Residual stiffness ratio");
  residual_interval = prm.get_double("Residual interval");
  prm.leave_subsection();
  if (!(residual_interval > 0))
    throw_bad_entry("Step control/Residual interval", std::to_string(residual_interval),
                    "in (0, 1]");
  const std::string s = "Step control/";
  if (!(initial_increment > 0 && initial_increment <= 1))
    throw_bad_entry(s + "Initial increment", std::to_string(initial_increment),
                    "in (0, 1]");
  if (!(minimum_increment > 0 && minimum_increment <= initial_increment))
    throw_bad_entry(s + "Minimum increment", std::to_string(minimum_increment),
                    "in (0, Initial increment]");
  if (!(maximum_increment >= initial_increment && maximum_increment <= 1))
    throw_bad_entry(s + "Maximum increment", std::to_string(maximum_increment),
                    "in [Initial increment, 1]");
  if (!(cutback_factor > 0 && cutback_factor < 1))
    throw_bad_entry(s + "Cutback factor", std::to_string(cutback_factor), "in (0, 1)");
  if (!(growth_factor >= 1 && growth_factor < 100))
    throw_bad_entry(s + "Growth factor", std::to_string(growth_factor), "in [1, 100)");
}

void PathFollowingParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Path following");
  prm.declare_entry(
      "Control", "displacement", Patterns::Selection("displacement|arc length"),
      "displacement: the load factor of every step is prescribed (fails at a "
      "snap-back); arc length: after the switch the load factor is an unknown and "
      "each step prescribes the increment of the path measure, the volume integral "
      "of the equivalent deviatoric strain increment (an indirect, strain-based "
      "arc length), which grows through snap-backs. See docs/theory.md.");
  prm.declare_entry(
      "Start", "at softening", Patterns::Selection("at softening|from the start"),
      "When arc-length control takes over: at softening (the first step whose "
      "slope dP/dlambda is at most Switch stiffness ratio times the initial one) "
      "or from the start (from the second step; the first is always "
      "displacement-controlled).");
  prm.declare_entry("Switch stiffness ratio", "0", Patterns::Double(-1, 1),
                    "See Start [-], in [-1, 1]; 0 switches at the peak.");
  prm.declare_entry(
      "Minimum path factor", "1e-4", Patterns::Double(0, 1),
      "Smallest path increment, as a fraction of the first one; reaching it stops "
      "the run [-], in (0, 1).");
  prm.declare_entry("Maximum path factor", "4", Patterns::Double(1),
                    "Largest path increment, as a multiple of the first one [-], >= 1.");
  prm.leave_subsection();
}

void PathFollowingParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Path following");
  control = prm.get("Control");
  from_start = prm.get("Start") == "from the start";
  switch_stiffness_ratio = prm.get_double("Switch stiffness ratio");
  minimum_path_factor = prm.get_double("Minimum path factor");
  maximum_path_factor = prm.get_double("Maximum path factor");
  prm.leave_subsection();
  if (!(minimum_path_factor > 0))
    throw_bad_entry("Path following/Minimum path factor",
                    std::to_string(minimum_path_factor), "in (0, 1)");
}

void ParallelParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Parallel");
  prm.declare_entry(
      "Threads per rank", "1", Patterns::Integer(1, 256),
      "Threads of each MPI rank in the assembly (deal.II's mesh_loop) [-], >= 1. "
      "With mpirun -np N on a node of C cores, N x this should not exceed C. The "
      "results do not depend on it.");
  prm.leave_subsection();
}

void ParallelParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Parallel");
  threads_per_rank = prm.get_integer("Threads per rank");
  prm.leave_subsection();
}

void OutputParameters::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Output");
  prm.declare_entry("Directory", "results/biaxial", Patterns::Anything(),
                    "Directory for fields (solution.pvd), response.csv/png, steps.csv, "
                    "summary.txt, run_info.txt, used_parameters.prm and checkpoint/. "
                    "{Subsection/Entry} is replaced by that entry's value, e.g. "
                    "results/biaxial_l{Material normal/Internal length}.");
  prm.declare_entry("Every", "", Patterns::Anything(),
                    "Moved: the fields are written every 'Postprocess/fields/Every' "
                    "steps and the profiles every 'Postprocess/profile/Every' steps.");
  prm.declare_entry("Plot", "true", Patterns::Bool(), "Make response.png with gnuplot.");
  prm.declare_entry(
      "Overwrite", "false", Patterns::Bool(),
      "Replace the results of an earlier run in Directory (it must hold that run's "
      "run_info.txt; everything in it is removed first). Without it a non-empty "
      "Directory is refused. Same as --overwrite.");
  prm.declare_entry("Checkpoint every steps", "0", Patterns::Integer(0),
                    "Write a checkpoint (Directory/checkpoint/) every this many "
                    "converged steps, for --restart (0: not by steps) [-].");
  prm.declare_entry("Checkpoint every minutes", "30", Patterns::Double(0),
                    "Write a checkpoint when this much wall time has passed since the "
                    "last one (0: not by time) [min]. A run stopped by SIGINT or "
                    "SIGTERM always writes one.");
  prm.leave_subsection();
}

void OutputParameters::parse_parameters(ParameterHandler& prm)
{
  prm.enter_subsection("Output");
  directory = prm.get("Directory");
  const std::string every = prm.get("Every");
  plot = prm.get_bool("Plot");
  overwrite = prm.get_bool("Overwrite");
  checkpoint_every_steps = prm.get_integer("Checkpoint every steps");
  checkpoint_every_minutes = prm.get_double("Checkpoint every minutes");
  prm.leave_subsection();
  if (!every.empty())
    throw InputError("the entry 'Output/Every' (= " + every +
                     ") has moved: set 'Every' in 'subsection Postprocess', "
                     "'subsection fields' (and in 'subsection profile' for profiles)");
  if (directory.find_first_not_of(" \t") == std::string::npos)
    throw_bad_entry("Output/Directory", "''", "a non-empty path");
}
} // namespace cosserat::solver
