#include "solver/cosserat_solver.h"

#include "common/parameter_file.h"
#include "solver/tie_constraints.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace cosserat::solver
{
using namespace dealii;

namespace
{
/// A scalar function of x as a deal.II Function of component c.
class ComponentFunction : public Function<2>
{
public:
  ComponentFunction(std::function<double(const Point<2>&)> f, unsigned int component)
      : Function<2>(3), f(std::move(f)), component(component)
  {
  }
  double value(const Point<2>& p, const unsigned int c) const override
  {
    return c == component ? f(p) : 0.0;
  }

private:
  std::function<double(const Point<2>&)> f;
  unsigned int component;
};

/// Newton's log goes to rank 0's standard output only.
std::ostream& log_stream(MPI_Comm comm)
{
  static std::ostream discard(nullptr);
  return Utilities::MPI::this_mpi_process(comm) == 0 ? std::cout : discard;
}
} // namespace

StepControllerSettings step_controller_settings(const SolverSettings& s)
{
  StepControllerSettings c;
  c.initial_increment = s.steps.initial_increment;
  c.minimum_increment = s.steps.minimum_increment;
  c.maximum_increment = s.steps.maximum_increment;
  c.cutback_factor = s.steps.cutback_factor;
  c.growth_factor = s.steps.growth_factor;
  c.growth_iterations = s.steps.growth_iterations;
  c.max_cutbacks = s.steps.max_cutbacks;
  c.max_steps = s.steps.max_steps;
  c.stop_at_residual_state = s.steps.stop_at_residual_state;
  c.residual_stiffness_ratio = s.steps.residual_stiffness_ratio;
  c.residual_interval = s.steps.residual_interval;
  c.path_following = s.path.control == "arc length";
  c.switch_at_start = s.path.from_start;
  c.switch_stiffness_ratio = s.path.switch_stiffness_ratio;
  c.minimum_path_factor = s.path.minimum_path_factor;
  c.maximum_path_factor = s.path.maximum_path_factor;
  return c;
}

NewtonSettings newton_settings(const NewtonParameters& p)
{
  NewtonSettings n;
  n.max_iterations = p.max_iterations;
  n.max_halvings = p.line_search_halvings;
  n.force_tolerance = p.force_tolerance;
  n.moment_tolerance = p.moment_tolerance;
  n.correction_tolerance = p.correction_tolerance;
  n.path_tolerance = p.path_tolerance;
  n.minimum_contraction = p.minimum_contraction;
  return n;
}

CosseratSolver::CosseratSolver(MPI_Comm comm, const SolverSettings& settings,
                               problems::Problem& problem)
    : comm(comm), settings(settings), problem_(problem),
      pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0),
      timer(comm, pcout, TimerOutput::never, TimerOutput::wall_times),
      triangulation_(comm), fe(FE_Q<2>(settings.discretization.displacement_degree), 2,
                               FE_Q<2>(settings.discretization.rotation_degree), 1),
      dof_handler_(triangulation_), quadrature_(fe.degree + 1)
{
}

CosseratSolver::~CosseratSolver()
{
  linear_solver.reset();
  dof_handler_.clear();
}

void CosseratSolver::assign_material_ids()
{
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (!cell->is_artificial())
      cell->set_material_id(problem_.material_id(cell->center()));
}

