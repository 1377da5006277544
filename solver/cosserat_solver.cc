#include "solver/cosserat_solver.h"

#include "element/generalized_strain.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace cosserat::solver
{
using namespace dealii;
using material::n_generalized;
using material::n_stress;

namespace
{
/// Generalized stress (T, m) of a state.
std::array<double, n_generalized> generalized_stress(const material::State& s)
{
  return {s.stress[0], s.stress[1],        s.stress[2],       s.stress[3],
          s.stress[4], s.couple_stress[0], s.couple_stress[1]};
}

/// A scalar function of (x, lambda) as a deal.II Function of component c.
class ComponentFunction : public Function<2>
{
public:
  ComponentFunction(const problems::DirichletCondition& d, double lambda, unsigned int n)
      : Function<2>(n), d(d), lambda(lambda)
  {
  }
  double value(const Point<2>& p, const unsigned int component) const override
  {
    return component == d.component ? d.value(p, lambda) : 0.0;
  }

private:
  const problems::DirichletCondition& d;
  double lambda;
};

std::string deal_ii_message_of(const std::exception& e)
{
  if (dynamic_cast<const SolverControl::NoConvergence*>(&e))
    return "no convergence";
  if (const auto* d = dynamic_cast<const ExceptionBase*>(&e))
  {
    std::ostringstream s;
    d->print_info(s);
    std::string text = s.str();
    for (char& c : text)
      if (c == '\n')
        c = ' ';
    return text.substr(0, std::min<std::size_t>(text.size(), 160));
  }
  return e.what();
}

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

CosseratSolver::CosseratSolver(MPI_Comm comm, const SolverSettings& settings,
                               problems::Problem& problem)
    : comm(comm), settings(settings), problem(problem),
      pcout(std::cout, Utilities::MPI::this_mpi_process(comm) == 0),
      timer(comm, pcout, TimerOutput::never, TimerOutput::wall_times),
      triangulation(comm), fe(FE_Q<2>(settings.discretization.displacement_degree), 2,
                              FE_Q<2>(settings.discretization.rotation_degree), 1),
      dof_handler(triangulation)
{
}

CosseratSolver::~CosseratSolver()
{
  dof_handler.clear();
}

void CosseratSolver::setup()
{
  TimerOutput::Scope t(timer, "setup");
  problem.make_coarse_grid(triangulation);
  {
    // periodicity goes on the coarse mesh, before refinement
    std::vector<GridTools::PeriodicFacePair<typename Triangulation<2>::cell_iterator>>
        pairs;
    for (const auto& pc : problem.periodic_conditions())
      GridTools::collect_periodic_faces(triangulation, pc.first, pc.second, pc.direction,
                                        pairs);
    if (!pairs.empty())
      triangulation.add_periodicity(pairs);
  }
  triangulation.refine_global(problem.n_global_refinements());
  for (const auto& cell : triangulation.active_cell_iterators())
    if (!cell->is_artificial())
      cell->set_material_id(problem.material_id(cell->center()));
  dof_handler.distribute_dofs(fe);
  locally_owned = dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant);

  solution.reinit(locally_owned, locally_relevant, comm);
  committed.reinit(locally_owned, locally_relevant, comm);
  rhs.reinit(locally_owned, comm);
  update.reinit(locally_owned, comm);
  f_int.reinit(locally_owned, comm);
  previous_increment.reinit(locally_owned, comm);

  {
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto& cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
      {
        cell->get_dof_indices(dofs);
        for (unsigned int k = 0; k < dofs.size(); ++k)
          relevant_component[dofs[k]] = fe.system_to_component_index(k).first;
      }
  }

  // which owned DoFs are forces (u1, u2) and which moments (omega)
  const std::vector<IndexSet> by_component =
      DoFTools::locally_owned_dofs_per_component(dof_handler);
  is_force_dof.assign(locally_owned.n_elements(), true);
  for (const auto i : by_component[2])
    is_force_dof[locally_owned.index_within_set(i)] = false;

  // the sparsity must hold the couplings of the tie and periodicity lines
  make_constraints(0.0, false);
  DynamicSparsityPattern dsp(locally_relevant);
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned, comm, locally_relevant);
  matrix.reinit(locally_owned, locally_owned, dsp, comm);

  // quadrature-point history, initial state from the problem
  const QGauss<2> quadrature(fe.degree + 1);
  FEValues<2> fe_values(fe, quadrature, update_quadrature_points);
  for (const auto& cell : dof_handler.active_cell_iterators())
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
        material::State s =
            problem.initial_state(fe_values.quadrature_point(q), cell->material_id());
        s.void_ratio = settings.initial_void_ratio.at(cell->material_id());
        data[q]->committed = s;
        data[q]->trial = s;
      }
    }

  // owned DoFs per (boundary, component), for the reactions
  owned_boundary_dofs.clear();
  for (const auto id : triangulation.get_boundary_ids())
    for (unsigned int c = 0; c < 3; ++c)
    {
      IndexSet dofs = DoFTools::extract_boundary_dofs(
          dof_handler, fe.component_mask(FEValuesExtractors::Scalar(c)), {id});
      dofs = dofs & locally_owned;
      owned_boundary_dofs[{id, c}] = dofs;
    }

  // the moment residual is measured against forces times a length
  moment_scale_length = 0;
  for (const auto& law : settings.laws)
    moment_scale_length = std::max(moment_scale_length, law->internal_length());

  double area = 0;
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
      area += cell->measure();
  initial_area = Utilities::MPI::sum(area, comm);
  is_setup = true;
}

