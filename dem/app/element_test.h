#pragma once
/**
 * @file
 * The element tests of cosserat-dem (biaxial, biaxial with the stress
 * boundary, simple shear): the run of the stages with its output files,
 * checkpoints, computes, summary, plots and the calibration link.
 */

#include "dem/app/dem_parameters.h"
#include "dem/app/run_context.h"

#include <string>

namespace cosserat::dem
{

/// Run the element test of @p rp into @p dir (prepared, or restarted with
/// ctx.checkpoint).
template <int dim>
void run_element_test(const RunParameters& rp, const std::string& dir,
                      const RunContext& ctx);
} // namespace cosserat::dem
