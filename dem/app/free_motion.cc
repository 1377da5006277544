#include "dem/app/free_motion.h"

#include "common/interrupt.h"
#include "common/run_directory.h"
#include "dem/app/run_log.h"
#include "dem/app/test_output.h"
#include "dem/engine/generation.h"
#include "dem/engine/particle_io.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

namespace cosserat::dem
{
namespace
{
using Clock = std::chrono::steady_clock;

/// Stops a free-motion run whose energy grows by more than the work done on
/// it: energy from nothing is the signature of an unstable step.
class EnergyWatch
{
public:
  EnergyWatch(double mechanical, double gravitational)
      : e0(mechanical + gravitational), scale(mechanical)
  {
  }
  /// @p mechanical: kinetic plus elastic energy; @p work: done on the particles by walls.
  void check(double mechanical, double gravitational, double work, std::uint64_t step,
             double time)
  {
    const double e = mechanical + gravitational;
    if (!std::isfinite(e) || e - e0 - work > max_gain * std::max(scale, 1e-300))
    {
      std::ostringstream s;
      s << "the energy jumped at step " << step << " (t = " << time << " s): total " << e
        << " J against " << e0 << " J at the start plus " << work
        << " J of wall work (allowed gain: " << 100 * max_gain
        << " % of the largest kinetic plus elastic energy so far, " << scale
        << " J); the time step is unstable: lower 'Time step' or the 'Time step safety "
           "factor'";
      throw InstabilityError(s.str());
    }
    scale = std::max(scale, mechanical);
  }
  static constexpr double max_gain = 0.1;

private:
  double e0, scale;
};

/// Walls of a free-motion run: the optional box and the planar walls.
template <int dim>
void add_free_motion_walls(const RunParameters& rp, Simulation<dim>& sim)
{
  if (rp.free_motion.box)
  {
    Vec<dim> lo, hi;
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = rp.free_motion.lower[d];
      hi[d] = rp.free_motion.upper[d];
    }
    add_box_walls<dim>(sim, lo, hi);
  }
  for (const auto& pw : rp.free_motion.walls)
  {
    Wall<dim> wl;
    for (int d = 0; d < dim; ++d)
    {
      wl.point[d] = pw.point[d];
      wl.normal[d] = pw.normal[d];
      wl.velocity[d] = pw.velocity[d];
    }
    wl.pivot = wl.point;
    sim.add_wall(wl);
  }
}

/**
 * Largest relative normal speed a contact of a free-motion run can expect:
 * twice the fastest particle, plus the fastest wall, plus what gravity can
 * add over the run (at most a fall across the extent of the particles and
 * walls) [m/s].
 */
template <int dim>
double expected_impact_velocity(const Simulation<dim>& sim, double end_time)
{
  double v_max = 0, g = norm(sim.gravity_vector());
  Vec<dim> lo = sim.positions()[0], hi = sim.positions()[0];
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    v_max = std::max(v_max, norm(sim.velocities()[i]));
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = std::min(lo[d], sim.positions()[i][d] - sim.radii()[i]);
      hi[d] = std::max(hi[d], sim.positions()[i][d] + sim.radii()[i]);
    }
  }
  double wall = 0;
  for (const auto& wl : sim.walls())
  {
    wall = std::max(wall, norm(wl.velocity));
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = std::min(lo[d], wl.point[d]);
      hi[d] = std::max(hi[d], wl.point[d]);
    }
  }
  const double extent = norm(hi - lo);
  return 2 * v_max + wall + std::min(g * end_time, std::sqrt(2 * g * extent));
}

struct TimeStepChoice
{
  double dt = 0;
  double critical = 0;
  std::string reason;
};

/// The free-motion step: the explicit `Time step` (refused above the critical
/// step) or the automatic one.
template <int dim>
TimeStepChoice choose_free_motion_step(const RunParameters& rp, Simulation<dim>& sim)
{
  const double v_max = expected_impact_velocity<dim>(sim, rp.free_motion.end_time);
  const auto a = sim.automatic_time_step(rp.time_step_safety, v_max);
  TimeStepChoice c;
  c.critical = a.critical;
  if (rp.free_motion.time_step > 0)
  {
    if (rp.free_motion.time_step > a.critical)
    {
      std::ostringstream s;
      s << "entry 'Free motion/Time step' = " << rp.free_motion.time_step
        << " s is not allowed: it exceeds the critical time step " << a.critical
        << " s of these particles and contacts (" << a.critical_reason
        << "); give a value below it, or 0 for the automatic step " << a.dt << " s";
      throw InputError(s.str());
    }
    c.dt = rp.free_motion.time_step;
    std::ostringstream s;
    s << "explicit 'Free motion/Time step', " << c.dt / a.critical
      << " of the critical step " << a.critical << " s";
    c.reason = s.str();
    return c;
  }
  c.dt = a.dt;
  c.reason = a.reason;
  return c;
}

} // namespace

template <int dim>
std::size_t validate_free_motion(const RunParameters& rp)
{
  Simulation<dim> sim(rp.contact);
  add_free_motion_walls<dim>(rp, sim);
  const std::size_t n = read_particles_csv<dim>(rp.particle_file, sim);
  choose_free_motion_step<dim>(rp, sim);
  return n;
}