dealii::types::global_dof_index CosseratSolver::n_dofs() const
{
  return dof_handler.n_dofs();
}
unsigned int CosseratSolver::n_cells() const
{
  return triangulation.n_global_active_cells();
}

void CosseratSolver::make_constraints(double lambda, bool inhomogeneous)
{
  constraints.clear();
  constraints.reinit(locally_relevant);
  const FEValuesExtractors::Scalar extract[3] = {FEValuesExtractors::Scalar(0),
                                                 FEValuesExtractors::Scalar(1),
                                                 FEValuesExtractors::Scalar(2)};
  for (const auto& d : problem.dirichlet_conditions())
  {
    std::map<types::global_dof_index, double> values;
    if (!d.at_vertex)
    {
      ComponentFunction f(d, lambda, 3);
      VectorTools::interpolate_boundary_values(dof_handler, d.boundary_id, f, values,
                                               fe.component_mask(extract[d.component]));
    }
    else
    {
      for (const auto& cell : dof_handler.active_cell_iterators())
        if (!cell->is_artificial())
          for (const unsigned int v : cell->vertex_indices())
            if (cell->vertex(v).distance(d.vertex) < 1e-9 * (1.0 + d.vertex.norm()))
              values[cell->vertex_dof_index(v, d.component)] = d.value(d.vertex, lambda);
    }
    for (const auto& [dof, value] : values)
      if (locally_relevant.is_element(dof) && !constraints.is_constrained(dof))
      {
        constraints.add_line(dof);
        // the Newton update carries the prescribed increment in its first iteration
        if (inhomogeneous)
          constraints.set_inhomogeneity(dof, value - solution[dof]);
      }
  }

  // periodicity u(second) = u(first) + offset(lambda)
  const auto periodic = problem.periodic_conditions();
  if (!periodic.empty())
  {
    auto component = [&](types::global_dof_index i)
    {
      const auto it = relevant_component.find(i);
      return it == relevant_component.end() ? 0u : static_cast<unsigned int>(it->second);
    };
    for (const auto& pc : periodic)
    {
      AffineConstraints<double> pairs(locally_relevant);
      DoFTools::make_periodicity_constraints(dof_handler, pc.first, pc.second,
                                             pc.direction, pairs);
      for (const auto& line : pairs.get_lines())
      {
        if (constraints.is_constrained(line.index) || line.entries.size() != 1)
          continue;
        const types::global_dof_index master = line.entries[0].first;
        constraints.add_line(line.index);
        constraints.add_entry(line.index, master, line.entries[0].second);
        if (inhomogeneous && pc.offset)
        {
          // the Newton update makes u_slave - u_master equal to the offset
          const double current = locally_relevant.is_element(master)
                                     ? solution[line.index] - solution[master]
                                     : 0.0;
          constraints.set_inhomogeneity(
              line.index, pc.offset(lambda, component(line.index)) - current);
        }
      }
    }
  }

  // ties: every DoF of the component on the boundary follows one master
  for (const auto& tie : problem.tie_conditions())
  {
    const IndexSet dofs = DoFTools::extract_boundary_dofs(
        dof_handler, fe.component_mask(extract[tie.component]), {tie.boundary_id});
    types::global_dof_index first =
        dofs.n_elements() ? *dofs.begin() : numbers::invalid_dof_index;
    const types::global_dof_index master = Utilities::MPI::min(first, comm);
    for (const auto i : dofs)
      if (i != master && locally_relevant.is_element(i) && !constraints.is_constrained(i))
      {
        constraints.add_line(i);
        constraints.add_entry(i, master, 1.0);
      }
  }
  constraints.close();
}

