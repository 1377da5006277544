// Assembly of the bordered Newton system: the loop over the cells, the cell
// kernel (element/cell_kernel.h) and the distribution into the residual,
// the tangent, the load direction and the path gradient.
#include "element/abaqus_uel.h"
#include "element/cell_kernel.h"
#include "solver/cosserat_solver.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <cmath>

namespace cosserat::solver
{
using namespace dealii;
using material::n_generalized;

CosseratSolver::AssemblyStatus CosseratSolver::assemble(AssemblyMode mode)
{
  TimerOutput::Scope t(timer, "assembly");
  const bool with_matrix = mode == AssemblyMode::newton;
  if (with_matrix)
  {
    matrix = 0;
    load_direction = 0;
    path_gradient = 0;
  }
  rhs = 0;
  f_int = 0;

  const QGauss<2> quadrature(fe.degree + 1);
  const QGauss<1> face_quadrature(fe.degree + 1);
  element::ScratchData scratch(fe, quadrature, face_quadrature);
  const unsigned int n = fe.n_dofs_per_cell();
  element::CopyData copy(n);
  std::vector<double> du(n), u(settings.uel ? n : 0);
  const element::CellMode cell_mode =
      mode == AssemblyMode::newton     ? element::CellMode::newton
      : mode == AssemblyMode::residual ? element::CellMode::residual
                                       : element::CellMode::committed_forces;
  element::CellKernelSettings kernel;
  kernel.bbar = settings.discretization.bbar;
  kernel.freeze_substeps = settings.newton.freeze_substeps;
  kernel.time = lambda_committed;
  kernel.time_increment = lambda_trial - lambda_committed;
  kernel.increment = progress.step + 1;

  const auto pressures = problem.pressure_conditions();
  std::vector<element::FacePressure> face_pressures;
  AssemblyStatus status;
  element::CellStatus material;

  for (const auto& cell : dof_handler.active_cell_iterators())
  {
    if (!cell->is_locally_owned())
      continue;
    cell->get_dof_indices(copy.dofs);
    for (unsigned int k = 0; k < n; ++k)
      du[k] = solution[copy.dofs[k]] - committed[copy.dofs[k]];
    if (settings.uel)
    {
      for (unsigned int k = 0; k < n; ++k)
        u[k] = solution[copy.dofs[k]];
      element::assemble_cell_uel(cell, u, du, *settings.uel, history.get_data(cell),
                                 cell_mode, kernel, scratch, copy);
    }
    else
      element::assemble_cell(cell, du, *settings.laws[cell->material_id()],
                             history.get_data(cell), cell_mode, kernel, scratch, copy);
    material.merge(copy.status);
    for (const double p : copy.path_terms)
      status.path += p;

    // pressures: traction -p n on the displacement components, and their
    // secant slope in lambda like the prescribed values'
    face_pressures.clear();
    for (const unsigned int f : cell->face_indices())
      if (cell->face(f)->at_boundary())
        for (const auto& pc : pressures)
          if (cell->face(f)->boundary_id() == pc.boundary_id)
            face_pressures.push_back({f, pc.pressure(lambda_trial),
                                      (pc.pressure(lambda_committed + load_step) -
                                       pc.pressure(lambda_committed)) /
                                          load_step});
    if (!face_pressures.empty())
      element::assemble_pressures(cell, face_pressures, scratch, copy);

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
  }
  if (with_matrix)
  {
    matrix.compress(VectorOperation::add);
    load_direction.compress(VectorOperation::add);
    path_gradient.compress(VectorOperation::add);
  }
  rhs.compress(VectorOperation::add);
  f_int.compress(VectorOperation::add);

  status.material_ok = Utilities::MPI::min(material.material_ok ? 1 : 0, comm) == 1;
  status.step_factor = Utilities::MPI::min(material.step_factor, comm);
  if (!status.material_ok)
    status.reason = element::describe_failure(material, comm);
  status.n_unreliable = Utilities::MPI::sum(material.n_unreliable, comm);
  status.path = Utilities::MPI::sum(status.path, comm);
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
} // namespace cosserat::solver
