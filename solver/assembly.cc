// Assembly of the bordered Newton system with deal.II's mesh_loop: the cell
// kernel (element/cell_kernel.h) as the cell worker, the pressures as the
// boundary worker, and the distribution into the residual, the tangent, the
// load direction and the path gradient as the copier. The copier runs in
// the order of the cells whatever the number of threads, so every sum is the
// same as in a plain loop.
#include "element/abaqus_uel.h"
#include "element/cell_kernel.h"
#include "element/generalized_strain.h"
#include "solver/cosserat_solver.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/filtered_iterator.h>
#include <deal.II/meshworker/mesh_loop.h>

#include <cmath>
#include <limits>

namespace cosserat::solver
{
using namespace dealii;

material::StatusSummary CosseratSolver::assemble(element::CellMode mode)
{
  TimerOutput::Scope t(timer, "assembly");
  const bool with_matrix = mode == element::CellMode::newton;
  if (with_matrix)
  {
    ++assemblies;
    matrix = 0;
    load_direction = 0;
    path_gradient = 0;
  }
  rhs = 0;
  f_int = 0;

  const QGauss<1> face_quadrature(fe.degree + 1);
  const unsigned int n = fe.n_dofs_per_cell();
  element::ScratchData sample_scratch(fe, quadrature_, face_quadrature);
  const element::CopyData sample_copy(n);
  element::CellKernelSettings kernel;
  kernel.bbar = settings.discretization.bbar;
  kernel.freeze_substeps = settings.newton.freeze_substeps;
  kernel.time = lambda_committed;
  kernel.time_increment = lambda_trial - lambda_committed;
  kernel.increment = current_step_ + 1;
  const auto pressures = problem_.pressure_conditions();
  material::StatusSummary status;
  double path = 0;

  using Iterator = decltype(dof_handler_.begin_active());
  auto cell_worker =
      [&](const Iterator& cell, element::ScratchData& scratch, element::CopyData& copy)
  {
    cell->get_dof_indices(copy.dofs);
    scratch.du.resize(n);
    for (unsigned int k = 0; k < n; ++k)
      scratch.du[k] = solution_[copy.dofs[k]] - committed[copy.dofs[k]];
    if (settings.uel)
    {
      // a user element gets the total DoFs as well
      std::vector<double> u(n);
      for (unsigned int k = 0; k < n; ++k)
        u[k] = solution_[copy.dofs[k]];
      element::assemble_cell_uel(cell, u, scratch.du, *settings.uel,
                                 history.get_data(cell), mode, kernel, scratch, copy);
    }
    else
      element::assemble_cell(cell, scratch.du, *settings.laws[cell->material_id()],
                             history.get_data(cell), mode, kernel, scratch, copy);
  };
  // pressures: traction -p n on the displacement components, and their
  // secant slope in lambda like the prescribed values'
  auto boundary_worker = [&](const Iterator& cell, const unsigned int face,
                             element::ScratchData& scratch, element::CopyData& copy)
  {
    std::vector<element::FacePressure> face_pressures;
    for (const auto& pc : pressures)
      if (cell->face(face)->boundary_id() == pc.boundary_id)
        face_pressures.push_back(
            {face, pc.pressure(lambda_trial),
             (pc.pressure(lambda_committed + load_step) - pc.pressure(lambda_committed)) /
                 load_step});
    if (!face_pressures.empty())
      element::assemble_pressures(cell, face_pressures, scratch, copy);
  };
  auto copier = [&](const element::CopyData& copy)
  {
    status.merge(copy.status);
    for (const double p : copy.path_terms)
      path += p;
    if (with_matrix)
    {
      constraints.distribute_local_to_global(copy.matrix, copy.rhs, copy.dofs, matrix,
                                             rhs);
      // f_lambda = dp/dlambda - K_fD du_D/dlambda
      direction_constraints.distribute_local_to_global(copy.load_slope, copy.dofs,
                                                       load_direction, copy.matrix);
      path_gradient.add(copy.dofs, copy.path_gradient);
    }
    else
      constraints.distribute_local_to_global(copy.rhs, copy.dofs, rhs);
    f_int.add(copy.dofs, copy.internal);
  };
  const auto own_cells = filter_iterators(dof_handler_.active_cell_iterators(),
                                          IteratorFilters::LocallyOwnedCell());
  MeshWorker::mesh_loop(own_cells, cell_worker, copier, sample_scratch, sample_copy,
                        MeshWorker::assemble_own_cells |
                            MeshWorker::assemble_boundary_faces,
                        boundary_worker);
  if (with_matrix)
  {
    matrix.compress(VectorOperation::add);
    load_direction.compress(VectorOperation::add);
    path_gradient.compress(VectorOperation::add);
  }
  rhs.compress(VectorOperation::add);
  f_int.compress(VectorOperation::add);

  assembled_path = Utilities::MPI::sum(path, comm);
  return element::gather_status(status, comm);
}

double CosseratSolver::active_zone_power() const
{
  // per point: the equivalent deviatoric strain increment and the power of
  // the trial stress on the step's increment
  const QGauss<1> face_quadrature(fe.degree + 1);
  element::ScratchData scratch(fe, quadrature_, face_quadrature);
  const unsigned int n = fe.n_dofs_per_cell();
  std::vector<types::global_dof_index> dofs(n);
  std::vector<double> du(n);
  std::vector<std::pair<double, double>> points; // (increment, power * JxW)
  for (const auto& cell : dof_handler_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      cell->get_dof_indices(dofs);
      for (unsigned int k = 0; k < n; ++k)
        du[k] = solution_[dofs[k]] - committed[dofs[k]];
      auto& fe_values = scratch.fe_values;
      fe_values.reinit(cell);
      if (settings.discretization.bbar)
        element::mean_gradients(fe_values, scratch.mean_grad);
      const auto data = history.get_data(cell);
      for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q)
      {
        element::strain_matrix(fe_values, q, scratch.mean_grad,
                               settings.discretization.bbar, scratch.B);
        const material::StrainIncrement dE = element::strain_increment(scratch.B, du);
        const auto T = data[q]->trial.generalized();
        double power = 0;
        for (unsigned int i = 0; i < material::n_generalized; ++i)
          power += T[i] * dE[i];
        points.emplace_back(material::equivalent_deviatoric_strain(dE),
                            power * fe_values.JxW(q));
      }
    }
  double largest = 0;
  for (const auto& p : points)
    largest = std::max(largest, p.first);
  largest = Utilities::MPI::max(largest, comm);
  double power = 0;
  for (const auto& p : points)
    if (p.first >= 0.5 * largest)
      power += p.second;
  return Utilities::MPI::sum(power, comm);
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
} // namespace cosserat::solver
