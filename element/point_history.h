#pragma once
/**
 * @file
 * Quadrature-point history: the state at the start of the load step
 * (committed) and the trial state of the current Newton iterate. The host
 * commits after a converged step and reverts after a cutback.
 */

#include "material/material_point.h"

namespace cosserat::element
{
/// History of one quadrature point.
struct PointHistory
{
  material::State committed;
  material::State trial;

  void commit() { committed = trial; }
  void revert() { trial = committed; }
};
} // namespace cosserat::element
