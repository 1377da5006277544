#pragma once
/**
 * @file
 * The contact law of seed §2.1.1 as a composition of sub-models, in the
 * manner of LAMMPS's granular_model.h and gran_sub_mod_*.h: a normal model
 * (linear spring, Hertz), a damping model (the dashpot set by a coefficient
 * of restitution), a tangential model (the history spring with Coulomb's
 * cap), a rolling and a torsion model (none, or spring-dashpot-slider) and a
 * wall model (what the walls are made of). Each family registers its
 * members by name and description (contact_sub_models()); the parameter
 * file chooses them by these names, and ContactModel is the composition a
 * run uses. The kernels themselves are inline templates (contact_kernel.h),
 * so the composition costs nothing in the force loop.
 */

#include "common/registry.h"
#include "dem/engine/vec.h"

#include <string>

namespace cosserat::dem
{
/// Normal sub-model.
enum class NormalLaw
{
  linear, ///< F_n = k_n delta + b_n delta_dot (eq. 2.5)
  hertz   ///< F_n = k_hz delta^{3/2} + damping (eq. 2.6)
};

/// Tangential sub-model.
enum class TangentialModel
{
  /// Incremental (Mindlin-type): dF_t = -k_t(delta) dxi, the stored force
  /// scaled by k_t(new)/k_t(old) when the stiffness falls (the overlap
  /// shrinks), so no loading and unloading cycle creates energy.
  incremental,
  /// The total spring F_t = -k_t(delta) xi on the accumulated displacement:
  /// with a Hertz law k_t grows with the overlap and oblique impacts can
  /// return more energy than they came with (kept for older results).
  linear_history
};

/// Wall sub-model: what the walls are made of.
enum class WallMaterial
{
  particle, ///< the particles' material: a wall acts as a flat particle (E* =
            ///< E/(2(1-nu^2)), k = k_n)
  rigid,    ///< rigid: the particle alone is compliant (E* = E/(1-nu^2), k = 2 k_n)
  own ///< own E and nu (Hertz) or own normal stiffness in series with the particle's
      ///< (linear)
};

/// Contact parameters shared by all contacts of a run.
struct ContactParameters
{
  NormalLaw normal_law = NormalLaw::linear;
  /// Linear normal stiffness k_n [N/m].
  double normal_stiffness = 1e8;
  /// Young's modulus for Hertz [Pa]: k_hz = 4/3 E* sqrt(R*), E* = E/(2(1-nu^2)).
  double youngs_modulus = 70e9;
  /// Poisson's ratio for Hertz [-].
  double poisson_ratio = 0.25;
  /// Normal coefficient of restitution (sets the dashpot) [-]; 1 = no damping.
  double restitution = 0.5;
  /// Tangential stiffness over the normal (tangent) stiffness [-].
  double tangential_stiffness_ratio = 0.5;
  /// The tangential sub-model (identical results for the linear normal law,
  /// whose k_t is constant).
  TangentialModel tangential_model = TangentialModel::incremental;
  /// Whether the tangential spring is also damped with the normal damping ratio.
  bool tangential_damping = true;
  /// Coulomb friction coefficient between particles [-].
  double friction = 0.577;
  /// Coulomb friction coefficient between particles and walls [-].
  double wall_friction = 0.0;
  /// Material of the walls (rigid, as PFC's and LIGGGHTS's walls are).
  WallMaterial wall_material = WallMaterial::rigid;
  /// Own walls, Hertz: Young's modulus [Pa] and Poisson's ratio [-] of the walls.
  double wall_youngs_modulus = 200e9;
  double wall_poisson_ratio = 0.3;
  /// Own walls, linear: the wall's normal stiffness [N/m], in series with the
  /// particle's own stiffness 2 k_n (a particle-particle contact is two
  /// particle springs 2 k_n in series).
  double wall_normal_stiffness = 1e9;
  /// Restitution of particle-wall contacts [-]; < 0: the particles' restitution.
  double wall_restitution = -1.0;
  /// Rolling stiffness over the tangential stiffness [-].
  double rolling_stiffness_ratio = 0.0;
  /// Rolling friction coefficient mu_r (cap of the rolling quasi-force mu_r F_n) [-].
  double rolling_friction = 0.0;
  /// Torsion stiffness over the tangential stiffness [-] (3D only).
  double torsion_stiffness_ratio = 0.0;
  /// Torsion friction coefficient [-] (3D only).
  double torsion_friction = 0.0;
  /// Particle density [kg/m^3].
  double density = 2650.0;
  /// Cundall's local (non-viscous) damping coefficient [-], 0 = off.
  double local_damping = 0.0;
};

/// Effective normal law of one kind of contact (particle-particle or
/// particle-wall): F = k_lin delta (linear) or 4/3 e_star sqrt(R*) delta^{3/2}
/// (Hertz), dashpot ratio zeta.
struct NormalCoefficients
{
  NormalLaw law = NormalLaw::linear;
  double k_lin = 0;  ///< linear contact stiffness [N/m]
  double e_star = 0; ///< Hertz effective modulus [Pa]
  double zeta = 0;   ///< damping ratio from the restitution [-]
};

/// Particle-particle contacts: k_n, E* = E/(2(1-nu^2)), the particles' e.
NormalCoefficients particle_contact_coefficients(const ContactParameters& p);
/// Particle-wall contacts from the wall material (see WallMaterial).
NormalCoefficients wall_contact_coefficients(const ContactParameters& p);

/// History of one contact: tangential, rolling and torsion springs.
template <int dim>
struct ContactHistory
{
  /// The tangential spring as a displacement: the elastic tangential force
  /// is -k_t times it, k_t the stiffness of the last update.
  Vec<dim> tangential{};
  Vec<dim> rolling{};
  double torsion = 0.0;
  /// k_t at the last update of the tangential spring [N/m] (0: new contact).
  double tangential_stiffness = 0.0;
};

/// One member of a sub-model family: its name in parameter files, a
/// description for the help texts, and its value in ContactModel.
struct ContactSubModelEntry
{
  std::string name;
  std::string description;
  int id = 0;
};

/// The sub-model families.
enum class ContactSubModelFamily
{
  normal,
  damping,
  tangential,
  rolling,
  torsion,
  wall
};

/// The registered members of a family, sorted by name.
const Registry<ContactSubModelEntry>& contact_sub_models(ContactSubModelFamily family);

/// The rolling and torsion sub-models.
enum class ResistanceModel
{
  none,                 ///< no resistance
  spring_dashpot_slider ///< elastic spring, dashpot and a Coulomb-type cap
                        ///< (eqs. 2.9-2.11)
};

/**
 * The composition a run uses, resolved from ContactParameters: which member
 * of each family, and the effective normal coefficients of particle-particle
 * and particle-wall contacts. Rolling and torsion resistance are on when
 * both their stiffness ratio and their friction coefficient are positive.
 */
struct ContactModel
{
  NormalLaw normal = NormalLaw::linear;
  TangentialModel tangential = TangentialModel::incremental;
  ResistanceModel rolling = ResistanceModel::none;
  ResistanceModel torsion = ResistanceModel::none;
  WallMaterial wall = WallMaterial::particle;
  NormalCoefficients particle_pair, particle_wall;

  /// @p dim: torsion exists in 3D only.
  static ContactModel compose(const ContactParameters& p, int dim);
  /// "normal hertz, damping restitution, tangential linear history, ..."
  std::string description() const;
};

/// Damping ratio zeta of a linear spring-dashpot with restitution e.
double damping_ratio(double restitution);

/**
 * Restitution of a Hertz contact with the dashpot b = alpha sqrt(m k_hz)
 * delta^{1/4} (Tsuji et al. 1992): e depends on alpha only (not on speed,
 * mass or stiffness); computed by integrating the dimensionless impact.
 */
double hertz_restitution(double alpha);

/**
 * Damping ratio zeta of the Hertz dashpot 2 zeta sqrt(m k) (k the tangent
 * stiffness 3/2 k_hz delta^{1/2}, the Tsuji form with alpha = 2 zeta
 * sqrt(3/2)) whose restitution is exactly @p restitution (inverse of
 * hertz_restitution by bisection, cached).
 */
double hertz_damping_ratio(double restitution);

/// The damping ratio of the contact law @p law for restitution @p e.
double contact_damping_ratio(NormalLaw law, double e);
} // namespace cosserat::dem