void CosseratSolver::setup(const std::string& checkpoint)
{
  TimerOutput::Scope t(timer, "setup");
  problem_.make_coarse_grid(triangulation_);
  {
    // periodicity goes on the coarse mesh, before refinement
    std::vector<GridTools::PeriodicFacePair<typename Triangulation<2>::cell_iterator>>
        pairs;
    for (const auto& pc : problem_.periodic_conditions())
      GridTools::collect_periodic_faces(triangulation_, pc.first, pc.second, pc.direction,
                                        pairs);
    if (!pairs.empty())
      triangulation_.add_periodicity(pairs);
  }
  if (checkpoint.empty())
    triangulation_.refine_global(problem_.n_global_refinements());
  else
    triangulation_.load(checkpoint + "/mesh"); // the refinement and attached data
  assign_material_ids();
  setup_system();

  // the prescribed values at lambda = 0
  {
    AffineConstraints<double> initial;
    make_constraints(initial, ConstraintValues::total, 0.0);
    TrilinosWrappers::MPI::Vector owned(locally_owned, comm);
    initial.distribute(owned);
    solution_ = owned;
    committed = owned;
  }
  lambda_committed = lambda_trial = 0;

  // quadrature-point history, initial state (problems/initial_state.h)
  const Quadrature<2>& quadrature = quadrature_;
  FEValues<2> fe_values(fe, quadrature, update_quadrature_points);
  for (const auto& cell : dof_handler_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      AssertThrow(cell->material_id() < settings.laws.size(),
                  ExcMessage("the mesh has material id " +
                             std::to_string(cell->material_id()) + " but only " +
                             std::to_string(settings.laws.size()) + " material(s)"));
      history.initialize(cell, quadrature.size());
      auto data = history.get_data(cell);
      fe_values.reinit(cell);
      for (unsigned int q = 0; q < quadrature.size(); ++q)
      {
        material::State s = settings.initial_state.at(
            problem_, fe_values.quadrature_point(q), cell->material_id());
        settings.laws[cell->material_id()]->initialize_state(s);
        data[q]->committed = s;
        data[q]->trial = s;
      }
    }

  if (!checkpoint.empty())
  {
    deserialize_checkpoint();
    read_checkpoint_archive(checkpoint);
  }

  // the moment residual is measured against forces times a length
  moment_scale_length = 0;
  for (const auto& law : settings.laws)
    moment_scale_length = std::max(moment_scale_length, law->internal_length());

  double area = 0;
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
      area += cell->measure();
  initial_area = Utilities::MPI::sum(area, comm);

  assemble(element::CellMode::committed_forces);
  if (checkpoint.empty())
    committed_load = load_of_forces(); // a checkpoint holds the step's own value
}

void CosseratSolver::setup_system()
{
  dof_handler_.distribute_dofs(fe);
  locally_owned = dof_handler_.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler_, locally_relevant);
  // a tie couples every rank's part of a boundary to one master DoF
  add_tie_masters(dof_handler_, fe, problem_.tie_conditions(), comm, locally_relevant);

  solution_.reinit(locally_owned, locally_relevant, comm);
  committed.reinit(locally_owned, locally_relevant, comm);
  for (auto* v : {&rhs, &load_direction, &path_gradient, &f_int, &correction_a,
                  &correction_b, &base, &direction, &prescribed_direction, &plane_normal,
                  &plane_origin, &previous_increment})
    v->reinit(locally_owned, comm);

  // which owned DoFs are forces (u1, u2) and which moments (omega)
  const std::vector<IndexSet> by_component =
      DoFTools::locally_owned_dofs_per_component(dof_handler_);
  is_force_dof.assign(locally_owned.n_elements(), true);
  for (const auto i : by_component[2])
    is_force_dof[locally_owned.index_within_set(i)] = false;

  // the constraint lines do not change with lambda; the sparsity holds the
  // couplings of the tie and periodicity lines
  make_constraints(constraints, ConstraintValues::homogeneous, 0.0);
  set_load_direction(settings.steps.initial_increment);
  DynamicSparsityPattern dsp(locally_relevant);
  DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned, comm, locally_relevant);
  // the solvers let go of the old matrix before it is replaced
  if (!linear_solver)
    linear_solver = std::make_unique<LinearSolver>(settings.linear, dof_handler_, timer);
  linear_solver->pattern_changed();
  matrix.reinit(locally_owned, locally_owned, dsp, comm);

  // owned DoFs per (boundary, component), for the reactions
  owned_boundary_dofs.clear();
  for (const auto id : triangulation_.get_boundary_ids())
    for (unsigned int c = 0; c < 3; ++c)
    {
      IndexSet dofs = DoFTools::extract_boundary_dofs(
          dof_handler_, fe.component_mask(FEValuesExtractors::Scalar(c)), {id});
      dofs = dofs & locally_owned;
      owned_boundary_dofs[{id, c}] = dofs;
    }
}

dealii::types::global_dof_index CosseratSolver::n_dofs() const
{
  return dof_handler_.n_dofs();
}
unsigned int CosseratSolver::n_cells() const
{
  return triangulation_.n_global_active_cells();
}