CosseratSolver::AssemblyStatus CosseratSolver::assemble(bool with_matrix)
{
  TimerOutput::Scope t(timer, "assembly");
  if (with_matrix)
    matrix = 0;
  rhs = 0;
  f_int = 0;

  const QGauss<2> quadrature(fe.degree + 1);
  const QGauss<1> face_quadrature(fe.degree + 1);
  FEValues<2> fe_values(fe, quadrature,
                        update_values | update_gradients | update_JxW_values |
                            update_quadrature_points);
  FEFaceValues<2> fe_face(fe, face_quadrature,
                          update_values | update_normal_vectors | update_JxW_values);
  const unsigned int n = fe.n_dofs_per_cell();
  FullMatrix<double> cell_matrix(n, n);
  Vector<double> cell_rhs(n), cell_fint(n);
  std::vector<types::global_dof_index> dofs(n);
  std::vector<double> du(n);
  std::vector<Tensor<1, 2>> mean_grad;
  element::StrainMatrix B;
  std::array<std::array<double, n_generalized>, 64> KB; // K * B_l for one point, n <= 64
  AssertThrow(n <= 64, ExcMessage("too many DoFs per cell"));

  const auto pressures = problem.pressure_conditions();
  AssemblyStatus status;

  for (const auto& cell : dof_handler.active_cell_iterators())
  {
    if (!cell->is_locally_owned())
      continue;
    fe_values.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned int k = 0; k < n; ++k)
      du[k] = solution[dofs[k]] - committed[dofs[k]];
    if (settings.discretization.bbar)
      element::mean_gradients(fe_values, mean_grad);
    auto data = history.get_data(cell);
    const material::MaterialLaw& law = *settings.laws[cell->material_id()];
    cell_matrix = 0;
    cell_rhs = 0;
    cell_fint = 0;

    for (unsigned int q = 0; q < quadrature.size(); ++q)
    {
      element::strain_matrix(fe_values, q, mean_grad, settings.discretization.bbar, B);
      const material::StrainIncrement dE = element::strain_increment(B, du);
      material::Tangent K;
      const auto result = law.integrate(data[q]->committed, dE, data[q]->trial,
                                        with_matrix ? &K : nullptr);
      if (!result.ok())
      {
        if (status.material_ok || result.suggested_step_factor < status.material_factor)
          status.reason = result.reason;
        status.material_ok = false;
        status.material_factor =
            std::min(status.material_factor, result.suggested_step_factor);
      }
      const auto sigma = generalized_stress(data[q]->trial);
      const double w = fe_values.JxW(q);
      for (unsigned int k = 0; k < n; ++k)
      {
        double s = 0;
        for (unsigned int i = 0; i < n_generalized; ++i)
          s += B[k][i] * sigma[i];
        cell_fint(k) += s * w;
      }
      if (with_matrix)
      {
        for (unsigned int l = 0; l < n; ++l)
          for (unsigned int i = 0; i < n_generalized; ++i)
          {
            double s = 0;
            for (unsigned int j = 0; j < n_generalized; ++j)
              s += K(i, j) * B[l][j];
            KB[l][i] = s;
          }
        for (unsigned int k = 0; k < n; ++k)
          for (unsigned int l = 0; l < n; ++l)
          {
            double s = 0;
            for (unsigned int i = 0; i < n_generalized; ++i)
              s += B[k][i] * KB[l][i];
            cell_matrix(k, l) += s * w;
          }
      }
    }
    for (unsigned int k = 0; k < n; ++k)
      cell_rhs(k) = -cell_fint(k);

    // pressures: traction -p n on the displacement components
    for (const unsigned int f : cell->face_indices())
      if (cell->face(f)->at_boundary())
        for (const auto& pc : pressures)
          if (cell->face(f)->boundary_id() == pc.boundary_id)
          {
            fe_face.reinit(cell, f);
            const double p = pc.pressure(current_lambda);
            for (unsigned int q = 0; q < face_quadrature.size(); ++q)
              for (unsigned int k = 0; k < n; ++k)
              {
                const unsigned int c = fe.system_to_component_index(k).first;
                if (c < 2)
                  cell_rhs(k) += -p * fe_face.normal_vector(q)[c] *
                                 fe_face.shape_value_component(k, q, c) * fe_face.JxW(q);
              }
          }

    if (with_matrix)
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix, rhs);
    else
      constraints.distribute_local_to_global(cell_rhs, dofs, rhs);
    f_int.add(dofs, cell_fint);
  }
  if (with_matrix)
    matrix.compress(VectorOperation::add);
  rhs.compress(VectorOperation::add);
  f_int.compress(VectorOperation::add);

  status.material_ok = Utilities::MPI::min(status.material_ok ? 1 : 0, comm) == 1;
  status.material_factor = Utilities::MPI::min(status.material_factor, comm);
  return status;
}

