#pragma once
/**
 * @file
 * Micropolar linear elasticity, eqs. 4.36-4.37, as a verification law.
 */

#include "material/material_point.h"

namespace cosserat::material
{
/// Elastic constants of eqs. 4.36-4.37.
struct ElasticConstants
{
  double lambda = 5000.0; ///< Lame's first parameter [kPa]
  double mu = 10000.0;    ///< shear modulus [kPa]
  double mu_c = 5000.0;   ///< Cosserat couple modulus [kPa]
};

/**
 * T = lambda trE I + 2 mu sym(E) + 2 mu_c skw(E),  m = l^2 (mu + mu_c) k.
 * The couple law follows from 4.37 with the curvature tensor C whose only
 * non-zero components are C31 = k1, C32 = k2: tr C = 0 and
 * 2 mu C_(3i) + 2 mu_c C_{3i} = (mu + mu_c) k_i.
 */
class MicropolarElasticLaw : public MaterialLaw
{
public:
  MicropolarElasticLaw(const ElasticConstants& constants, double internal_length);

  IntegrationResult integrate(const State& start, const StrainIncrement& increment,
                              State& end, Tangent* tangent) const noexcept override;
  std::string name() const override { return "micropolar elastic"; }
  double internal_length() const override { return l; }

  /// The constant stiffness matrix (the tangent).
  const Tangent& stiffness() const { return D; }

private:
  ElasticConstants constants;
  double l;
  Tangent D;
};

} // namespace cosserat::material
