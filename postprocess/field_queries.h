#pragma once
/**
 * @file
 * Queries of the committed fields through a SimulationView: profiles along a
 * boundary, boundary values, the states of the points, per-cell summaries.
 * Used by the postprocessors, the tests and the benchmarks.
 */

#include "postprocess/simulation_view.h"

#include <deal.II/lac/vector.h>

#include <array>
#include <vector>

namespace cosserat::postprocess
{
/// Nodal (coordinate, u1, u2, omega) of the committed solution at the
/// vertices on boundary @p id, ordered by the coordinate (0: x, 1: y), on
/// every rank (collective).
std::vector<std::array<double, 4>> boundary_profile(const SimulationView& view,
                                                    dealii::types::boundary_id id,
                                                    unsigned int coordinate);

/// Values of the committed solution at the locally owned DoFs of one
/// component on one boundary.
std::vector<double> boundary_values(const SimulationView& view,
                                    dealii::types::boundary_id id,
                                    unsigned int component);

/// Committed states of all locally owned quadrature points.
std::vector<material::State> local_states(const SimulationView& view);

/// Per active cell that is not artificial (owned and ghost cells), indexed
/// by active_cell_index: the cell average of the equivalent deviatoric
/// strain increment sqrt(2/3)|dev sym dE| of the last converged step
/// (collective).
dealii::Vector<float> cell_strain_increments(const SimulationView& view);

/// Per cell as above: the cell average of |grad omega| of the committed
/// solution [rad/mm] (collective).
dealii::Vector<float> cell_rotation_gradients(const SimulationView& view);

/// Per locally owned cell: centre, material id, mean accumulated deviatoric
/// strain and mean |omega| of the committed state.
struct CellSummary
{
  dealii::Point<2> center;
  unsigned int material_id;
  double deviatoric_strain;
  double abs_omega;
};
std::vector<CellSummary> cell_summaries(const SimulationView& view);
} // namespace cosserat::postprocess