void CosseratSolver::residual_norms(double& force, double& moment) const
{
  double r[4] = {0, 0, 0, 0}; // residual force, moment; internal force, moment
  unsigned int idx = 0;
  for (const auto i : locally_owned)
  {
    const bool f = is_force_dof[idx++];
    const double fi = f_int[i];
    if (f)
      r[2] += fi * fi;
    else
      r[3] += fi * fi;
    if (constraints.is_constrained(i))
      continue;
    const double ri = rhs[i];
    if (f)
      r[0] += ri * ri;
    else
      r[1] += ri * ri;
  }
  double sum[4];
  Utilities::MPI::sum(ArrayView<const double>(r, 4), comm, ArrayView<double>(sum, 4));
  const double force_ref = std::sqrt(sum[2]) + 1e-300;
  const double moment_ref = std::sqrt(sum[3]) + moment_scale_length * force_ref;
  force = std::sqrt(sum[0]) / force_ref;
  moment = std::sqrt(sum[1]) / moment_ref;
}

void CosseratSolver::build_preconditioner()
{
  TimerOutput::Scope t(timer, "multigrid setup");
  TrilinosWrappers::PreconditionAMG::AdditionalData data;
  data.elliptic = true;
  data.higher_order_elements = fe.degree > 1;
  data.smoother_sweeps = 2;
  data.aggregation_threshold = 0.02;
  DoFTools::extract_constant_modes(dof_handler, ComponentMask(3, true),
                                   data.constant_modes);
  Teuchos::ParameterList list;
  std::unique_ptr<Epetra_MultiVector> modes;
  data.set_parameters(list, modes, matrix);

  // near-null space: u1 and u2 translations and the rigid rotation
  // u = (-y, x), omega = 1, built from the support points
  const unsigned int n_owned = locally_owned.n_elements();
  null_space = std::make_unique<Epetra_MultiVector>(matrix.trilinos_matrix().RowMap(), 3);
  std::map<types::global_dof_index, Point<2>> support;
  DoFTools::map_dofs_to_support_points(MappingQ1<2>(), dof_handler, support);
  const std::vector<IndexSet> by_component =
      DoFTools::locally_owned_dofs_per_component(dof_handler);
  for (unsigned int c = 0; c < 3; ++c)
    for (const auto i : by_component[c])
    {
      const unsigned int local = locally_owned.index_within_set(i);
      const Point<2>& x = support.at(i);
      (*null_space)[0][local] = c == 0 ? 1.0 : 0.0;
      (*null_space)[1][local] = c == 1 ? 1.0 : 0.0;
      (*null_space)[2][local] = c == 0 ? -x[1] : (c == 1 ? x[0] : 1.0);
    }
  (void)n_owned;
  list.set("null space: type", "pre-computed");
  list.set("null space: dimension", 3);
  list.set("null space: vectors", null_space->Values());
  list.set("null space: add default vectors", false);
  list.set("PDE equations", 3);
  list.set("smoother: type", "symmetric Gauss-Seidel");
  amg = std::make_unique<TrilinosWrappers::PreconditionAMG>();
  amg->initialize(matrix, list);
}