template <int dim>
void run_free_motion(const RunParameters& rp, const std::string& dir)
{
  Log& log = run_log();
  const auto wall_start = Clock::now();
  Simulation<dim> sim(rp.contact);
  sim.set_threads(rp.threads);
  Snapshots<dim> snaps{dir, rp.output.vtu};
  add_free_motion_walls<dim>(rp, sim);
  const std::size_t n = read_particles_csv<dim>(rp.particle_file, sim);
  Vec<dim> g;
  for (int d = 0; d < dim; ++d)
    g[d] = rp.free_motion.gravity[d];
  sim.set_gravity(g);
  const TimeStepChoice ts = choose_free_motion_step<dim>(rp, sim);
  sim.set_time_step(ts.dt);
  const double dt = ts.dt;
  log.info(to_string_stream([&](std::ostream& o)
                            { o << "time step " << dt << " s: " << ts.reason; }));
  // The CSV is kept in memory and rewritten whole at each row: the file on
  // disk is always complete.
  std::ostringstream csv;
  csv << std::setprecision(12);
  csv << "# " << csv_origin() << ": free motion of " << n
      << " particles; energies in J; wall_work_J = work done "
      << "by the moving walls on the particles\n"
      << "step,time_s,kinetic_J,elastic_J,gravitational_J,total_J,wall_work_J,n_"
         "contacts\n";
  const std::string csv_path = dir + "/energy.csv";
  write_file_atomically(csv_path, csv.str());
  const auto steps =
      static_cast<unsigned long long>(std::ceil(rp.free_motion.end_time / dt));
  const unsigned long long every = std::max<unsigned long long>(1, steps / 200);
  const unsigned long long snap_every =
      rp.free_motion.snapshots
          ? std::max<unsigned long long>(1, steps / rp.free_motion.snapshots)
          : 0;
  sim.compute_forces();
  EnergyWatch watch(sim.kinetic_energy() + sim.elastic_energy(),
                    sim.gravitational_energy());
  snaps.write(sim);
  double wall_work = 0, first_total = 0, last_total = 0;
  bool first_row = true;
  for (unsigned long long s = 0; s <= steps; ++s)
  {
    const bool row = s % every == 0 || s == steps;
    const bool snap = snap_every && s > 0 && s % snap_every == 0;
    if (row || snap || s % 32 == 0)
    {
      // Nothing non-finite and no energy created from nothing is written.
      sim.check_state();
      const double ke = sim.kinetic_energy(), ee = sim.elastic_energy(),
                   ge = sim.gravitational_energy();
      watch.check(ke + ee, ge, wall_work, sim.step_count, sim.time);
      // A signal is answered within 32 steps, with a last row of that state.
      const int sig = interrupt_signal();
      if (row || sig)
      {
        csv << sim.step_count << ',' << sim.time << ',' << ke << ',' << ee << ',' << ge
            << ',' << ke + ee + ge << ',' << wall_work << ',' << sim.n_contacts() << '\n';
        write_file_atomically(csv_path, csv.str());
        (first_row ? first_total : last_total) = ke + ee + ge;
        first_row = false;
      }
      if (sig)
        throw Interrupted(
            sig,
            interrupted_message(sig, sim.step_count,
                                to_string_stream([&](std::ostream& o)
                                                 { o << "t = " << sim.time << " s"; }),
                                "; energy.csv holds the rows so far and this step's (a "
                                "free-motion run has no checkpoint: run it again)"));
    }
    if (snap)
      snaps.write(sim);
    if (s < steps)
    {
      sim.step();
      // Work of the walls on the particles: -F_wall . v_wall dt (walls translate).
      for (const auto& wl : sim.walls())
        wall_work -= dot(wl.force, wl.velocity) * dt;
    }
  }
  write_particles_csv<dim>(dir + "/particles_final.csv", sim);
  const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const std::string summary = to_string_stream(
      [&](std::ostream& o)
      {
        o << "test: free motion (" << dim << "D)\n"
          << "particles: " << n << "\n"
          << "time step: " << dt << " s\n"
          << "steps: " << steps << "\n"
          << "total energy: " << first_total << " J at the start, " << last_total
          << " J at the end, wall work " << wall_work << " J\n"
          << "threads: " << sim.threads() << "\n"
          << "SIMD: " << sim.simd_description() << "\n"
          << "wall time: " << wall << " s\n"
          << "files: " << dir << "/energy.csv, particles_final.csv"
          << (rp.output.vtu ? ", particles.pvd, contacts.pvd" : "") << ", log.txt\n";
      });
  write_file_atomically(dir + "/summary.txt", summary);
  log.always(summary);
}

template std::size_t validate_free_motion<2>(const RunParameters&);
template std::size_t validate_free_motion<3>(const RunParameters&);
template void run_free_motion<2>(const RunParameters&, const std::string&);
template void run_free_motion<3>(const RunParameters&, const std::string&);
} // namespace cosserat::dem
