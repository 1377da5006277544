// Refinement of flagged cells with the transfer of the solution vectors and
// of the quadrature-point history, and the equilibrium at the same load
// afterwards (solver/adaptive_refinement.h decides which cells).
#include "solver/cosserat_solver.h"

#include <deal.II/distributed/cell_data_transfer.h>
#include <deal.II/distributed/cell_data_transfer.templates.h>
#include <deal.II/distributed/solution_transfer.h>
#include <deal.II/fe/fe_values.h>

namespace cosserat::solver
{
using namespace dealii;

namespace
{
using CellStates = std::vector<std::vector<double>>;

/// The states of a cell's points from its packed values (material::serialize).
std::vector<material::State> unpack_cell(const std::vector<double>& v, unsigned int n_q)
{
  std::vector<material::State> states(n_q);
  std::size_t k = 0;
  for (auto& s : states)
    AssertThrow(material::deserialize(v, k, s),
                dealii::ExcMessage("the refined history does not fit the mesh"));
  AssertThrow(k == v.size(),
              dealii::ExcMessage("the refined history does not fit the mesh"));
  return states;
}
} // namespace

void CosseratSolver::refine_flagged_cells()
{
  TimerOutput::Scope t(timer, "refinement");
  // every point of a child takes the state of the parent's point nearest to
  // it (in the parent's reference cell): a state the law has produced, so
  // it is admissible; a projection of the point values would over- and
  // undershoot
  const Quadrature<2>& q = quadrature_;
  const unsigned int n_q = q.size();
  std::vector<std::vector<unsigned int>> nearest(GeometryInfo<2>::max_children_per_cell,
                                                 std::vector<unsigned int>(n_q));
  for (unsigned int c = 0; c < GeometryInfo<2>::max_children_per_cell; ++c)
    for (unsigned int i = 0; i < n_q; ++i)
    {
      const Point<2> in_parent =
          GeometryInfo<2>::child_to_cell_coordinates(q.point(i), c);
      unsigned int best = 0;
      for (unsigned int j = 1; j < n_q; ++j)
        if (in_parent.distance(q.point(j)) < in_parent.distance(q.point(best)))
          best = j;
      nearest[c][i] = best;
    }
  auto refine = [&nearest, n_q](const typename Triangulation<2>::cell_iterator& parent,
                                const std::vector<double>& parent_values)
  {
    const auto parent_states = unpack_cell(parent_values, n_q);
    std::vector<std::vector<double>> children(parent->n_children());
    for (unsigned int c = 0; c < parent->n_children(); ++c)
      for (unsigned int i = 0; i < n_q; ++i)
        material::serialize(parent_states[nearest[c][i]], children[c]);
    return children;
  };

  CellStates states(triangulation_.n_active_cells());
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto& p : history.get_data(cell))
        material::serialize(p->committed, states[cell->active_cell_index()]);
  parallel::distributed::CellDataTransfer<2, 2, CellStates> cell_data(triangulation_,
                                                                      true, refine);
  // the vectors with ghost values, as SolutionTransfer wants them
  std::vector<TrilinosWrappers::MPI::Vector> ghosted(2);
  const std::vector<const TrilinosWrappers::MPI::Vector*> owned = {&committed,
                                                                   &previous_increment};
  for (unsigned int i = 0; i < owned.size(); ++i)
  {
    ghosted[i].reinit(locally_owned, locally_relevant, comm);
    ghosted[i] = *owned[i];
  }
  std::vector<const TrilinosWrappers::MPI::Vector*> in;
  for (auto& v : ghosted)
    in.push_back(&v);
  parallel::distributed::SolutionTransfer<2, TrilinosWrappers::MPI::Vector> vectors(
      dof_handler_);

  // the history lives on the old cells until it is packed
  triangulation_.prepare_coarsening_and_refinement();
  vectors.prepare_for_coarsening_and_refinement(in);
  cell_data.prepare_for_coarsening_and_refinement(states);
  triangulation_.execute_coarsening_and_refinement();
  assign_material_ids();

  setup_system();
  std::vector<TrilinosWrappers::MPI::Vector> out(2);
  std::vector<TrilinosWrappers::MPI::Vector*> out_pointers;
  for (auto& v : out)
  {
    v.reinit(locally_owned, comm);
    out_pointers.push_back(&v);
  }
  vectors.interpolate(out_pointers);
  // hanging nodes on the new values, then the prescribed values
  constraints.distribute(out[0]);
  {
    AffineConstraints<double> at_load;
    make_constraints(at_load, ConstraintValues::total, lambda_committed);
    at_load.distribute(out[0]);
  }
  committed = out[0];
  solution_ = out[0];
  constraints.distribute(out[1]);
  previous_increment = out[1];

  CellStates new_states(triangulation_.n_active_cells());
  cell_data.unpack(new_states);
  history.clear();
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      history.initialize(cell, n_q);
      const auto states_here = unpack_cell(new_states[cell->active_cell_index()], n_q);
      auto data = history.get_data(cell);
      for (unsigned int i = 0; i < n_q; ++i)
      {
        data[i]->committed = states_here[i];
        data[i]->trial = data[i]->committed;
        data[i]->substeps = 0;
      }
    }
  ++refinements;
}

NewtonOutcome CosseratSolver::restore_equilibrium(std::ostream& log)
{
  // the predictor of the next step is that of the last converged one
  const TrilinosWrappers::MPI::Vector increment = previous_increment;
  const double dlambda = previous_dlambda, path = previous_path;
  const bool had_previous = have_previous;
  have_previous = false; // no predictor for a step of zero load
  StepTarget target;
  target.kind = ControlKind::load;
  target.lambda = lambda_committed;
  target.lambda_start = lambda_committed;
  log << "    equilibrium at load " << lambda_committed << " on the refined mesh\n";
  NewtonOutcome out = solve_step(target, log);
  if (out.converged)
    commit();
  else
    revert();
  previous_increment = increment;
  previous_dlambda = dlambda;
  previous_path = path;
  have_previous = had_previous;
  return out;
}
} // namespace cosserat::solver