unsigned int CosseratSolver::solve_linear(bool new_preconditioner)
{
  TimerOutput::Scope t(timer, "linear solve");
  update = 0;
  const auto& lp = settings.linear;
  if (lp.type == "direct")
  {
    SolverControl control(1, 0);
    TrilinosWrappers::SolverDirect solver(
        control, TrilinosWrappers::SolverDirect::AdditionalData(false, lp.direct_solver));
    solver.solve(matrix, update, rhs);
    constraints.distribute(update);
    return 1;
  }
  if (new_preconditioner || !amg || !lp.reuse_preconditioner)
    build_preconditioner();
  SolverControl control(lp.max_iterations, lp.relative_tolerance * rhs.l2_norm());
  TrilinosWrappers::SolverGMRES solver(
      control, TrilinosWrappers::SolverGMRES::AdditionalData(false, 100));
  try
  {
    solver.solve(matrix, update, rhs, *amg);
  }
  catch (const SolverControl::NoConvergence&)
  {
    // a reused hierarchy may have gone stale: rebuild once
    build_preconditioner();
    update = 0;
    solver.solve(matrix, update, rhs, *amg);
  }
  constraints.distribute(update);
  return control.last_step();
}

NewtonOutcome CosseratSolver::solve_step(double lambda_old, double lambda_new)
{
  last_lambda_old = lambda_old;
  last_lambda_new = lambda_new;
  current_lambda = lambda_new;
  NewtonOutcome out;
  const auto& np = settings.newton;
  double step_increment_norm = 0;
  // predictor: extrapolate the last converged step; the first iteration
  // then only corrects (for loads linear in lambda the prescribed values
  // are already met)
  if (previous_increment_lambda > 0)
  {
    TrilinosWrappers::MPI::Vector predicted(locally_owned, comm);
    predicted = committed;
    predicted.add((lambda_new - lambda_old) / previous_increment_lambda,
                  previous_increment);
    solution = predicted;
  }
  // Newton with backtracking: when a full correction (after the first
  // iteration) increases the residual, the correction is halved, up to
  // four times, before the next linear solve.
  TrilinosWrappers::MPI::Vector base(locally_owned, comm),
      correction_vector(locally_owned, comm);
  double previous_measure = 1e300, alpha = 1.0;
  unsigned int backtracks = 0, solves = 0;
  for (unsigned int it = 0; it <= np.max_iterations + 4; ++it)
  {
    make_constraints(lambda_new, solves == 0);
    const AssemblyStatus status = assemble(true);
    double force = 1e300, moment = 1e300;
    if (status.material_ok)
      residual_norms(force, moment);
    const double measure = force + moment;
    const bool finite = status.material_ok && std::isfinite(measure);
    // backtrack when the last correction made things worse
    if (solves > 1 && (!finite || measure > previous_measure) && backtracks < 4)
    {
      ++backtracks;
      alpha *= 0.5;
      pcout << "      line search: residual " << std::scientific << std::setprecision(3)
            << (finite ? measure : NAN) << " > " << previous_measure << ", step "
            << std::defaultfloat << alpha << "\n";
      TrilinosWrappers::MPI::Vector trial(locally_owned, comm);
      trial = base;
      trial.add(alpha, correction_vector);
      solution = trial;
      continue;
    }
    if (!status.material_ok)
    {
      out.material_factor = status.material_factor;
      out.reason = std::string("material point failed: ") + status.reason;
      out.iterations = solves;
      return out;
    }
    out.force_residual = force;
    out.moment_residual = moment;
    out.force_history.push_back(force);
    out.iterations = solves;
    pcout << "      iteration " << std::setw(2) << solves << "  force residual "
          << std::scientific << std::setprecision(3) << force << "  moment residual "
          << moment << std::defaultfloat << std::flush;
    if (!finite)
    {
      pcout << "\n";
      out.reason = "the residual is not finite";
      return out;
    }
    if (solves > 0)
    {
      const double correction =
          alpha * update.l2_norm() / std::max(step_increment_norm, 1e-300);
      pcout << "  correction " << std::scientific << std::setprecision(3) << correction
            << std::defaultfloat;
      if (force <= np.force_tolerance && moment <= np.moment_tolerance &&
          (correction <= np.correction_tolerance || force <= 1e-3 * np.force_tolerance))
      {
        pcout << "\n";
        out.converged = true;
        return out;
      }
      if (backtracks >= 4 && measure > previous_measure)
      {
        pcout << "\n";
        out.reason = "Newton diverges (the line search found no decrease)";
        return out;
      }
    }
    pcout << "\n";
    if (solves == np.max_iterations)
      break;
    previous_measure = measure;
    try
    {
      const unsigned int linear_iterations = solve_linear(solves == 0);
      if (settings.linear.type == "amg")
        pcout << "      (GMRES: " << linear_iterations << " iterations)\n";
    }
    catch (const std::exception& e)
    {
      out.reason = "the linear solver failed (" + deal_ii_message_of(e) + ")";
      return out;
    }
    ++solves;
    alpha = 1.0;
    backtracks = 0;
    base = solution;
    correction_vector = update;
    TrilinosWrappers::MPI::Vector owned(locally_owned, comm);
    owned = base;
    owned += update;
    solution = owned;
    TrilinosWrappers::MPI::Vector increment(locally_owned, comm);
    increment = solution;
    TrilinosWrappers::MPI::Vector c(locally_owned, comm);
    c = committed;
    increment -= c;
    step_increment_norm = increment.l2_norm();
  }
  out.reason =
      "Newton did not converge in " + std::to_string(np.max_iterations) + " iterations";
  return out;
}

