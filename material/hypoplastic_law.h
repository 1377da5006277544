#pragma once
/**
 * @file
 * Micropolar hypoplastic laws of the seed, eqs. 4.28-4.29 and, with void
 * ratio dependence, 4.30-4.32, integrated by adaptive Runge-Kutta
 * substepping with the exact derivative of the discrete update.
 */

#include "material/calibration.h"
#include "material/material_point.h"

namespace cosserat::material
{
/// Void-ratio dependence of eqs. 4.30-4.31: the C4 terms are scaled by
/// f_e = (1 - a)(e - e_min)/(e_c - e_min) + a.
struct VoidRatioDependence
{
  double critical_void_ratio = 0.8; ///< e_c [-]
  double minimum_void_ratio = 0.5;  ///< e_min [-]
  double a = 0.5;                   ///< a [-]
};

/**
 * Laws (a) eqs. 4.28-4.29 and (b) eqs. 4.30-4.32, in the generalized
 * plane-strain components of material_point.h:
 *
 *   T' = C1 trT dE + C2 trdE T + C3 P/trT T + C4 f_e N (T + T*)
 *   m' = C1 l^2 trT dk + C2 trdE m + C3 P/trT m + 2 C4 f_e N m
 *
 * with P = T:dE + m.dk (the stress power of 4.28's tr(TD) - tr(MK)),
 * N = sqrt(dE:dE + l^2 dk.dk), T* = T - trT/3 I, f_e = 1 for law (a).
 */
class MicropolarHypoplasticLaw : public MaterialLaw
{
public:
  /// Law (a).
  MicropolarHypoplasticLaw(const HypoplasticConstants& constants, double internal_length,
                           const IntegrationControls& controls = {});
  /// Law (b).
  MicropolarHypoplasticLaw(const HypoplasticConstants& constants, double internal_length,
                           const VoidRatioDependence& void_ratio_dependence,
                           const IntegrationControls& controls = {});

  IntegrationResult integrate(const State& start, const StrainIncrement& increment,
                              State& end, Tangent* tangent) const noexcept override;

  /// With @p substeps > 0 the count is kept while the first-guess count of
  /// the current increment stays at most 1.25 times it; then one RK4 pass
  /// (no step-doubling check) gives the update and its exact derivative.
  IntegrationResult
  integrate_with_substeps(const State& start, const StrainIncrement& increment,
                          State& end, Tangent* tangent,
                          unsigned int substeps) const noexcept override;

  std::string name() const override;
  double internal_length() const override { return l; }

  const HypoplasticConstants& constants() const { return C; }
  bool has_void_ratio_dependence() const { return with_void_ratio; }
  /// (e_min, e_c) for law (b); (0, infinity) for law (a).
  std::pair<double, double> void_ratio_limits() const override
  {
    if (!with_void_ratio)
      return MaterialLaw::void_ratio_limits();
    return {vr.minimum_void_ratio, vr.critical_void_ratio};
  }

  /// Rate of (T, m) for the increment @p increment at state (T, m, e):
  /// the right-hand side of the local ODE. Exposed for tests.
  void rate(const std::array<double, n_generalized>& stress, double void_ratio,
            const StrainIncrement& increment,
            std::array<double, n_generalized>& stress_rate) const;

private:
  HypoplasticConstants C;
  double l;
  bool with_void_ratio;
  VoidRatioDependence vr;
  IntegrationControls controls;
};

} // namespace cosserat::material
