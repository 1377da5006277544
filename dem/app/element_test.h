#pragma once
/**
 * @file
 * The element tests of cosserat-dem (biaxial, biaxial with the stress
 * boundary, simple shear): the run of the stages with its output files,
 * checkpoints, computes, summary, plots and the calibration link.
 */

#include "dem/app/dem_parameters.h"
#include "dem/app/run.h"

#include <string>

namespace cosserat::dem
{
/// What an element test needs besides the parameters.
struct RunContext
{
  const RunOptions* options = nullptr;
  std::string parameters; ///< run_defining_parameters, stored in checkpoints
  /// A restart: the whole checkpoint file.
  const std::string* checkpoint = nullptr;
};

/// Run the element test of @p rp into @p dir (prepared, or restarted with
/// ctx.checkpoint).
template <int dim>
void run_element_test(const RunParameters& rp, const std::string& dir,
                      const RunContext& ctx);
} // namespace cosserat::dem
