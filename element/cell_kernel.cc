// The cell kernel of eq. 5.2 with the material point's consistent tangent.
#include "element/cell_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace cosserat::element
{
using namespace dealii;
using material::n_generalized;

ScratchData::ScratchData(const FiniteElement<2>& fe, const Quadrature<2>& quadrature,
                         const Quadrature<1>& face_quadrature)
    : fe_values(fe, quadrature,
                update_values | update_gradients | update_JxW_values |
                    update_quadrature_points),
      fe_face_values(fe, face_quadrature,
                     update_values | update_normal_vectors | update_JxW_values),
      KB(fe.n_dofs_per_cell())
{
}

ScratchData::ScratchData(const ScratchData& other)
    : ScratchData(other.fe_values.get_fe(), other.fe_values.get_quadrature(),
                  other.fe_face_values.get_quadrature())
{
}

material::StatusSummary gather_status(const material::StatusSummary& local, MPI_Comm comm)
{
  material::StatusSummary global;
  global.status = material::Status(Utilities::MPI::max(int(local.status), comm));
  global.step_factor = Utilities::MPI::min(local.step_factor, comm);
  global.n_unreliable = Utilities::MPI::sum(local.n_unreliable, comm);
  if (global.status == material::Status::success)
    return global;
  // the rank of the reported point tells the others: the smallest factor
  // and the lowest element among equal ones, or the lowest unreliable element
  const bool reports = local.status == global.status;
  const double factor =
      reports && global.status == material::Status::failure ? local.step_factor : 1e300;
  const unsigned int element =
      reports ? local.element : std::numeric_limits<unsigned int>::max();
  const auto all = Utilities::MPI::all_gather(comm, std::make_pair(factor, element));
  unsigned int owner = 0;
  for (unsigned int r = 1; r < all.size(); ++r)
    if (all[r] < all[owner])
      owner = r;
  global.message = Utilities::MPI::broadcast(comm, local.describe(), owner);
  return global;
}

CopyData::CopyData(unsigned int n)
    : matrix(n, n), rhs(n), internal(n), load_slope(n), path_gradient(n), dofs(n)
{
}

void CopyData::reset()
{
  matrix = 0;
  rhs = 0;
  internal = 0;
  load_slope = 0;
  path_gradient = 0;
  path_terms.clear();
  status = material::StatusSummary{};
}

void add_path_measure(const StrainMatrix& B, const material::StrainIncrement& dE,
                      double w, bool with_gradient, CopyData& copy)
{
  // the equivalent deviatoric strain increment
  copy.path_terms.push_back(material::equivalent_deviatoric_strain(dE) * w);
  if (!with_gradient)
    return;
  const auto g = material::equivalent_deviatoric_strain_gradient(dE);
  for (unsigned int k = 0; k < B.size(); ++k)
  {
    double s = 0;
    for (unsigned int i = 0; i < n_generalized; ++i)
      s += B[k][i] * g[i];
    copy.path_gradient(k) += s * w;
  }
}

void assemble_cell(const DoFHandler<2>::active_cell_iterator& cell,
                   const std::vector<double>& du, const material::MaterialLaw& law,
                   const std::vector<std::shared_ptr<PointHistory>>& points,
                   CellMode mode, const CellKernelSettings& settings,
                   ScratchData& scratch, CopyData& copy)
{
  const bool with_matrix = mode == CellMode::newton;
  FEValues<2>& fe_values = scratch.fe_values;
  fe_values.reinit(cell);
  const unsigned int n = fe_values.get_fe().n_dofs_per_cell();
  StrainMatrix& B = scratch.B;
  auto& KB = scratch.KB;
  copy.reset();
  if (settings.bbar)
    mean_gradients(fe_values, scratch.mean_grad);

  for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q)
  {
    strain_matrix(fe_values, q, scratch.mean_grad, settings.bbar, B);
    const double w = fe_values.JxW(q);
    PointHistory& point = *points[q];
    material::Tangent K;
    if (mode != CellMode::committed_forces)
    {
      const material::StrainIncrement dE = strain_increment(B, du);
      material::PointContext where;
      where.element = static_cast<unsigned int>(cell->global_active_cell_index() + 1);
      where.point = q + 1;
      const Point<2>& xq = fe_values.quadrature_point(q);
      where.coordinates = {{xq[0], xq[1], 0.0}};
      where.characteristic_length = std::sqrt(cell->measure());
      where.time = settings.time;
      where.time_increment = settings.time_increment;
      where.increment = settings.increment;
      const auto result = law.integrate_at(
          where, point.committed, dE, point.trial, with_matrix ? &K : nullptr,
          settings.freeze_substeps ? point.substeps : 0u);
      if (result.ok() && settings.freeze_substeps)
        point.substeps = result.n_substeps;
      copy.status.add(result, where);
      add_path_measure(B, dE, w, with_matrix, copy);
    }
    const auto sigma =
        (mode == CellMode::committed_forces ? point.committed : point.trial)
            .generalized();
    for (unsigned int k = 0; k < n; ++k)
    {
      double s = 0;
      for (unsigned int i = 0; i < n_generalized; ++i)
        s += B[k][i] * sigma[i];
      copy.internal(k) += s * w;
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
          copy.matrix(k, l) += s * w;
        }
    }
  }
  for (unsigned int k = 0; k < n; ++k)
    copy.rhs(k) = -copy.internal(k);
}

void assemble_pressures(const DoFHandler<2>::active_cell_iterator& cell,
                        const std::vector<FacePressure>& pressures, ScratchData& scratch,
                        CopyData& copy)
{
  FEFaceValues<2>& fe_face = scratch.fe_face_values;
  const FiniteElement<2>& fe = fe_face.get_fe();
  const unsigned int n = fe.n_dofs_per_cell();
  for (const FacePressure& fp : pressures)
  {
    fe_face.reinit(cell, fp.face);
    for (unsigned int q = 0; q < fe_face.n_quadrature_points; ++q)
      for (unsigned int k = 0; k < n; ++k)
      {
        const unsigned int c = fe.system_to_component_index(k).first;
        if (c < 2)
        {
          const double traction = fe_face.normal_vector(q)[c] *
                                  fe_face.shape_value_component(k, q, c) * fe_face.JxW(q);
          copy.rhs(k) -= fp.pressure * traction;
          copy.load_slope(k) -= fp.slope * traction;
        }
      }
  }
}
} // namespace cosserat::element
