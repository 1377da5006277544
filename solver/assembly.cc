// Assembly of the bordered Newton system: the cell kernel of eq. 5.2 with
// the material point's consistent tangent (B^T sigma, B^T K B), pressures,
// the derivative of the loads with respect to the load factor, and the
// path measure with its gradient.
#include "element/generalized_strain.h"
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
  FEValues<2> fe_values(fe, quadrature,
                        update_values | update_gradients | update_JxW_values |
                            update_quadrature_points);
  FEFaceValues<2> fe_face(fe, face_quadrature,
                          update_values | update_normal_vectors | update_JxW_values);
  const unsigned int n = fe.n_dofs_per_cell();
  FullMatrix<double> cell_matrix(n, n);
  Vector<double> cell_rhs(n), cell_fint(n), cell_fdir(n), cell_path(n);
  std::vector<types::global_dof_index> dofs(n);
  std::vector<double> du(n);
  std::vector<Tensor<1, 2>> mean_grad;
  element::StrainMatrix B;
  std::array<std::array<double, n_generalized>, 64> KB; // K * B_l for one point, n <= 64
  AssertThrow(n <= 64, ExcMessage("too many DoFs per cell"));

  const auto pressures = problem.pressure_conditions();
  const bool freeze = settings.newton.freeze_substeps;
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
    cell_fdir = 0;
    cell_path = 0;

    for (unsigned int q = 0; q < quadrature.size(); ++q)
    {
      element::strain_matrix(fe_values, q, mean_grad, settings.discretization.bbar, B);
      const double w = fe_values.JxW(q);
      element::PointHistory& point = *data[q];
      material::Tangent K;
      if (mode != AssemblyMode::committed_forces)
      {
        const material::StrainIncrement dE = element::strain_increment(B, du);
        const auto result = law.integrate_with_substeps(point.committed, dE, point.trial,
                                                        with_matrix ? &K : nullptr,
                                                        freeze ? point.substeps : 0u);
        if (result.ok())
        {
          if (freeze)
            point.substeps = result.n_substeps;
        }
        else
        {
          if (status.material_ok || result.step_factor < status.material_factor)
            status.reason = result.message;
          status.material_ok = false;
          status.material_factor = std::min(status.material_factor, result.step_factor);
        }
        // path measure: the equivalent deviatoric strain increment
        status.path += material::equivalent_deviatoric_strain(dE) * w;
        if (with_matrix)
        {
          const auto g = material::equivalent_deviatoric_strain_gradient(dE);
          for (unsigned int k = 0; k < n; ++k)
          {
            double s = 0;
            for (unsigned int i = 0; i < n_generalized; ++i)
              s += B[k][i] * g[i];
            cell_path(k) += s * w;
          }
        }
      }
      const auto sigma =
          (mode == AssemblyMode::committed_forces ? point.committed : point.trial)
              .generalized();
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

    // pressures: traction -p n on the displacement components, and their
    // secant slope in lambda like the prescribed values'
    for (const unsigned int f : cell->face_indices())
      if (cell->face(f)->at_boundary())
        for (const auto& pc : pressures)
          if (cell->face(f)->boundary_id() == pc.boundary_id)
          {
            fe_face.reinit(cell, f);
            const double p = pc.pressure(lambda_trial);
            const double dp = (pc.pressure(lambda_committed + load_step) -
                               pc.pressure(lambda_committed)) /
                              load_step;
            for (unsigned int q = 0; q < face_quadrature.size(); ++q)
              for (unsigned int k = 0; k < n; ++k)
              {
                const unsigned int c = fe.system_to_component_index(k).first;
                if (c < 2)
                {
                  const double traction = fe_face.normal_vector(q)[c] *
                                          fe_face.shape_value_component(k, q, c) *
                                          fe_face.JxW(q);
                  cell_rhs(k) -= p * traction;
                  cell_fdir(k) -= dp * traction;
                }
              }
          }

    if (with_matrix)
    {
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix, rhs);
      // f_lambda = dp/dlambda - K_fD du_D/dlambda
      direction_constraints.distribute_local_to_global(cell_fdir, dofs, load_direction,
                                                       cell_matrix);
      path_gradient.add(dofs, cell_path);
    }
    else
      constraints.distribute_local_to_global(cell_rhs, dofs, rhs);
    f_int.add(dofs, cell_fint);
  }
  if (with_matrix)
  {
    matrix.compress(VectorOperation::add);
    load_direction.compress(VectorOperation::add);
    path_gradient.compress(VectorOperation::add);
  }
  rhs.compress(VectorOperation::add);
  f_int.compress(VectorOperation::add);

  status.material_ok = Utilities::MPI::min(status.material_ok ? 1 : 0, comm) == 1;
  status.material_factor = Utilities::MPI::min(status.material_factor, comm);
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