void CosseratSolver::commit()
{
  TrilinosWrappers::MPI::Vector c(locally_owned, comm);
  c = committed;
  previous_increment = solution;
  previous_increment -= c;
  previous_increment_lambda = last_lambda_new - last_lambda_old;
  committed = solution;
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
      for (auto& p : history.get_data(cell))
        p->commit();
}

void CosseratSolver::revert()
{
  solution = committed;
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
      for (auto& p : history.get_data(cell))
        p->revert();
}

problems::ResponseData CosseratSolver::response(double lambda, unsigned int step)
{
  problems::ResponseData r;
  r.lambda = lambda;
  r.step = step;
  r.initial_area = initial_area;
  current_lambda = lambda;
  // internal forces of the committed state (trial == committed after commit)
  make_constraints(lambda, false);
  assemble(false);

  for (const auto& [key, boundary] : owned_boundary_dofs)
  {
    double s = 0;
    for (const auto i : boundary)
      s += f_int[i];
    r.reactions[key] = Utilities::MPI::sum(s, comm);
  }

  const QGauss<2> quadrature(fe.degree + 1);
  FEValues<2> fe_values(fe, quadrature, update_gradients | update_JxW_values);
  std::vector<Tensor<2, 2>> grad(quadrature.size());
  std::vector<std::vector<Tensor<1, 2>>> grads(quadrature.size(),
                                               std::vector<Tensor<1, 2>>(3));
  double area = 0;
  for (const auto& cell : dof_handler.active_cell_iterators())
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

std::vector<material::State> CosseratSolver::local_states() const
{
  std::vector<material::State> states;
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto& p : history.get_data(cell))
        states.push_back(p->committed);
  return states;
}

std::vector<CosseratSolver::CellSummary> CosseratSolver::cell_summaries() const
{
  std::vector<CellSummary> out;
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  for (const auto& cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      CellSummary c{cell->center(), cell->material_id(), 0.0, 0.0};
      const auto data = history.get_data(cell);
      for (const auto& p : data)
        c.deviatoric_strain += p->committed.accumulated_deviatoric_strain / data.size();
      cell->get_dof_indices(dofs);
      unsigned int n = 0;
      for (unsigned int k = 0; k < dofs.size(); ++k)
        if (fe.system_to_component_index(k).first == 2)
        {
          c.abs_omega += std::abs(committed[dofs[k]]);
          ++n;
        }
      c.abs_omega /= n;
      out.push_back(c);
    }
  return out;
}

std::vector<double> CosseratSolver::boundary_values(types::boundary_id id,
                                                    unsigned int component) const
{
  const IndexSet dofs = DoFTools::extract_boundary_dofs(
      dof_handler, fe.component_mask(FEValuesExtractors::Scalar(component)), {id});
  std::vector<double> values;
  for (const auto i : dofs)
    if (locally_owned.is_element(i))
      values.push_back(committed[i]);
  return values;
}

