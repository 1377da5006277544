#pragma once
// Random states and increments for the material-point tests.

#include "material/material_point.h"

#include <cmath>
#include <random>

namespace cosserat::testing
{
/// A compressive stress state with a random deviator (stress ratio below
/// about 3), random couple stresses and a random void ratio.
inline material::State random_state(std::mt19937& rng, double l)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> p_dist(20.0, 400.0);
  const double p = p_dist(rng);
  material::State s;
  for (int i = 0; i < 3; ++i)
    s.stress[i] = -p * (1.0 + 0.35 * u(rng));
  const double shear = 0.25 * p * u(rng);
  const double skew = 0.03 * p * u(rng);
  s.stress[3] = shear + skew;
  s.stress[4] = shear - skew;
  s.couple_stress = {{0.05 * p * l * u(rng), 0.05 * p * l * u(rng)}};
  s.void_ratio = 0.6 + 0.1 * u(rng);
  return s;
}

/// A random increment of generalized strain of size about @p magnitude
/// (the curvature part scaled by 1/l).
inline material::StrainIncrement random_increment(std::mt19937& rng, double magnitude,
                                                  double l, bool plane_strain = false)
{
  std::normal_distribution<double> n(0.0, 1.0);
  material::StrainIncrement d;
  double sq = 0;
  double x[7];
  for (double& v : x)
  {
    v = n(rng);
    sq += v * v;
  }
  const double s = magnitude / std::sqrt(sq);
  for (int i = 0; i < 5; ++i)
    d.strain[i] = s * x[i];
  if (plane_strain)
    d.strain[2] = 0.0;
  d.curvature = {{s * x[5] / l, s * x[6] / l}};
  return d;
}

} // namespace cosserat::testing