void CosseratSolver::set_load_direction(double h)
{
  load_step = h;
  make_constraints(direction_constraints, ConstraintValues::direction, lambda_committed,
                   h);
  prescribed_direction = 0;
  for (const auto i : locally_owned)
    if (direction_constraints.is_constrained(i))
      prescribed_direction[i] = direction_constraints.get_inhomogeneity(i);
  prescribed_direction.compress(VectorOperation::insert);
}

void CosseratSolver::make_constraints(AffineConstraints<double>& c,
                                      ConstraintValues values, double lambda,
                                      double h) const
{
  c.clear();
  c.reinit(locally_relevant);
  // hanging nodes of a refined mesh first: the prescribed values, the
  // periodicity and the ties then act on the other DoFs
  DoFTools::make_hanging_node_constraints(dof_handler_, c);
  // affine loads: value(lambda), or value(1) - value(0) for the direction
  auto prescribed = [&](const std::function<double(double)>& at) -> double
  {
    switch (values)
    {
    case ConstraintValues::homogeneous:
      return 0.0;
    case ConstraintValues::direction:
      return (at(lambda + h) - at(lambda)) / h;
    case ConstraintValues::total:
      return at(lambda);
    }
    return 0.0;
  };
  const FEValuesExtractors::Scalar extract[3] = {FEValuesExtractors::Scalar(0),
                                                 FEValuesExtractors::Scalar(1),
                                                 FEValuesExtractors::Scalar(2)};
  for (const auto& d : problem_.dirichlet_conditions())
  {
    std::map<types::global_dof_index, double> dof_values;
    if (!d.at_vertex)
    {
      ComponentFunction f([&](const Point<2>& p)
                          { return prescribed([&](double l) { return d.value(p, l); }); },
                          d.component);
      VectorTools::interpolate_boundary_values(dof_handler_, d.boundary_id, f, dof_values,
                                               fe.component_mask(extract[d.component]));
    }
    else
    {
      for (const auto& cell : dof_handler_.active_cell_iterators())
        if (!cell->is_artificial())
          for (const unsigned int v : cell->vertex_indices())
            if (cell->vertex(v).distance(d.vertex) < 1e-9 * (1.0 + d.vertex.norm()))
              dof_values[cell->vertex_dof_index(v, d.component)] =
                  prescribed([&](double l) { return d.value(d.vertex, l); });
    }
    for (const auto& [dof, value] : dof_values)
      if (locally_relevant.is_element(dof) && !c.is_constrained(dof))
      {
        c.add_line(dof);
        c.set_inhomogeneity(dof, value);
      }
  }

  // periodicity u(second) = u(first) + offset(lambda)
  const auto periodic = problem_.periodic_conditions();
  if (!periodic.empty())
  {
    std::map<types::global_dof_index, unsigned int> component;
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto& cell : dof_handler_.active_cell_iterators())
      if (!cell->is_artificial())
      {
        cell->get_dof_indices(dofs);
        for (unsigned int k = 0; k < dofs.size(); ++k)
          component[dofs[k]] = fe.system_to_component_index(k).first;
      }
    for (const auto& pc : periodic)
    {
      AffineConstraints<double> pairs(locally_relevant);
      DoFTools::make_periodicity_constraints(dof_handler_, pc.first, pc.second,
                                             pc.direction, pairs);
      for (const auto& line : pairs.get_lines())
      {
        if (c.is_constrained(line.index) || line.entries.empty())
          continue;
        c.add_line(line.index);
        // one entry, or the interpolation from a coarser face
        for (const auto& [column, weight] : line.entries)
          c.add_entry(line.index, column, weight);
        if (pc.offset)
        {
          const unsigned int comp =
              component.count(line.index) ? component[line.index] : 0;
          c.set_inhomogeneity(line.index,
                              prescribed([&](double l) { return pc.offset(l, comp); }));
        }
      }
    }
  }

  // ties: every DoF of the component on the boundary follows one master
  for (const auto& tie : problem_.tie_conditions())
  {
    const types::global_dof_index master = tie_master(dof_handler_, fe, tie, comm);
    for (const auto i : tied_dofs(dof_handler_, fe, tie))
      if (i != master && locally_relevant.is_element(i) && !c.is_constrained(i))
      {
        c.add_line(i);
        c.add_entry(i, master, 1.0);
      }
  }
  c.close();
}