void CosseratSolver::write_fields(unsigned int step, double lambda)
{
  TimerOutput::Scope t(timer, "output");
  const std::string dir = settings.output.directory;
  DataOut<2> data_out;
  data_out.attach_dof_handler(dof_handler);
  std::vector<std::string> names = {"displacement", "displacement", "omega"};
  std::vector<DataComponentInterpretation::DataComponentInterpretation> kind = {
      DataComponentInterpretation::component_is_part_of_vector,
      DataComponentInterpretation::component_is_part_of_vector,
      DataComponentInterpretation::component_is_scalar};
  data_out.add_data_vector(committed, names, DataOut<2>::type_dof_data, kind);

  // cell averages of the quadrature-point quantities
  const unsigned int n_cells = triangulation.n_active_cells();
  const char* cell_names[] = {"T11",
                              "T22",
                              "T33",
                              "T12",
                              "T21",
                              "M31",
                              "M32",
                              "void_ratio",
                              "accumulated_deviatoric_strain",
                              "continuum_rotation",
                              "relative_rotation",
                              "mpi_rank"};
  std::vector<Vector<float>> cell_data(12, Vector<float>(n_cells));
  const QGauss<2> quadrature(fe.degree + 1);
  FEValues<2> fe_values(fe, quadrature, update_values | update_gradients);
  std::vector<std::vector<Tensor<1, 2>>> grads(quadrature.size(),
                                               std::vector<Tensor<1, 2>>(3));
  std::vector<Vector<double>> values(quadrature.size(), Vector<double>(3));
  const float rank = Utilities::MPI::this_mpi_process(comm);
  for (const auto& cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const unsigned int index = cell->active_cell_index();
      fe_values.reinit(cell);
      fe_values.get_function_gradients(committed, grads);
      fe_values.get_function_values(committed, values);
      const auto data = history.get_data(cell);
      const double inv = 1.0 / data.size();
      for (unsigned int q = 0; q < data.size(); ++q)
      {
        const auto s = generalized_stress(data[q]->committed);
        for (unsigned int i = 0; i < n_generalized; ++i)
          cell_data[i][index] += inv * s[i];
        cell_data[7][index] += inv * data[q]->committed.void_ratio;
        cell_data[8][index] += inv * data[q]->committed.accumulated_deviatoric_strain;
        const double continuum = 0.5 * (grads[q][1][0] - grads[q][0][1]);
        cell_data[9][index] += inv * continuum;
        cell_data[10][index] += inv * (values[q][2] - continuum);
      }
      cell_data[11][index] = rank;
    }
  for (unsigned int i = 0; i < 12; ++i)
    data_out.add_data_vector(cell_data[i], cell_names[i], DataOut<2>::type_cell_data);
  data_out.build_patches();
  const std::string name =
      data_out.write_vtu_with_pvtu_record(dir + "/", "solution", step, comm, 5, 0);
  pvd_records.emplace_back(lambda, name);
  if (Utilities::MPI::this_mpi_process(comm) == 0)
  {
    std::ofstream pvd(dir + "/solution.pvd");
    DataOutBase::write_pvd_record(pvd, pvd_records);
  }
}

double CosseratSolver::time_one_assembly()
{
  if (!is_setup)
    setup();
  make_constraints(0.0, false);
  MPI_Barrier(comm);
  const auto t0 = std::chrono::steady_clock::now();
  assemble(true);
  MPI_Barrier(comm);
  return seconds_since(t0);
}

double CosseratSolver::time_one_solve(unsigned int& iterations)
{
  // a solve of the first Newton iteration of a small load step
  make_constraints(std::min(1.0, settings.steps.initial_increment), true);
  assemble(true);
  MPI_Barrier(comm);
  const auto t0 = std::chrono::steady_clock::now();
  iterations = solve_linear(true);
  MPI_Barrier(comm);
  return seconds_since(t0);
}

