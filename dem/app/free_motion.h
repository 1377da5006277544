#pragma once
/**
 * @file
 * The free-motion run of cosserat-dem: particles from a CSV file, optional
 * walls and gravity, no loading; energies in energy.csv.
 */

#include "dem/app/dem_parameters.h"
#include "dem/app/run_context.h"

#include <cstddef>
#include <string>

namespace cosserat::dem
{
/// Everything a free-motion run reads, checked before anything is written;
/// returns the number of particles.
template <int dim>
std::size_t validate_free_motion(const RunParameters& rp);

/// Run it into @p dir (prepared), or continue it from ctx.checkpoint.
/// Checkpoints as 'Output/Checkpoint every steps' and '... every minutes'
/// say, and at SIGINT or SIGTERM.
template <int dim>
void run_free_motion(const RunParameters& rp, const std::string& dir,
                     const RunContext& ctx);
} // namespace cosserat::dem
