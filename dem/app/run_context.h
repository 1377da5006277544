#pragma once
/**
 * @file
 * What a run of cosserat-dem needs besides its parameters: the command
 * line, the parameters that define it (stored in checkpoints) and, for a
 * restart, the verified checkpoint.
 */

#include "dem/app/checkpoint.h"
#include "dem/app/run.h"

#include <string>

namespace cosserat::dem
{
/// What a run needs besides the parameters.
struct RunContext
{
  const RunOptions* options = nullptr;
  std::string parameters; ///< run_defining_parameters, stored in checkpoints
  /// A restart: the verified checkpoint.
  const Checkpoint* checkpoint = nullptr;
};
} // namespace cosserat::dem
