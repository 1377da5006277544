#pragma once
/**
 * @file
 * Quadrature-point history: the state at the start of the load step
 * (committed), the trial state of the current Newton iterate, and the
 * material substep count frozen for the step. The host commits after a
 * converged step and reverts after a cutback.
 */

#include "material/material_point.h"

namespace cosserat::element
{
/// History of one quadrature point.
struct PointHistory
{
  material::State committed;
  material::State trial;
  /// Substep count of the law for this step (0: not chosen yet); see
  /// MaterialLaw::integrate_with_substeps.
  unsigned int substeps = 0;

  void commit()
  {
    committed = trial;
    substeps = 0;
  }
  void revert()
  {
    trial = committed;
    substeps = 0;
  }
};
} // namespace cosserat::element
