#pragma once
/**
 * @file
 * Adaptive refinement that follows the band (`subsection Adaptive
 * refinement`): a step hook of the loading programme. After every `Every`
 * converged steps it marks the cells where the indicator (the step's
 * equivalent deviatoric strain increment, the accumulated one, or |grad
 * omega|) reaches `Refine fraction` of its maximum, once the deformation has
 * localized (maximum >= `Localization ratio` times the mean), keeps of those
 * only the largest values that cover at most `Marked area fraction` of the
 * specimen (a diffuse field before the peak would otherwise mark most of
 * it), adds every
 * cell within `Margin` of a marked one, refines those that are coarser than
 * twice the `Minimum cell size` and fewer than `Maximum levels` below the
 * base mesh, transfers the state (CosseratSolver::refine_flagged_cells) and
 * restores equilibrium at the same load before the next increment. Cells
 * are never coarsened, so a band is never smeared.
 */

#include "solver/loading_programme.h"

#include <deal.II/base/parameter_handler.h>

#include <string>

namespace cosserat::solver
{
/// subsection Adaptive refinement
struct AdaptiveRefinementParameters
{
  bool enabled = false;
  std::string indicator = "strain increment";
  double refine_fraction = 0.25;
  double marked_area_fraction = 0.05;
  double localization_ratio = 4;
  /// "l/4" (a fraction of the smallest internal length) or a length [mm]
  std::string minimum_cell_size = "l/4";
  unsigned int maximum_levels = 3;
  unsigned int every = 1;
  std::string margin = "2 l";
  double start = 0; ///< load factor from which on cells are refined
  static void declare_parameters(dealii::ParameterHandler& prm);
  void parse_parameters(dealii::ParameterHandler& prm);
};

/// A length given as "x l", "l/x", "l" (x times the internal length @p l)
/// or "x" [mm]; throws InputError naming @p entry otherwise.
double length_entry(const std::string& entry, const std::string& text, double l);

/// The hook.
class AdaptiveRefinement : public StepHook
{
public:
  explicit AdaptiveRefinement(const AdaptiveRefinementParameters& parameters);
  std::string name() const override { return "adaptive refinement"; }
  void after_step(LoadingProgramme& programme) override;

private:
  AdaptiveRefinementParameters p;
};
} // namespace cosserat::solver
