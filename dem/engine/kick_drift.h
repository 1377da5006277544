#pragma once
/**
 * @file
 * The velocity-Verlet kicks (with Cundall's local damping) and the drift of
 * particles on AVX2 lanes, 4 particles at a time (issue 10, §7). The same
 * operations per component as Simulation's scalar loop, so the same bits;
 * used where the processor has AVX2 (contact_batch_lanes() == 4).
 */

#include <cstddef>

namespace cosserat::dem
{
/// The particle arrays as flat doubles (dim or 1/3 components per particle).
struct KickDriftArguments
{
  double *v, *w, *x, *rotation;
  const double *f, *torque, *m, *inertia;
  double alpha = 0;      ///< local damping [-]
  double half_dt = 0;    ///< the kick's time, 0.5 dt [s]
  double dt = 0;         ///< the drift's time [s]
  bool close_previous{}; ///< two kicks: close the last step, open this one
};

/// Particles [first, first + count), count a multiple of 4, none fixed.
void kick_drift_lanes4_2d(const KickDriftArguments& a, std::size_t first,
                          std::size_t count);
void kick_drift_lanes4_3d(const KickDriftArguments& a, std::size_t first,
                          std::size_t count);
} // namespace cosserat::dem
