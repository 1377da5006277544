#include "solver/linear_solver.h"

#include "common/parameter_file.h"
#include "solver/direct_solver.h"

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/lac/trilinos_solver.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <map>

namespace cosserat::solver
{
using namespace dealii;

LinearSolver::LinearSolver(const LinearSolverParameters& parameters,
                           const DoFHandler<2>& dof_handler, TimerOutput& timer)
    : p(parameters), dof_handler(dof_handler), timer(timer)
{
}

LinearSolver::~LinearSolver() = default;

void LinearSolver::build_hierarchy(const TrilinosWrappers::SparseMatrix& matrix)
{
  TimerOutput::Scope t(timer, "multigrid setup");
  TrilinosWrappers::PreconditionAMG::AdditionalData data;
  data.elliptic = true;
  data.higher_order_elements = dof_handler.get_fe().degree > 1;
  data.smoother_sweeps = 2;
  data.aggregation_threshold = p.aggregation_threshold;
  DoFTools::extract_constant_modes(dof_handler, ComponentMask(3, true),
                                   data.constant_modes);
  Teuchos::ParameterList list;
  std::unique_ptr<Epetra_MultiVector> modes;
  data.set_parameters(list, modes, matrix);

  // near-null space: u1 and u2 translations and the rigid rotation
  // u = (-y, x), omega = 1, built from the support points
  const IndexSet& owned = dof_handler.locally_owned_dofs();
  null_space = std::make_unique<Epetra_MultiVector>(matrix.trilinos_matrix().RowMap(), 3);
  std::map<types::global_dof_index, Point<2>> support;
  DoFTools::map_dofs_to_support_points(MappingQ1<2>(), dof_handler, support);
  const std::vector<IndexSet> by_component =
      DoFTools::locally_owned_dofs_per_component(dof_handler);
  for (unsigned int c = 0; c < 3; ++c)
    for (const auto i : by_component[c])
    {
      const unsigned int local = owned.index_within_set(i);
      const Point<2>& x = support.at(i);
      (*null_space)[0][local] = c == 0 ? 1.0 : 0.0;
      (*null_space)[1][local] = c == 1 ? 1.0 : 0.0;
      (*null_space)[2][local] = c == 0 ? -x[1] : (c == 1 ? x[0] : 1.0);
    }
  list.set("null space: type", "pre-computed");
  list.set("null space: dimension", 3);
  list.set("null space: vectors", null_space->Values());
  list.set("null space: add default vectors", false);
  list.set("PDE equations", 3);
  list.set("smoother: type", "symmetric Gauss-Seidel");
  amg = std::make_unique<TrilinosWrappers::PreconditionAMG>();
  amg->initialize(matrix, list);
  ++hierarchies;
}

LinearSolveResult
LinearSolver::solve_direct(const TrilinosWrappers::SparseMatrix& matrix,
                           const std::vector<TrilinosWrappers::MPI::Vector*>& x,
                           const std::vector<const TrilinosWrappers::MPI::Vector*>& b)
{
  TimerOutput::Scope t(timer, "direct solve");
  LinearSolveResult r;
  try
  {
    if (!direct)
      direct = std::make_unique<DirectSolver>(p.direct_solver, p.pivot_threshold);
    if (!p.reuse_analysis)
      direct->pattern_changed();
    direct->factorize(matrix);
    for (std::size_t i = 0; i < x.size(); ++i)
    {
      *x[i] = 0;
      direct->solve(*x[i], *b[i]);
    }
  }
  catch (const std::bad_alloc&)
  {
    throw; // the run stops (exit 3): a smaller step needs the same memory
  }
  catch (const std::exception& e)
  {
    r.ok = false;
    r.error = p.direct_solver + ": " + deal_ii_message(e);
  }
  return r;
}

bool LinearSolver::gmres(const TrilinosWrappers::SparseMatrix& matrix,
                         const std::vector<TrilinosWrappers::MPI::Vector*>& x,
                         const std::vector<const TrilinosWrappers::MPI::Vector*>& b,
                         unsigned int& iterations, unsigned int& worst)
{
  TimerOutput::Scope t(timer, "GMRES");
  worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
  {
    SolverControl control(p.max_iterations, p.relative_tolerance * b[i]->l2_norm());
    TrilinosWrappers::SolverGMRES solver(
        control, TrilinosWrappers::SolverGMRES::AdditionalData(false, 100));
    *x[i] = 0;
    try
    {
      solver.solve(matrix, *x[i], *b[i], *amg);
    }
    catch (const SolverControl::NoConvergence&)
    {
      iterations += control.last_step();
      return false;
    }
    iterations += control.last_step();
    worst = std::max(worst, control.last_step());
  }
  return true;
}

LinearSolveResult
LinearSolver::solve(const TrilinosWrappers::SparseMatrix& matrix,
                    const std::vector<TrilinosWrappers::MPI::Vector*>& x,
                    const std::vector<const TrilinosWrappers::MPI::Vector*>& b)
{
  if (p.type == "direct")
    return solve_direct(matrix, x, b);

  LinearSolveResult r;
  const bool rebuild_now = fresh_hierarchy_wanted || !amg || !p.reuse_preconditioner;
  if (rebuild_now)
  {
    build_hierarchy(matrix);
    r.note = "hierarchy built";
  }
  fresh_hierarchy_wanted = false;
  unsigned int worst = 0;
  bool ok = gmres(matrix, x, b, r.iterations, worst);
  if (ok && rebuild_now)
    iterations_after_rebuild = worst;
  if (!ok && !rebuild_now)
  {
    // a reused hierarchy may have gone stale
    build_hierarchy(matrix);
    r.note = "hierarchy rebuilt after GMRES failed";
    ok = gmres(matrix, x, b, r.iterations, worst);
    if (ok)
      iterations_after_rebuild = worst;
  }
  else if (ok && !rebuild_now &&
           worst > p.rebuild_factor * std::max(iterations_after_rebuild, 10u))
    fresh_hierarchy_wanted = true; // this solve was slow: fresh hierarchy next time
  if (ok)
    return r;
  if (!p.direct_fallback)
  {
    r.ok = false;
    r.error = "GMRES did not converge in " + std::to_string(p.max_iterations) +
              " iterations (Linear solver/Maximum iterations)";
    return r;
  }
  ++fallbacks;
  LinearSolveResult d = solve_direct(matrix, x, b);
  d.iterations = r.iterations;
  d.note = "GMRES failed, " + p.direct_solver + " fall-back";
  fresh_hierarchy_wanted = true;
  return d;
}
} // namespace cosserat::solver
