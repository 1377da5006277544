#pragma once
/**
 * @file
 * The particles and contacts of one moment, whatever produced them: the
 * engine (snapshot_of) or another code's output (lammps_io.h reads LAMMPS
 * dumps). The averaging of seed §2.3 (averaging.h) and the maps for the FE
 * model (field_maps.h) work on snapshots, with the accessors of Simulation.
 */

#include "dem/engine/simulation.h"

#include <cstdint>
#include <vector>

namespace cosserat::dem
{
template <int dim>
struct ParticleSnapshot
{
  std::vector<Vec<dim>> x, v;
  std::vector<Spin<dim>> w;
  /// Rotation since a reference state (Simulation::rotations()) [rad].
  std::vector<Spin<dim>> rotation;
  std::vector<double> r;
  /// The touching contacts, particle-particle and particle-wall.
  std::vector<ContactInfo<dim>> contact_list;
  double time = 0;        ///< [s]
  std::uint64_t step = 0; ///< step of the producing run

  std::size_t n_particles() const { return x.size(); }
  Span<const Vec<dim>> positions() const { return {x.data(), x.size()}; }
  Span<const Vec<dim>> velocities() const { return {v.data(), v.size()}; }
  Span<const Spin<dim>> spins() const { return {w.data(), w.size()}; }
  Span<const Spin<dim>> rotations() const { return {rotation.data(), rotation.size()}; }
  Span<const double> radii() const { return {r.data(), r.size()}; }
  const std::vector<ContactInfo<dim>>& contacts() const { return contact_list; }
};

/// The engine's current state as a snapshot.
template <int dim>
ParticleSnapshot<dim> snapshot_of(const Simulation<dim>& sim)
{
  ParticleSnapshot<dim> s;
  s.x.assign(sim.positions().begin(), sim.positions().end());
  s.v.assign(sim.velocities().begin(), sim.velocities().end());
  s.w.assign(sim.spins().begin(), sim.spins().end());
  s.rotation.assign(sim.rotations().begin(), sim.rotations().end());
  s.r.assign(sim.radii().begin(), sim.radii().end());
  s.contact_list = sim.contacts();
  s.time = sim.time;
  s.step = sim.step_count;
  return s;
}
} // namespace cosserat::dem