double CosseratSolver::load_of_forces() const
{
  double s = 0;
  for (const auto i : locally_owned)
    if (prescribed_direction[i] != 0.0)
      s += f_int[i] * prescribed_direction[i];
  return Utilities::MPI::sum(s, comm);
}

// --- the System interface of solve_bordered() ---------------------------

Evaluation CosseratSolver::evaluate()
{
  const material::StatusSummary status = assemble(element::CellMode::newton);
  Evaluation e;
  e.material_ok = status.ok();
  e.step_factor = status.step_factor;
  e.path = assembled_path;
  e.unreliable_points = status.n_unreliable;
  if (!status.ok())
    e.reason = status.message;
  else if (status.n_unreliable > 0)
    e.unreliable_reason = status.message;
  last_path = assembled_path;
  if (status.ok())
    residual_norms(e.force, e.moment);
  else
    e.force = e.moment = INFINITY;
  return e;
}

LinearSolveResult CosseratSolver::solve(bool need_b)
{
  TimerOutput::Scope t(timer, "linear solve");
  std::vector<TrilinosWrappers::MPI::Vector*> x = {&correction_a};
  std::vector<const TrilinosWrappers::MPI::Vector*> b = {&rhs};
  if (need_b)
  {
    x.push_back(&correction_b);
    b.push_back(&load_direction);
  }
  ++linear_solves;
  LinearSolveResult r = linear_solver->solve(matrix, x, b);
  if (!r.ok)
    return r;
  constraints.distribute(correction_a);
  if (need_b)
    direction_constraints.distribute(correction_b);
  else
    correction_b = 0;
  return r;
}

void CosseratSolver::fix_plane(double path)
{
  plane_normal = path_gradient;
  plane_origin = solution_;
  plane_value = path;
}

double CosseratSolver::plane_measure() const
{
  TrilinosWrappers::MPI::Vector offset(locally_owned, comm);
  offset = solution_;
  offset -= plane_origin;
  return plane_value + plane_normal * offset;
}

double CosseratSolver::gradient_dot_a() const
{
  return plane_normal * correction_a;
}

double CosseratSolver::gradient_dot_b() const
{
  return plane_normal * correction_b;
}

void CosseratSolver::start_correction(double dlambda)
{
  base = solution_;
  direction = correction_a;
  if (dlambda != 0)
    direction.add(dlambda, correction_b);
  lambda_base = lambda_trial;
  direction_dlambda = dlambda;
}

void CosseratSolver::set_step_length(double alpha)
{
  TrilinosWrappers::MPI::Vector owned(base);
  owned.add(alpha, direction);
  lambda_trial = lambda_base + alpha * direction_dlambda;
  // exactly on the prescribed values at the new lambda (a programme that is
  // not affine in lambda, e.g. loading and unloading, leaves the secant)
  make_constraints(value_constraints, ConstraintValues::total, lambda_trial);
  value_constraints.distribute(owned);
  solution_ = owned;
}

double CosseratSolver::relative_correction(double alpha) const
{
  // relative to the step's increment, but at least 1 % of the whole
  // displacement: in a tiny step near a bifurcation a soft mode moves by
  // amounts that are large only against that step
  TrilinosWrappers::MPI::Vector increment(locally_owned, comm), c(locally_owned, comm);
  increment = solution_;
  const double total = increment.l2_norm();
  c = committed;
  increment -= c;
  return alpha * direction.l2_norm() /
         std::max({increment.l2_norm(), 1e-2 * total, 1e-300});
}

// --- steps ------------------------------------------------------------------

NewtonOutcome CosseratSolver::solve_step(const StepTarget& target)
{
  return solve_step(target, log_stream(comm));
}

