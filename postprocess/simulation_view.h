#pragma once
/**
 * @file
 * What a postprocessor sees of the simulation after a converged step, in the
 * manner of ASPECT's SimulatorAccess: read-only access to the mesh, the
 * committed solution and its last increment, the quadrature-point history,
 * the laws, the problem and the statistics of the step. The solver
 * implements it; postprocessors depend on this interface only, so a new
 * output is one file in postprocess/.
 */

#include "element/point_history.h"
#include "material/material_point.h"
#include "problems/problem.h"

#include <deal.II/base/quadrature.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/lac/trilinos_vector.h>

#include <memory>
#include <string>
#include <vector>

namespace cosserat::postprocess
{
/// Statistics of the last converged step (or of the initial state, step 0).
struct StepStatistics
{
  unsigned int step = 0;
  double lambda = 0;           ///< committed load factor
  double generalized_load = 0; ///< P of the committed state
  bool path_control = false;   ///< the step was an arc-length step
  /// Delta lambda of a load step, or the path increment tau of an arc-length
  /// step [mm^2].
  double increment = 0;
  unsigned int newton_iterations = 0; ///< linear solves of the converged attempt
  unsigned int line_search_halvings = 0;
  unsigned int linear_iterations = 0;
  double force_residual = 0, moment_residual = 0;
  unsigned int cutbacks = 0; ///< failed attempts before this step converged
  /// Newton iterations spent in the failed attempts of this step.
  unsigned int failed_iterations = 0;
  /// Material points whose end state was returned unreliable (not checked
  /// for accuracy) in the converged attempt, over all ranks.
  unsigned int unreliable_points = 0;
  double wall_time = 0;  ///< of this step with its failed attempts [s]
  double path_total = 0; ///< accumulated path measure [mm^2]
};

/// Read-only access to the simulation (implemented by the solver).
class SimulationView
{
public:
  virtual ~SimulationView() = default;

  virtual MPI_Comm mpi_communicator() const = 0;
  virtual const problems::Problem& problem() const = 0;
  /// The run's output directory.
  virtual const std::string& output_directory() const = 0;
  /// Output/Plot: whether figures are wanted.
  virtual bool plots_wanted() const = 0;

  virtual const dealii::parallel::distributed::Triangulation<2>&
  triangulation() const = 0;
  virtual const dealii::DoFHandler<2>& dof_handler() const = 0;
  /// The quadrature of the history (one PointHistory per point and cell).
  virtual const dealii::Quadrature<2>& quadrature() const = 0;
  /// Committed solution (u1, u2, omega), with ghost values.
  virtual const dealii::TrilinosWrappers::MPI::Vector& solution() const = 0;
  /// Increment of the solution over the last converged step (owned values;
  /// zero at step 0 and right after a mesh refinement).
  virtual const dealii::TrilinosWrappers::MPI::Vector& last_increment() const = 0;
  /// History of the quadrature points of a locally owned cell.
  virtual std::vector<std::shared_ptr<const element::PointHistory>>
  point_history(const dealii::Triangulation<2>::cell_iterator& cell) const = 0;
  /// Number of materials and the law of each (by material id).
  virtual unsigned int n_materials() const = 0;
  virtual const material::MaterialLaw& law(unsigned int material_id) const = 0;
  /// Whether the selective reduced integration of eq. 5.6 is used.
  virtual bool bbar() const = 0;

  /// The step just converged.
  virtual const StepStatistics& statistics() const = 0;
  /// Reactions, mean boundary values and areas of the committed state
  /// (computed once per step; collective data, the same on every rank).
  virtual const problems::ResponseData& response() const = 0;
};
} // namespace cosserat::postprocess
