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
#include "dem/engine/contact_model.h"
#include "dem/engine/fix.h"
#include "dem/engine/vec.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace cosserat::dem
{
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
  /// Periodic boundaries: the image shift of j, x_i - x_j + shift being the
  /// separation of the nearest images (multiples of the periods); empty
  /// without periodic boundaries.
  std::vector<Vec<dim>> shift;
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
    shift.clear();
  }
  void swap(PairList& o) noexcept
  {
    shift.swap(o.shift);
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
  /// Pairs: x_i - x_j between the nearest images (periodic boundaries);
  /// walls: zero.
  Vec<dim> separation{};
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
  static constexpr int dimension = dim;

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

  /// Advance @p n steps, with the hooks of the fixes (see fix.h). Velocities
  /// are synchronised with positions on return.
  void step(unsigned int n = 1);

  /// Add a fix; its hooks run in every step from now on, after those of the
  /// fixes added before.
  void add_fix(std::shared_ptr<Fix<dim>> fix);
  /// Remove the fixes named @p name; returns how many there were.
  std::size_t remove_fix(const std::string& name);
  /// The fixes, in the order of their hooks.
  const std::vector<std::shared_ptr<Fix<dim>>>& fixes() const { return fix_list; }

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

  /**
   * Views of the particle arrays (structure of arrays, indexed by particle):
   * drivers, tests and output read and change the state through them, but
   * only add_particle() adds particles and set_radius() changes radii
   * (with the masses). Positions and velocities may be changed between
   * steps; the neighbour lists follow (they are rebuilt when a particle has
   * moved more than half the skin).
   */
  Span<V> positions() { return {x.data(), x.size()}; }
  Span<const V> positions() const { return {x.data(), x.size()}; }
  Span<V> velocities() { return {v.data(), v.size()}; }
  Span<const V> velocities() const { return {v.data(), v.size()}; }
  Span<S> spins() { return {w.data(), w.size()}; }
  Span<const S> spins() const { return {w.data(), w.size()}; }
  /// Forces and torques of the last evaluation, body and external forces
  /// included [N, N m].
  Span<const V> forces() const { return {f.data(), f.size()}; }
  Span<const S> torques() const { return {torque.data(), torque.size()}; }
  /// Rotation of each particle accumulated from its spin, sum of w dt [rad]
  /// (2D: about z; 3D: the rotation vector, small-rotation sum). Set to zero
  /// to measure from a given state.
  Span<S> rotations() { return {rotation.data(), rotation.size()}; }
  Span<const S> rotations() const { return {rotation.data(), rotation.size()}; }
  Span<const double> radii() const { return {r.data(), r.size()}; }
  Span<const double> masses() const { return {m.data(), m.size()}; }
  Span<const double> inertias() const { return {inertia.data(), inertia.size()}; }
  /// External force per particle, added each step [N] (stress boundaries).
  Span<V> external_forces() { return {external_force.data(), external_force.size()}; }
  Span<const V> external_forces() const
  {
    return {external_force.data(), external_force.size()};
  }
  /// Particles with a non-zero flag are not integrated: they keep the
  /// velocity and spin the caller gives them (prescribed motion).
  Span<char> fixed_particles() { return {fixed.data(), fixed.size()}; }
  Span<const char> fixed_particles() const { return {fixed.data(), fixed.size()}; }
  /// The walls (add_wall() adds them); their position, velocity and
  /// activity may be changed between steps.
  Span<Wall<dim>> walls() { return {walls_.data(), walls_.size()}; }
  Span<const Wall<dim>> walls() const { return {walls_.data(), walls_.size()}; }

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

  /**
   * Make axis @p axis periodic with period [lo, hi) (issue: periodic
   * boundaries): particles are wrapped into it at each neighbour-list build
   * (image_offsets() keeps what was added), pairs interact between their
   * nearest images, and walls normal to the axis make no sense. The period
   * must hold at least three cells of the neighbour search (2 r_max + skin
   * each); set before the first step.
   */
  void set_periodic(int axis, double lo, double hi);
  bool periodic(int axis) const { return period_length[axis] > 0; }
  bool any_periodic() const { return has_periods; }
  /// The period along @p axis (0 if not periodic) and its low end [m].
  double period(int axis) const { return period_length[axis]; }
  double period_low(int axis) const { return period_lo[axis]; }
  /// The position plus what the wrapping into the periods took off: the
  /// trajectory without jumps [m].
  V unwrapped_position(std::size_t i) const
  {
    return image_offset.empty() ? x[i] : x[i] + image_offset[i];
  }
  /// x_i - x_j between the nearest images [m].
  V separation(std::size_t i, std::size_t j) const
  {
    V d = x[i] - x[j];
    if (has_periods)
      for (int a = 0; a < dim; ++a)
        if (period_length[a] > 0)
          d[a] -= period_length[a] * std::round(d[a] / period_length[a]);
    return d;
  }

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
  /// The format of save_state() (changes when its layout does).
  static std::uint64_t state_format();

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
  /// The build with periodic axes (nearest images, image shifts per pair).
  void build_periodic_neighbour_list();
  /// Wrap the positions into the periods (at a build).
  void wrap_positions();
  std::array<double, dim> period_lo{}, period_length{};
  bool has_periods = false;
  /// Per particle, what the wrapping added to its position, negated.
  std::vector<V> image_offset;
  /// Evaluate the contacts gathered in @p b and add them to the thread's sums.
  /// Wall contacts add their force, stiffness and count to @p wall_sums.
  void flush_batch(const ContactBatchConstants& c, ContactBatch& b, std::vector<V>& tf,
                   std::vector<S>& tt, double* wall_sums);
  bool simd_on = true;
  std::vector<ContactBatch> batches;
  void finish_step();
  /// Forces at the current state; the springs advance by their rates times h.
  void evaluate_forces(double h);
  /// The force loop with the normal model @p Normal of @p model.
  template <class Normal>
  void force_loop(double h, const ContactModel& model);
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

  std::vector<std::shared_ptr<Fix<dim>>> fix_list;

  // The particle arrays behind the views.
  std::vector<V> x, v, f;
  std::vector<S> w, torque;
  std::vector<S> rotation;
  std::vector<double> r, m, inertia;
  std::vector<V> external_force;
  std::vector<char> fixed;
  std::vector<Wall<dim>> walls_;
};

} // namespace cosserat::dem