NewtonOutcome CosseratSolver::solve_step(const StepTarget& target, std::ostream& log)
{
  // predictor: the last converged step, scaled to this step's target
  double scale = 0;
  if (have_previous)
  {
    if (target.kind == ControlKind::path && previous_path > 0)
      scale = target.path_increment / previous_path;
    else if (target.kind == ControlKind::load && previous_dlambda != 0)
      scale = (target.lambda - lambda_committed) / previous_dlambda;
    if (!(std::abs(scale) <= 4.0))
      scale = 0;
  }
  TrilinosWrappers::MPI::Vector predicted(locally_owned, comm);
  predicted = committed;
  if (scale != 0)
    predicted.add(scale, previous_increment);
  lambda_trial = lambda_committed + scale * previous_dlambda;
  make_constraints(value_constraints, ConstraintValues::total, lambda_trial);
  value_constraints.distribute(predicted);
  solution_ = predicted;
  // load direction: the secant over this step (load control) or over the
  // last step's length (path control)
  const double h = target.kind == ControlKind::load
                       ? target.lambda - lambda_committed
                       : (previous_dlambda != 0 ? std::abs(previous_dlambda) : 1e-3);
  set_load_direction(h != 0 ? h : 1e-3);
  linear_solver->new_step();
  NewtonOutcome out =
      solve_bordered(*this, target, newton_settings(settings.newton), log);
  return out;
}

NewtonOutcome CosseratSolver::solve_step(double lambda_old, double lambda_new)
{
  StepTarget t;
  t.kind = ControlKind::load;
  t.lambda_start = lambda_old;
  t.lambda = lambda_new;
  return solve_step(t);
}

double CosseratSolver::path_alignment() const
{
  if (!have_previous || !(previous_path > 0))
    return 1.0;
  return (path_gradient * previous_increment) / previous_path;
}

void CosseratSolver::commit()
{
  TrilinosWrappers::MPI::Vector c(locally_owned, comm);
  c = committed;
  previous_increment = solution_;
  previous_increment -= c;
  previous_dlambda = lambda_trial - lambda_committed;
  previous_path = last_path;
  have_previous = true;
  committed = solution_;
  lambda_committed = lambda_trial;
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
      for (auto& p : history.get_data(cell))
        p->commit();
  assemble(element::CellMode::committed_forces);
  committed_load = load_of_forces();
}

void CosseratSolver::revert()
{
  solution_ = committed;
  lambda_trial = lambda_committed;
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
      for (auto& p : history.get_data(cell))
        p->revert();
}

problems::ResponseData CosseratSolver::response(unsigned int step)
{
  problems::ResponseData r;
  r.lambda = lambda_committed;
  r.step = step;
  r.initial_area = initial_area;
  // f_int holds the internal forces of the committed state (commit() and setup())
  for (const auto& [key, boundary] : owned_boundary_dofs)
  {
    double s = 0;
    for (const auto i : boundary)
      s += f_int[i];
    r.reactions[key] = Utilities::MPI::sum(s, comm);
    double v = 0;
    for (const auto i : boundary)
      v += committed[i];
    const double count = Utilities::MPI::sum(double(boundary.n_elements()), comm);
    r.mean_values[key] = count > 0 ? Utilities::MPI::sum(v, comm) / count : 0.0;
  }

  const QGauss<2> quadrature(fe.degree + 1);
  FEValues<2> fe_values(fe, quadrature, update_gradients | update_JxW_values);
  std::vector<std::vector<Tensor<1, 2>>> grads(quadrature.size(),
                                               std::vector<Tensor<1, 2>>(3));
  double area = 0;
  for (const auto& cell : dof_handler_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      fe_values.reinit(cell);
      fe_values.get_function_gradients(committed, grads);
      for (unsigned int q = 0; q < quadrature.size(); ++q)
      {
        const double J = (1.0 + grads[q][0][0]) * (1.0 + grads[q][1][1]) -
                         grads[q][0][1] * grads[q][1][0];
        area += J * fe_values.JxW(q);
      }
    }
  r.area = Utilities::MPI::sum(area, comm);
  return r;
}

} // namespace cosserat::solver

namespace cosserat::solver
{
void CosseratSolver::set_statistics(const postprocess::StepStatistics& statistics)
{
  stats = statistics;
  current_step_ = statistics.step;
  response_data = response(statistics.step);
}

unsigned int CosseratSolver::n_hierarchies() const
{
  return linear_solver ? linear_solver->n_hierarchies() : 0;
}

unsigned int CosseratSolver::n_fallbacks() const
{
  return linear_solver ? linear_solver->n_fallbacks() : 0;
}

void CosseratSolver::print_timer_summary() const
{
  timer.print_summary();
}
} // namespace cosserat::solver
