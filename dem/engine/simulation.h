#pragma once
/**
 * @file
 * The DEM engine: disks (dim = 2, unit thickness) or spheres (dim = 3),
 * planar walls, contact laws of seed §2.1.1, velocity Verlet integration,
 * Verlet neighbour lists built by linked cells, and an OpenMP force loop.
 *
 * Units are SI throughout (m, kg, s, N, Pa). Forces on 2D disks are per
 * unit thickness (a disk is a cylinder 1 m long), so 2D stresses are in Pa.
 */

#include "dem/engine/contact_batch.h"
#include "dem/engine/vec.h"

#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace cosserat::dem
{
/// Normal contact law.
enum class NormalLaw
{
  linear, ///< F_n = k_n delta + b_n delta_dot (eq. 2.5)
  hertz   ///< F_n = k_hz delta^{3/2} + damping (eq. 2.6)
};

/// What the walls are made of.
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
  /// Whether the tangential spring is also damped with the normal damping ratio.
  bool tangential_damping = true;
  /// Coulomb friction coefficient between particles [-].
  double friction = 0.577;
  /// Coulomb friction coefficient between particles and walls [-].
  double wall_friction = 0.0;
  /// Material of the walls.
  WallMaterial wall_material = WallMaterial::particle;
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

/// A planar wall: the points x with (x - point).normal = 0; particles live
/// on the side the normal points to.
template <int dim>
struct Wall
{
  Vec<dim> point{};
  Vec<dim> normal{};
  /// Translational velocity [m/s].
  Vec<dim> velocity{};
  /// Angular velocity about pivot [rad/s] (2D: scalar, 3D: vector).
  Spin<dim> angular_velocity{};
  Vec<dim> pivot{};
  bool active = true;
  /// Integral part of the servo speed (see servo() in experiments.cc) [m/s].
  double servo_integral = 0.0;
  // Filled by the force computation (sum over the wall's contacts):
  /// Force exerted by the particles on the wall [N].
  Vec<dim> force{};
  /// Sum of the contact stiffnesses of the wall's contacts [N/m] (for the servo,
  /// eq. 2.14).
  double stiffness = 0.0;
  /// Sum of the normal dashpot coefficients of the wall's contacts [N s/m]:
  /// a wall moving at v feels b v at once, which the servo must count.
  double damping = 0.0;
  unsigned int n_contacts = 0;
};

/// History of one contact: tangential, rolling and torsion springs.
template <int dim>
struct ContactHistory
{
  Vec<dim> tangential{};
  Vec<dim> rolling{};
  double torsion = 0.0;
};

/**
 * The particle-particle neighbour list: a half list in compressed rows (row
 * i holds the neighbours j > i, ascending), with the contact state stored
 * beside it in arrays of pairs. The force loop walks a row with particle i
 * in registers and touches the history and force of a pair only while it is
 * in contact; the list build carries each history over from the old row of
 * the same particle, without a global sort.
 */
template <int dim>
struct PairList
{
  /// Row i is [row_start[i], row_start[i + 1]); size n + 1 (or empty).
  std::vector<std::uint32_t> row_start;
  /// The other particle j > i of each pair.
  std::vector<std::uint32_t> j;
  /// Tangential, rolling and torsion springs of each pair.
  std::vector<ContactHistory<dim>> history;
  /// Force on i from j at the last evaluation [N]; zero when not touching.
  std::vector<Vec<dim>> force;
  /// Signed normal force at the last evaluation [N]; exactly 0 when not
  /// touching (a touching pair with zero force holds 1e-300).
  std::vector<double> normal_force;

  std::size_t size() const { return j.size(); }
  std::size_t rows() const { return row_start.empty() ? 0 : row_start.size() - 1; }
  void clear()
  {
    row_start.clear();
    j.clear();
    history.clear();
    force.clear();
    normal_force.clear();
  }
  void swap(PairList& o) noexcept
  {
    row_start.swap(o.row_start);
    j.swap(o.j);
    history.swap(o.history);
    force.swap(o.force);
    normal_force.swap(o.normal_force);
  }
};

/// An automatic time step and what set it.
struct TimeStepEstimate
{
  double dt = 0;       ///< the step [s]
  double critical = 0; ///< critical step of eqs. 2.12-2.13 at the governing stiffness [s]
  double contact_duration =
      0;              ///< Hertz: duration of an impact at the expected velocity [s]
  std::string reason; ///< which limit set dt, for the log
  std::string critical_reason; ///< which contact set the critical step
};

/**
 * Default time step over the critical step of eqs. 2.12-2.13 [-]. The
 * critical step is that of one isolated pair; a particle with C contacts
 * vibrates up to sqrt(C) times faster (Gershgorin bound, O'Sullivan & Bray
 * 2004), and energy is conserved to 1e-3 over 1e4 steps of a dense undamped
 * packing only well inside the stability limit: see docs/dem.md.
 */
inline constexpr double default_time_step_safety = 0.05;

/// Steps per theoretical Hertz contact duration at the automatic time step:
/// 55, so that the integrated impact (about 2 % shorter at this resolution)
/// is resolved by at least 50 steps [-].
inline constexpr double hertz_steps_per_contact = 55;

/// Duration of a Hertz impact, F = k_hz delta^{3/2}, of reduced mass m at
/// relative normal speed v: 2.94328 delta_max / v = 3.218 (m/k_hz)^{2/5} v^{-1/5} [s].
double hertz_contact_duration(double k_hz, double m, double v);
/// Largest overlap of that impact: (5 m v^2 / (4 k_hz))^{2/5} [m].
double hertz_max_overlap(double k_hz, double m, double v);

/// Raised when a run becomes unstable or produces invalid numbers.
struct InstabilityError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// Description of one contact for output and averaging.
template <int dim>
struct ContactInfo
{
  std::uint32_t i;     ///< particle
  int j;               ///< other particle, or -(wall index + 1)
  Vec<dim> point;      ///< contact point [m]
  Vec<dim> normal;     ///< unit normal from j to i
  Vec<dim> force;      ///< force on i [N]
  double normal_force; ///< magnitude of the normal part [N]
};

/**
 * Particles, walls and the time integration.
 */
template <int dim>
class Simulation
{
public:
  using V = Vec<dim>;
  using S = Spin<dim>;

  explicit Simulation(const ContactParameters& parameters = {});

  /// Add a particle; returns its index.
  std::uint32_t add_particle(const V& x, double radius, const V& v = {}, const S& w = {});
  /// Add a wall; returns its index.
  unsigned int add_wall(const Wall<dim>& wall);

  std::size_t n_particles() const { return x.size(); }

  /// Set all radii to r_i * factor (radius expansion), updating masses.
  void scale_radii(double factor);
  /// Set one radius (and mass); the neighbour and wall lists are rebuilt at
  /// the next force evaluation.
  void set_radius(std::uint32_t i, double r);

  /// Critical time step of eqs. 2.12-2.13 over the current contacts (or, without
  /// contacts, for the lightest particle pair at @p reference_overlap for Hertz) [s].
  double critical_time_step(double reference_overlap = 0.0) const;
  /**
   * The automatic step: @p safety times the critical step (eqs. 2.12-2.13)
   * over the current contacts and the lightest pair; for Hertz also at the
   * largest overlap of an impact at @p impact_velocity, and at most the
   * Hertz contact duration at that velocity over hertz_steps_per_contact.
   * The reason names the limit that set the step.
   */
  TimeStepEstimate automatic_time_step(double safety, double impact_velocity) const;
  /// Set the time step [s].
  void set_time_step(double dt_) { dt = dt_; }
  double time_step() const { return dt; }

  /// Number of OpenMP threads for the force loop (0 = OpenMP default).
  void set_threads(unsigned int n) { n_threads = n; }
  unsigned int threads() const;

  /// Gravity [m/s^2].
  void set_gravity(const V& g) { gravity = g; }
  const V& gravity_vector() const { return gravity; }

  /// Advance @p n steps. Velocities are synchronised with positions on return.
  void step(unsigned int n = 1);

  /**
   * Use the SIMD kernels (default): 3D particle-particle contacts without
   * rolling or torsion resistance in batches (contact_batch.h), and the
   * kicks and drift on AVX2 lanes where the processor has them
   * (kick_drift.h). The results are bit for bit those of the scalar code;
   * false selects the scalar code.
   */
  void set_simd(bool on) { simd_on = on; }
  bool simd() const { return simd_on; }
  /// What runs in SIMD lanes on this processor, for logs (e.g. "AVX2, 4
  /// doubles: contacts and kicks").
  std::string simd_description() const;

  /// Systems smaller than this run the loops on one thread (thread start-up
  /// would cost more than it saves).
  void set_parallel_threshold(std::size_t n) { parallel_threshold = n; }

  /// Evaluate forces for the current state without moving and without
  /// advancing the contact springs (e.g. after setup or for output).
  void compute_forces();

  // State, public for drivers, tests and output (structure of arrays).
  std::vector<V> x, v, f;
  std::vector<S> w, torque;
  /// Rotation of each particle accumulated from its spin, sum of w dt [rad]
  /// (2D: about z; 3D: the rotation vector, small-rotation sum). Set to zero
  /// to measure from a given state.
  std::vector<S> rotation;
  std::vector<double> r, m, inertia;
  /// External force per particle, added each step [N] (stress boundaries).
  std::vector<V> external_force;
  /// Particles with fixed[i] set are not integrated: they keep the velocity
  /// and spin the caller gives them (prescribed motion).
  std::vector<char> fixed;
  std::vector<Wall<dim>> walls;

  ContactParameters contact;
  double time = 0.0;
  std::uint64_t step_count = 0;

  /// Kinetic energy, translational plus rotational [J].
  double kinetic_energy() const;
  /// Elastic energy stored in the normal and tangential springs [J].
  double elastic_energy() const;
  /// Potential energy in gravity [J].
  double gravitational_energy() const;
  /// Mean |unbalanced force| over the mean contact force [-] (PFC's ratio).
  double unbalanced_force_ratio() const;
  /// Number of particle-particle contacts (touching pairs).
  std::size_t n_contacts() const;
  /// Mean contact-force magnitude over all touching contacts [N].
  double mean_contact_force() const;

  /// All touching contacts (particle-particle and particle-wall).
  std::vector<ContactInfo<dim>> contacts() const;

  /// Velocity of wall @p k at point @p p [m/s].
  V wall_velocity(unsigned int k, const V& p) const;
  /// Move walls by velocity * h and rotate them about their pivots.
  void move_walls(double h);

  /// Bounds beyond which a particle counts as lost (default: none).
  void set_domain_limits(const V& lo, const V& hi)
  {
    limit_lo = lo;
    limit_hi = hi;
    has_limits = true;
  }

  /// Throw an InstabilityError if a position, velocity or spin is not finite,
  /// a particle moves more than half the smallest radius per step or leaves
  /// the domain limits. step() checks every 64 steps; call it before output.
  void check_state() const;

  /// Number of neighbour-list builds so far.
  std::uint64_t n_neighbour_builds() const { return builds; }

  /// Re-order particles along the linked cells (improves locality; breaks indices).
  void sort_spatially();

  /**
   * Write the complete state in binary: particles, walls, contact
   * parameters, the neighbour list with the contact histories, the wall
   * contact histories, the forces of the last evaluation, the integrator's
   * flags and the counters. load_state() restores it byte for byte, so a run
   * continued from it takes exactly the steps of a run that never stopped
   * (same build and thread count): the neighbour list decides when the next
   * rebuild comes and how the force loop is split between threads.
   */
  void save_state(std::ostream& out) const;
  /// Restore a state written by save_state(); throws std::runtime_error on a
  /// truncated or foreign stream.
  void load_state(std::istream& in);

  /**
   * Estimated peak memory of a run of @p n particles with @p n_walls walls on
   * @p threads threads [bytes]: the particle arrays, the per-thread force
   * buffers, the wall contact histories, two neighbour lists of @p
   * pairs_per_particle pairs each and the linked-cell grid (at most 8 n + 64
   * cells). A double, so that absurd requests do not overflow.
   */
  static double estimate_memory_bytes(double n, unsigned int n_walls,
                                      unsigned int threads,
                                      double pairs_per_particle = dim == 2 ? 6.0 : 14.0);

private:
  void build_neighbour_list();
  /// Evaluate the contacts gathered in @p b and add them to the thread's sums.
  /// Wall contacts add their force, stiffness and count to @p wall_sums.
  void flush_batch(const ContactBatchConstants& c, ContactBatch& b, std::vector<V>& tf,
                   std::vector<S>& tt, double* wall_sums);
  bool simd_on = true;
  std::vector<ContactBatch> batches;
  void finish_step();
  /// Forces at the current state; the springs advance by their rates times h.
  void evaluate_forces(double h);
  bool forces_valid = false;
  bool half_kick_pending = false;
  std::size_t parallel_threshold = 512;
  bool needs_rebuild() const;
  /// Largest squared displacement since the list build, measured by step()'s
  /// drift loop; valid until the next force evaluation [m^2].
  double max_displacement2 = 0.0;
  bool displacement_checked = false;

  double dt = 1e-6;
  unsigned int n_threads = 0;
  V gravity{};
  double skin = -1;
  bool neighbours_valid = false;
  std::uint64_t builds = 0;
  PairList<dim> pairs, old_pairs;
  std::vector<V> x_at_build;
  std::vector<long> cell_of;
  std::vector<std::uint32_t> start, items, fill;
  /// Positions and radii in cell order (the list build reads them contiguously).
  std::vector<std::array<double, dim + 1>> cell_xr;
  /// A particle within reach (radius plus skin) of a wall at the list build.
  struct WallNear
  {
    std::uint32_t i, k;
  };
  /// The particle-wall pairs the force loop checks, ascending (i, k).
  std::vector<WallNear> wall_near;
  /// The walls at the list build, and the region the particles stay in.
  std::vector<V> wall_point_at_build, wall_normal_at_build;
  V box_centre_at_build{};
  double box_radius_at_build = 0.0;
  void build_wall_list(const V& lo, const V& hi);
  /// Bound on how far wall k has moved towards or away from any particle since
  /// the list build [m].
  double wall_shift(std::size_t k) const;
  /// Scratch of the list build: the candidates of a row.
  std::vector<std::uint32_t> candidates;
  /// Per-thread wall sums (force, stiffness, contacts), reused between steps.
  std::vector<std::vector<double>> wall_acc;
  /// Wall-contact history per (particle, wall) and last forces.
  std::vector<ContactHistory<dim>> wall_history;
  std::vector<V> wall_contact_force;
  std::vector<double> wall_normal_force;
  // Per-thread buffers.
  std::vector<std::vector<V>> thread_f;
  std::vector<std::vector<S>> thread_t;
  V limit_lo{}, limit_hi{};
  bool has_limits = false;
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
