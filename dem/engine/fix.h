#pragma once
/**
 * @file
 * Fixes: what acts on a simulation at given points of every time step, in
 * the manner of LAMMPS's src/fix.h. The servo of the walls, the stress
 * boundary and the radius expansion are fixes (fixes.h); the experiments add
 * and remove them stage by stage. A fix's own state (e.g. the integral part
 * of a servo) is saved with write_restart() and restored with read_restart().
 *
 * Within Simulation::step() each step runs: initial_integrate() of every fix
 * (in the order they were added), the forces if they are not valid, the
 * half kicks and the drift, the walls' motion, the forces of the new
 * positions, post_force(), and, if a fix asks for it, the closing half kick
 * followed by end_of_step() with velocities at the new positions.
 */

#include <iosfwd>
#include <string>

namespace cosserat::dem
{
template <int dim>
class Simulation;

template <int dim>
class Fix
{
public:
  virtual ~Fix() = default;
  /// A short name for messages and remove_fix().
  virtual std::string name() const = 0;
  /// Start of a step, before the drift: the forces of the last evaluation
  /// are current (e.g. to set the walls' velocities or external forces).
  virtual void initial_integrate(Simulation<dim>&) {}
  /// After the forces of the step's new positions.
  virtual void post_force(Simulation<dim>&) {}
  /// Whether end_of_step() is to be called (it costs the closing half kick
  /// of every step as a pass of its own).
  virtual bool wants_end_of_step() const { return false; }
  /// End of a step, velocities at the new positions (e.g. to change radii
  /// or velocities).
  virtual void end_of_step(Simulation<dim>&) {}
  /// The fix's own state, for checkpoints.
  virtual void write_restart(std::ostream&) const {}
  virtual void read_restart(std::istream&) {}
};
} // namespace cosserat::dem
