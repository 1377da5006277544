#pragma once
/**
 * @file
 * The cell kernel of the weak form, eq. 5.2 (no inertia, body forces or
 * couples): for one cell, the internal forces B^T sigma, the consistent
 * tangent B^T K B of the material point, the path measure (the integral of
 * the equivalent deviatoric strain increment) with its gradient, and the
 * pressure loads on the cell's boundary faces with their derivative in the
 * load factor.
 *
 * The split follows step-44's assemble_system_one_cell: ScratchData holds the
 * FEValues and work arrays a thread reuses, CopyData what one cell gives to
 * the global objects, so the kernel is ready for WorkStream or
 * MeshWorker::mesh_loop. The solver (solver/assembly.cc) loops over the
 * cells and distributes CopyData into the global system.
 */

#include "element/generalized_strain.h"
#include "element/point_history.h"
#include "material/material_point.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::element
{
/// What the kernel (and the assembly) computes.
enum class CellMode
{
  newton,          ///< residual, tangent, path gradient
  residual,        ///< residual only
  committed_forces ///< internal forces of the committed stresses, no integration
};

/// Settings of the kernel that hold for the whole assembly.
struct CellKernelSettings
{
  bool bbar = true;            ///< selective reduced integration, eq. 5.6
  bool freeze_substeps = true; ///< keep the law's substep count within a step
  /// Pseudo time of the step for the material points (material::PointContext):
  /// the load factor at its start and its trial increment.
  double time = 0.0, time_increment = 1.0;
  /// 1-based number of the step being solved (Abaqus' KINC).
  unsigned int increment = 1;
};

/// A pressure on one face: value at the trial load factor and its secant
/// slope in the load factor [kPa, kPa per unit load factor].
struct FacePressure
{
  unsigned int face = 0;
  double pressure = 0;
  double slope = 0;
};

/// Reusable per-thread objects.
struct ScratchData
{
  ScratchData(const dealii::FiniteElement<2>& fe, const dealii::Quadrature<2>& quadrature,
              const dealii::Quadrature<1>& face_quadrature);
  ScratchData(const ScratchData& other);

  dealii::FEValues<2> fe_values;
  dealii::FEFaceValues<2> fe_face_values;
  std::vector<dealii::Tensor<1, 2>> mean_grad;
  StrainMatrix B;
  /// K * B_l for one point and each local DoF l.
  std::vector<std::array<double, material::n_generalized>> KB;
  /// Local DoF increments (trial minus committed) of the cell.
  std::vector<double> du;
};

/**
 * The status of all ranks of @p comm (collective): the worst status, the
 * smallest step factor, the number of unreliable points, and as message
 * where the reported point is and why, e.g. "element 12, point 3 at
 * (1.5, 2.25): the UMAT returned ..." (point 0: the element as a whole, a
 * UEL's), from the rank that holds it (material::StatusSummary::merge).
 */
material::StatusSummary gather_status(const material::StatusSummary& local,
                                      MPI_Comm comm);

/// One cell's contribution.
struct CopyData
{
  explicit CopyData(unsigned int dofs_per_cell = 0);
  void reset();

  dealii::FullMatrix<double> matrix;    ///< B^T K B
  dealii::Vector<double> rhs;           ///< -(internal force) + pressure loads
  dealii::Vector<double> internal;      ///< B^T sigma
  dealii::Vector<double> load_slope;    ///< d(pressure loads)/d(lambda)
  dealii::Vector<double> path_gradient; ///< d(path)/d(local DoF increments)
  std::vector<dealii::types::global_dof_index> dofs;
  /// Path measure of each quadrature point (added one by one by the host,
  /// so the global sum keeps the order of a plain loop).
  std::vector<double> path_terms;
  material::StatusSummary status;
};

/**
 * Integrate the material points of @p cell for the local DoF increments
 * @p du (trial minus committed) and fill @p copy (dofs must be set).
 * The trial states of @p points are updated (not in committed_forces mode).
 */
void assemble_cell(const dealii::DoFHandler<2>::active_cell_iterator& cell,
                   const std::vector<double>& du, const material::MaterialLaw& law,
                   const std::vector<std::shared_ptr<PointHistory>>& points,
                   CellMode mode, const CellKernelSettings& settings,
                   ScratchData& scratch, CopyData& copy);

/// Add the path measure of one point, the equivalent deviatoric strain
/// increment of @p dE times the weight @p w, to copy.path_terms and, if
/// @p with_gradient, its derivative in the local DoFs (through @p B) to
/// copy.path_gradient.
void add_path_measure(const StrainMatrix& B, const material::StrainIncrement& dE,
                      double w, bool with_gradient, CopyData& copy);

/// Add the pressure loads -p n on the displacement components of the faces
/// in @p pressures to copy.rhs, and their slopes to copy.load_slope.
void assemble_pressures(const dealii::DoFHandler<2>::active_cell_iterator& cell,
                        const std::vector<FacePressure>& pressures, ScratchData& scratch,
                        CopyData& copy);
} // namespace cosserat::element
