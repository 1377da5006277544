#include "postprocess/field_queries.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/trilinos_vector.h>

#include "element/generalized_strain.h"

#include <algorithm>
#include <map>

namespace cosserat::postprocess
{
using namespace dealii;

std::vector<std::array<double, 4>> boundary_profile(const SimulationView& view,
                                                    types::boundary_id id,
                                                    unsigned int coordinate)
{
  const auto& committed = view.solution();
  // vertices of the locally owned cells' faces on the boundary, once each
  std::map<types::global_dof_index, std::array<double, 4>> rows;
  for (const auto& cell : view.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const unsigned int f : cell->face_indices())
        if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == id)
          for (unsigned int v = 0; v < 2; ++v)
          {
            const auto face = cell->face(f);
            const types::global_dof_index key = face->vertex_dof_index(v, 0);
            rows[key] = {{face->vertex(v)[coordinate],
                          committed[face->vertex_dof_index(v, 0)],
                          committed[face->vertex_dof_index(v, 1)],
                          committed[face->vertex_dof_index(v, 2)]}};
          }
  std::vector<double> flat;
  for (const auto& [key, row] : rows)
  {
    flat.push_back(double(key));
    flat.insert(flat.end(), row.begin(), row.end());
  }
  const auto all = Utilities::MPI::all_gather(view.mpi_communicator(), flat);
  std::map<types::global_dof_index, std::array<double, 4>> merged;
  for (const auto& part : all)
    for (std::size_t k = 0; k + 4 < part.size(); k += 5)
      merged[types::global_dof_index(part[k])] = {
          {part[k + 1], part[k + 2], part[k + 3], part[k + 4]}};
  std::vector<std::array<double, 4>> out;
  for (const auto& [key, row] : merged)
    out.push_back(row);
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a[0] < b[0]; });
  return out;
}

std::vector<double> boundary_values(const SimulationView& view, types::boundary_id id,
                                    unsigned int component)
{
  const auto& dof_handler = view.dof_handler();
  const IndexSet dofs = DoFTools::extract_boundary_dofs(
      dof_handler,
      dof_handler.get_fe().component_mask(FEValuesExtractors::Scalar(component)), {id});
  const IndexSet& owned = dof_handler.locally_owned_dofs();
  std::vector<double> values;
  for (const auto i : dofs)
    if (owned.is_element(i))
      values.push_back(view.solution()[i]);
  return values;
}

dealii::Vector<float> cell_strain_increments(const SimulationView& view)
{
  const auto& dof_handler = view.dof_handler();
  IndexSet relevant;
  DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
  TrilinosWrappers::MPI::Vector du(dof_handler.locally_owned_dofs(), relevant,
                                   view.mpi_communicator());
  du = view.last_increment();
  const auto& fe = dof_handler.get_fe();
  FEValues<2> fe_values(fe, view.quadrature(),
                        update_values | update_gradients | update_JxW_values);
  element::StrainMatrix B;
  std::vector<Tensor<1, 2>> mean_grad;
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  std::vector<double> local(fe.n_dofs_per_cell());
  Vector<float> increment(view.triangulation().n_active_cells());
  for (const auto& cell : dof_handler.active_cell_iterators())
    if (!cell->is_artificial())
    {
      fe_values.reinit(cell);
      cell->get_dof_indices(dofs);
      for (unsigned int k = 0; k < dofs.size(); ++k)
        local[k] = du[dofs[k]];
      if (view.bbar())
        element::mean_gradients(fe_values, mean_grad);
      double sum = 0, area = 0;
      for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q)
      {
        element::strain_matrix(fe_values, q, mean_grad, view.bbar(), B);
        sum +=
            material::equivalent_deviatoric_strain(element::strain_increment(B, local)) *
            fe_values.JxW(q);
        area += fe_values.JxW(q);
      }
      increment[cell->active_cell_index()] = sum / area;
    }
  return increment;
}

dealii::Vector<float> cell_rotation_gradients(const SimulationView& view)
{
  const auto& dof_handler = view.dof_handler();
  FEValues<2> fe_values(dof_handler.get_fe(), view.quadrature(),
                        update_gradients | update_JxW_values);
  const FEValuesExtractors::Scalar omega(2);
  std::vector<Tensor<1, 2>> grads(view.quadrature().size());
  Vector<float> result(view.triangulation().n_active_cells());
  for (const auto& cell : dof_handler.active_cell_iterators())
    if (!cell->is_artificial())
    {
      fe_values.reinit(cell);
      fe_values[omega].get_function_gradients(view.solution(), grads);
      double sum = 0, area = 0;
      for (unsigned int q = 0; q < grads.size(); ++q)
      {
        sum += grads[q].norm() * fe_values.JxW(q);
        area += fe_values.JxW(q);
      }
      result[cell->active_cell_index()] = sum / area;
    }
  return result;
}

std::vector<material::State> local_states(const SimulationView& view)
{
  std::vector<material::State> states;
  for (const auto& cell : view.triangulation().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto& p : view.point_history(cell))
        states.push_back(p->committed);
  return states;
}

std::vector<CellSummary> cell_summaries(const SimulationView& view)
{
  std::vector<CellSummary> out;
  const auto& fe = view.dof_handler().get_fe();
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  for (const auto& cell : view.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
    {
      CellSummary c{cell->center(), cell->material_id(), 0.0, 0.0};
      const auto data = view.point_history(cell);
      for (const auto& p : data)
        c.deviatoric_strain += p->committed.accumulated_deviatoric_strain / data.size();
      cell->get_dof_indices(dofs);
      unsigned int n = 0;
      for (unsigned int k = 0; k < dofs.size(); ++k)
        if (fe.system_to_component_index(k).first == 2)
        {
          c.abs_omega += std::abs(view.solution()[dofs[k]]);
          ++n;
        }
      c.abs_omega /= n;
      out.push_back(c);
    }
  return out;
}
} // namespace cosserat::postprocess
