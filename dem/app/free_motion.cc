#include "dem/app/free_motion.h"

#include "common/binary_io.h"
#include "common/interrupt.h"
#include "common/run_directory.h"
#include "common/version.h"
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
  /// The watch's state, for checkpoints.
  void save(std::ostream& out) const
  {
    write_raw(out, e0);
    write_raw(out, scale);
  }
  void load(std::istream& in)
  {
    read_raw(in, e0);
    read_raw(in, scale);
  }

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
  const std::size_t n =
      read_particles_csv<dim>(rp.particle_file, sim, rp.max_file_overlap);
  choose_free_motion_step<dim>(rp, sim);
  return n;
}

template <int dim>
void run_free_motion(const RunParameters& rp, const std::string& dir,
                     const RunContext& ctx)
{
  Log& log = run_log();
  const auto wall_start = Clock::now();
  Simulation<dim> sim(rp.contact);
  sim.set_threads(rp.threads);
  Snapshots<dim> snaps{dir, rp.output.vtu};
  add_free_motion_walls<dim>(rp, sim);
  const std::size_t n =
      read_particles_csv<dim>(rp.particle_file, sim, rp.max_file_overlap);
  Vec<dim> g;
  for (int d = 0; d < dim; ++d)
    g[d] = rp.free_motion.gravity[d];
  sim.set_gravity(g);
  const TimeStepChoice ts = choose_free_motion_step<dim>(rp, sim);
  sim.set_time_step(ts.dt);
  const double dt = ts.dt;
  const auto steps =
      static_cast<unsigned long long>(std::ceil(rp.free_motion.end_time / dt));
  const unsigned long long every = std::max<unsigned long long>(1, steps / 200);
  const unsigned long long snap_every =
      rp.free_motion.snapshots
          ? std::max<unsigned long long>(1, steps / rp.free_motion.snapshots)
          : 0;
  // The loop's state: the CSV (kept in memory and rewritten whole at each
  // row, so the file on disk is always complete), the wall work, the energy
  // watch and the step of the loop; all of it is in a checkpoint.
  std::string csv;
  double wall_work = 0, first_total = 0, last_total = 0, earlier_seconds = 0;
  bool first_row = true;
  unsigned long long s0 = 0;
  EnergyWatch watch(0, 0);
  if (ctx.checkpoint)
  {
    std::istringstream in(ctx.checkpoint->body);
    sim.load_state(in);
    read_raw(in, s0);
    read_raw(in, csv);
    read_raw(in, wall_work);
    read_raw(in, first_total);
    read_raw(in, last_total);
    read_raw(in, first_row);
    watch.load(in);
    OutputState o;
    read_output_state(in, o);
    earlier_seconds = o.wall_seconds;
    snaps.count = o.snapshots;
    if (rp.output.vtu)
    {
      snaps.particles.restore(o.particles_pvd);
      snaps.contacts.restore(o.contacts_pvd);
    }
    std::uint64_t magic = 0;
    read_raw(in, magic);
    if (magic != checkpoint_magic)
      throw std::runtime_error("the checkpoint is damaged");
    log.info(to_string_stream(
        [&](std::ostream& o)
        {
          o << "restarted from the checkpoint at step " << sim.step_count
            << " (t = " << sim.time << " s)";
        }));
  }
  else
  {
    log.info(to_string_stream([&](std::ostream& o)
                              { o << "time step " << dt << " s: " << ts.reason; }));
    std::ostringstream h;
    h << "# " << csv_origin() << ": free motion of " << n
      << " particles; energies in J; wall_work_J = work done "
      << "by the moving walls on the particles\n"
      << "step,time_s,kinetic_J,elastic_J,gravitational_J,total_J,wall_work_J,n_"
         "contacts\n";
    csv = h.str();
    sim.compute_forces();
    watch = EnergyWatch(sim.kinetic_energy() + sim.elastic_energy(),
                        sim.gravitational_energy());
    snaps.write(sim);
  }
  const std::string csv_path = dir + "/energy.csv";
  // The rows of a killed run after its checkpoint are dropped here.
  write_file_atomically(csv_path, csv);
  auto add_row = [&](double ke, double ee, double ge)
  {
    std::ostringstream row;
    row << std::setprecision(12) << sim.step_count << ',' << sim.time << ',' << ke << ','
        << ee << ',' << ge << ',' << ke + ee + ge << ',' << wall_work << ','
        << sim.n_contacts() << '\n';
    return row.str();
  };
  auto last_checkpoint = Clock::now();
  const double checkpoint_seconds = 60 * rp.output.checkpoint_minutes;
  // Everything a restart at loop step @p s needs; the simulation is as it
  // is before that step's row.
  auto write_checkpoint_at = [&](unsigned long long s)
  {
    std::ostringstream c(std::ios::binary);
    sim.save_state(c);
    write_raw(c, s);
    write_raw(c, csv);
    write_raw(c, wall_work);
    write_raw(c, first_total);
    write_raw(c, last_total);
    write_raw(c, first_row);
    watch.save(c);
    OutputState o;
    o.snapshots = snaps.count;
    o.particles_pvd = snaps.particles.files();
    o.contacts_pvd = snaps.contacts.files();
    o.wall_seconds = earlier_seconds +
                     std::chrono::duration<double>(Clock::now() - wall_start).count();
    write_output_state(c, o);
    write_raw(c, checkpoint_magic);
    write_checkpoint(dir,
                     {version_text("cosserat-dem"), ctx.parameters, dim,
                      static_cast<std::int32_t>(rp.test),
                      Simulation<dim>::state_format()},
                     c.str());
    last_checkpoint = Clock::now();
  };
  ProgressLine progress([&](const std::string& line) { log.progress(line); },
                        rp.experiment.progress_interval, "t", " s");
  progress.new_stage(sim.step_count, sim.time);
  for (unsigned long long s = s0; s <= steps; ++s)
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
      // A signal is answered within 32 steps: a checkpoint of this state,
      // and the CSV with this step's row.
      if (const int sig = interrupt_signal())
      {
        write_checkpoint_at(s);
        write_file_atomically(csv_path, csv + add_row(ke, ee, ge));
        throw Interrupted(
            sig, interrupted_message(
                     sig, sim.step_count,
                     to_string_stream([&](std::ostream& o)
                                      { o << "t = " << sim.time << " s"; }),
                     "; energy.csv holds the rows so far and this step's; continue with: "
                     "cosserat-dem " +
                         ctx.options->file + " --restart " + dir +
                         " (and the same --set options)"));
      }
      if (row)
      {
        csv += add_row(ke, ee, ge);
        write_file_atomically(csv_path, csv);
        if (first_row)
          first_total = ke + ee + ge;
        last_total = ke + ee + ge;
        first_row = false;
      }
    }
    if (snap)
      snaps.write(sim);
    if (s < steps)
    {
      sim.step();
      // Work of the walls on the particles: -F_wall . v_wall dt (walls translate).
      for (const auto& wl : sim.walls())
        wall_work -= dot(wl.force, wl.velocity) * dt;
      progress.report("free motion", sim.step_count, sim.time, rp.free_motion.end_time);
      // A checkpoint of the state at the start of loop step s + 1.
      const bool due =
          (rp.output.checkpoint_steps > 0 && (s + 1) % rp.output.checkpoint_steps == 0) ||
          (checkpoint_seconds > 0 &&
           std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >=
               checkpoint_seconds);
      if (due)
        write_checkpoint_at(s + 1);
    }
  }
  progress.report("free motion", sim.step_count, sim.time, rp.free_motion.end_time,
                  "done", true);
  write_particles_csv<dim>(dir + "/particles_final.csv", sim);
  const double wall =
      earlier_seconds + std::chrono::duration<double>(Clock::now() - wall_start).count();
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
          << "wall time: " << wall << " s"
          << (ctx.checkpoint ? " (over the restarts)" : "") << "\n"
          << "files: " << dir << "/energy.csv, particles_final.csv"
          << (rp.output.vtu ? ", particles.pvd, contacts.pvd" : "") << ", log.txt\n";
      });
  write_file_atomically(dir + "/summary.txt", summary);
  log.always(summary);
}

template std::size_t validate_free_motion<2>(const RunParameters&);
template std::size_t validate_free_motion<3>(const RunParameters&);
template void run_free_motion<2>(const RunParameters&, const std::string&,
                                 const RunContext&);
template void run_free_motion<3>(const RunParameters&, const std::string&,
                                 const RunContext&);
} // namespace cosserat::dem