int CosseratSolver::run(const std::string& used_parameters_text)
{
  namespace fs = std::filesystem;
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  const std::string dir = settings.output.directory;
  if (root)
  {
    fs::create_directories(dir);
    std::ofstream(dir + "/used_parameters.prm") << used_parameters_text;
  }
  MPI_Barrier(comm);
  const auto t_start = std::chrono::steady_clock::now();
  setup();
  pcout << "cosserat: " << triangulation.n_global_active_cells() << " cells, "
        << dof_handler.n_dofs() << " DoFs, " << Utilities::MPI::n_mpi_processes(comm)
        << " MPI rank(s), linear solver " << settings.linear.type << "\n";

  std::ofstream response_csv, steps_csv;
  if (root)
  {
    response_csv.open(dir + "/response.csv");
    response_csv << problem.response_header() << "\n" << std::setprecision(10);
    steps_csv.open(dir + "/steps.csv");
    steps_csv << "step,lambda,increment,newton_iterations,force_residual,moment_residual,"
                 "cutbacks,wall_time\n"
              << std::setprecision(8);
  }
  auto write_response = [&](double lambda, unsigned int step)
  {
    const auto row = problem.response_row(response(lambda, step));
    if (root)
    {
      for (std::size_t i = 0; i < row.size(); ++i)
        response_csv << (i ? "," : "") << row[i];
      response_csv << "\n" << std::flush;
    }
  };
  write_response(0.0, 0);
  write_fields(0, 0.0);

  const auto& sp = settings.steps;
  double lambda = 0, increment = sp.initial_increment;
  unsigned int step = 0, cutbacks_in_row = 0, total_cutbacks = 0;
  int status = 0;
  bool fields_current = true;
  while (lambda < 1.0 - 1e-12)
  {
    increment = std::min(increment, 1.0 - lambda);
    const auto t_step = std::chrono::steady_clock::now();
    pcout << "  step " << step + 1 << ": load " << lambda << " -> " << lambda + increment
          << " (" << problem.progress_text(lambda + increment) << ")\n";
    NewtonOutcome outcome = solve_step(lambda, lambda + increment);
    if (!outcome.converged)
    {
      revert();
      ++cutbacks_in_row;
      ++total_cutbacks;
      const double factor = std::min(sp.cutback_factor, outcome.material_factor);
      const double next = increment * factor;
      pcout << "    cut back (" << outcome.reason << "): increment " << increment
            << " -> " << next << "\n";
      if (next < sp.minimum_increment || cutbacks_in_row > sp.max_cutbacks)
      {
        pcout << "cosserat: stopped at step " << step + 1 << ", load " << lambda << " ("
              << problem.progress_text(lambda) << "): " << outcome.reason << "; "
              << (next < sp.minimum_increment
                      ? "the increment would fall below the minimum "
                      : "too many cutbacks in a row ")
              << "(Step control/Minimum increment = " << sp.minimum_increment
              << ", Maximum cutbacks = " << sp.max_cutbacks
              << "). The output holds the last converged step.\n";
        status = 3;
        break;
      }
      increment = next;
      continue;
    }
    commit();
    lambda += increment;
    ++step;
    log.push_back(outcome);
    const double elapsed = seconds_since(t_start);
    const double remaining = elapsed / lambda * (1.0 - lambda);
    pcout << "  step " << std::setw(4) << step << "  " << problem.progress_text(lambda)
          << "  iterations " << outcome.iterations << "  residual " << std::scientific
          << std::setprecision(2) << outcome.force_residual << std::defaultfloat
          << "  elapsed " << std::fixed << std::setprecision(1) << elapsed
          << " s  remaining ~" << remaining << " s" << std::defaultfloat
          << std::setprecision(6) << "\n";
    write_response(lambda, step);
    if (root)
      steps_csv << step << "," << lambda << "," << increment << "," << outcome.iterations
                << "," << outcome.force_residual << "," << outcome.moment_residual << ","
                << cutbacks_in_row << "," << seconds_since(t_step) << "\n"
                << std::flush;
    fields_current = false;
    if (settings.output.every > 0 && step % settings.output.every == 0)
    {
      write_fields(step, lambda);
      fields_current = true;
    }
    cutbacks_in_row = 0;
    if (outcome.iterations <= sp.growth_iterations)
      increment = std::min(increment * sp.growth_factor, sp.maximum_increment);
  }
  if (!fields_current)
    write_fields(step, lambda);
  if (root)
  {
    response_csv.close();
    if (settings.output.plot)
    {
      const std::string gp = dir + "/response.gp";
      std::ofstream(gp) << problem.plot_script(dir + "/response.csv",
                                               dir + "/response.png");
      if (std::system("command -v gnuplot >/dev/null 2>&1") == 0 &&
          std::system(("gnuplot '" + gp + "' 2>/dev/null").c_str()) != 0)
        pcout << "cosserat: gnuplot failed on " << gp << "\n";
    }
  }
  pcout << "cosserat: " << step << " steps, " << total_cutbacks << " cutbacks, "
        << std::fixed << std::setprecision(1) << seconds_since(t_start) << " s\n"
        << std::defaultfloat;
  timer.print_summary();
  pcout << "Results in " << dir << "/: solution.pvd (open in ParaView), response.csv, "
        << "response.png, steps.csv, used_parameters.prm\n";
  return status;
}
} // namespace cosserat::solver
