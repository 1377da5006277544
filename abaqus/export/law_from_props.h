#pragma once
/**
 * @file
 * The project's laws built from an Abaqus PROPS array, for the exported
 * umat_ and uel_ of libcosserat_abaqus.so (layout in docs/abaqus.md):
 *
 *   PROPS(1)     law: 1 = eq. 3.27 / law (a), 2 = law (b) with the void ratio
 *                (eqs. 4.30-4.32), 3 = Wu eq. 3.24 / law (d), 4 = micropolar
 *                elasticity, law (c) (uel_ only)
 *   PROPS(2)     constants given as: 0 = C1..C4, 1 = triaxial quantities,
 *                2 = biaxial quantities (laws 1 and 2); for law 4 unused
 *   PROPS(3..6)  C1..C4, or E_i/|sigma_c|, phi [deg], psi [deg], nu_i;
 *                law 4: lambda, mu, mu_c (PROPS(6) unused)
 *   PROPS(7)     initial void ratio e0 (used while the state holds none)
 *   PROPS(8..10) e_c, e_min, a (law 2)
 *   PROPS(11)    tolerance of the local integration (0: 1e-4)
 *   PROPS(12)    largest number of substeps (0: 512)
 *   PROPS(13)    minimum mean pressure, in the analysis' stress unit (0: 1e-3)
 *   PROPS(14)    internal length l (uel_ only; the analysis' length unit)
 *   PROPS(15)    B-bar of eq. 5.6: 1 on, 0 off (uel_ only)
 *   PROPS(16)    initial isotropic stress (uel_ only; used for a point
 *                whose SVARS are all zero; compression negative)
 *
 * Entries beyond NPROPS take the defaults. The laws are rate independent and
 * their constants dimensionless, so any consistent stress unit works.
 */

#include "material/material_point.h"

#include <memory>
#include <string>

namespace cosserat::abaqus
{
/// A law built from PROPS, or why it could not be built.
struct PropsLaw
{
  std::shared_ptr<const material::MaterialLaw> law; ///< null if refused
  std::string error;                                ///< why, when refused
  double e0 = 0.6;                                  ///< PROPS(7)
  double min_pressure = 1e-3;                       ///< PROPS(13)
  double internal_length = 1.0;                     ///< PROPS(14)
  bool bbar = true;                                 ///< PROPS(15)
  double initial_stress = 0.0;                      ///< PROPS(16)
};

/**
 * The law of @p props (cached per distinct PROPS and thread, so the
 * calibration runs once). @p polar: for uel_ (law 4 and PROPS(14..16)
 * allowed); otherwise the internal length is 1 and only laws 1-3 are
 * accepted.
 */
const PropsLaw& law_from_props(const double* props, int nprops, bool polar);

/// Print @p message to stderr once per distinct text (a UMAT cannot throw).
void report_once(const std::string& message);
} // namespace cosserat::abaqus
