#pragma once
/**
 * @file
 * Particle-particle and particle-wall contacts of 3D runs evaluated several
 * at a time in SIMD lanes (issue 10, §7). The force loop gathers the touching pairs of
 * its rows into a ContactBatch, evaluate_contact_batch() computes them with the same
 * operations, in the same order, as the scalar contact kernel of
 * simulation.cc (normal law, dashpots, the objective tangential spring and
 * Coulomb's cap), so that both give bit-for-bit the same results, and the
 * loop then adds the forces to the particles in the order of the list.
 *
 * Covered: linear and Hertz normal laws, with or without dashpots, the
 * tangential spring (incremental or linear history) with friction. Rolling and torsion
 * resistance take the scalar kernel.
 *
 * The lanes are AVX2 (4 doubles) where the processor has it and SSE2 (2
 * doubles, every x86-64) otherwise, chosen at run time; neither uses fused
 * multiply-adds, which would change the rounding.
 */

#include <cstdint>

namespace cosserat::dem
{
/// Constants of one kind of contact (particle-particle or particle-wall), shared by a
/// batch.
struct ContactBatchConstants
{
  bool hertz = false;              ///< Hertz (else linear) normal law
  bool damped = false;             ///< normal dashpot (zeta > 0)
  bool tangential = false;         ///< tangential spring (k_t/k_n > 0)
  bool tangential_damping = false; ///< tangential dashpot
  bool incremental = false;        ///< the incremental tangential model
  double k_lin = 0;                ///< linear normal stiffness [N/m]
  double hertz_prefactor = 0;      ///< 4/3 E* [Pa]
  double two_zeta = 0;             ///< 2 zeta [-]
  double stiffness_ratio = 0;      ///< k_t/k_n [-]
  double friction = 0;             ///< Coulomb coefficient [-]
  double dt = 0;                   ///< spring increment time [s]
  double half_dt = 0;              ///< 0.5 dt [s]
};

/**
 * Up to `capacity` touching 3D pairs in structure-of-arrays form: inputs
 * (d = x_i - x_j, |d|^2, r_i + r_j, radii, masses, v_i - v_j, spins, the
 * tangential spring) and outputs (force on i, signed normal force, torques
 * on i and j, the updated spring, written over the input spring).
 */
struct ContactBatch
{
  static constexpr int capacity = 64;
  int n = 0;
  /// Particle-wall contacts (pair unused, j the wall): dx, dy, dz hold the wall's normal,
  /// delta the overlap, ai the lever r_i - delta, v the whole v_ij, mi the particle's
  /// mass (the reduced mass), ri its radius (the reduced radius), wj the
  /// wall's spin; dist2, rs, rj, mj are unused.
  bool walls = false;
  std::uint32_t pair[capacity], i[capacity], j[capacity];
  alignas(64) double dx[capacity], dy[capacity], dz[capacity];
  alignas(64) double dist2[capacity], rs[capacity], ri[capacity], rj[capacity];
  alignas(64) double mi[capacity], mj[capacity];
  alignas(64) double vx[capacity], vy[capacity], vz[capacity];
  alignas(64) double wix[capacity], wiy[capacity], wiz[capacity];
  alignas(64) double wjx[capacity], wjy[capacity], wjz[capacity];
  alignas(64) double hx[capacity], hy[capacity], hz[capacity];
  alignas(64) double fx[capacity], fy[capacity], fz[capacity], fn[capacity];
  alignas(64) double tix[capacity], tiy[capacity], tiz[capacity];
  alignas(64) double tjx[capacity], tjy[capacity], tjz[capacity];
  alignas(64) double delta[capacity], ai[capacity]; ///< walls only
  alignas(64) double k[capacity];  ///< output: the normal tangent stiffness [N/m]
  alignas(64) double bn[capacity]; ///< output: the normal dashpot coefficient [N s/m]
  /// The tangential stiffness of the last update (in), and of this one (out)
  /// [N/m].
  alignas(64) double kto[capacity];
};

/// SIMD lanes used by evaluate_contact_batch() on this processor (4 or 2).
int contact_batch_lanes();

/// Evaluate the b.n contacts of @p b (pads the last lanes with a harmless contact).
void evaluate_contact_batch(const ContactBatchConstants& c, ContactBatch& b);

/// The same, on 2 or 4 lanes explicitly (4 only where the processor has AVX2).
void evaluate_contact_batch_lanes2(const ContactBatchConstants& c, ContactBatch& b);
void evaluate_contact_batch_lanes4(const ContactBatchConstants& c, ContactBatch& b);

} // namespace cosserat::dem
