#pragma once
/**
 * @file
 * Micropolar form of the hypoplastic law of Wu (1992): eq. 3.24 of the
 * seed, extended to the Cosserat continuum by eqs. 4.38-4.40, integrated by
 * the adaptive Runge-Kutta substepping of law (a) with the exact derivative
 * of the discrete update.
 */

#include "material/hypoplastic_law.h"
#include "material/material_point.h"

namespace cosserat::material
{
/// The four dimensionless constants C1..C4 [-] of eqs. 3.24 and 4.38-4.40.
/// (They are not those of eq. 3.27: here C2 multiplies the stress-power
/// term, C3 and C4 the quadratic terms.)
struct WuConstants
{
  double C1 = 0, C2 = 0, C3 = 0, C4 = 0;
};

/**
 * Eqs. 4.39-4.40 in the generalized plane-strain components of
 * material_point.h (stresses kPa, couple stresses kPa*mm, compression
 * negative):
 *
 *   T' = C1 trT dE + C2 P/trT T + N/trT [C3 (T^2 - M^2/l^2) + C4 (T*^2 - M^2/l^2)]
 *   m' = C1 l^2 trT dk + C2 P/trT m + N/trT [C3 (sym T + T33) m
 *                                            + C4 (sym T + T33 - 2/3 trT) m]
 *
 * with P = T:dE + m.dk (tr TD - tr MK), N = sqrt(dE:dE + l^2 dk.dk),
 * T* = T - trT/3 I. T^2 is the matrix square of the non-symmetric in-plane
 * stress (T^2_12 = T12 (T11 + T22), T^2_33 = T33^2). M is the skew tensor of
 * (M31, M32) normalised as in law (a), M:M = m.m, so that
 * -M^2 = (m (x) m + |m|^2 e3 (x) e3)/2 on the in-plane block and the 33
 * component. TM + MT is projected on the skew tensors of (M31, M32), which
 * gives (sym T_in-plane + T33 I) m (exact for symmetric T). Without
 * curvature and couple stress this is eq. 3.24; with C4 = -C3 it is law (a)
 * with the constants (C1, 0, C2, C3/3) (eqs. 3.25-3.26, 4.28-4.29).
 */
class MicropolarWuLaw : public MaterialLaw
{
public:
  /// @p internal_length is l [mm] of eqs. 4.39-4.40; @p controls those of
  /// law (a) (tolerance, maximum substeps, minimum mean pressure [kPa]).
  MicropolarWuLaw(const WuConstants& constants, double internal_length,
                  const IntegrationControls& controls = {});

  IntegrationResult integrate(const State& start, const StrainIncrement& increment,
                              State& end, Tangent* tangent) const noexcept override;

  /// Same contract as MicropolarHypoplasticLaw::integrate_with_substeps().
  IntegrationResult
  integrate_with_substeps(const State& start, const StrainIncrement& increment,
                          State& end, Tangent* tangent,
                          unsigned int substeps) const noexcept override;

  std::string name() const override { return "micropolar wu"; }
  double internal_length() const override { return l; }

  const WuConstants& constants() const { return C; }

  /// Rate of (T, m) for the increment @p increment at the generalized
  /// stress @p stress: the right-hand side of the local ODE (zero where the
  /// mean stress is not compressive). Exposed for the calibration and tests.
  void rate(const std::array<double, n_generalized>& stress,
            const StrainIncrement& increment,
            std::array<double, n_generalized>& stress_rate) const;

private:
  WuConstants C;
  double l;
  IntegrationControls controls;
};

} // namespace cosserat::material
