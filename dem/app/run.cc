#include "dem/app/run.h"

#include "common/interrupt.h"
#include "common/memory.h"
#include "common/parameter_file.h"
#include "common/run_directory.h"
#include "common/version.h"

#include "common/atomic_file.h"
#include "common/binary_io.h"
#include "dem/app/calibration_link.h"
#include "dem/app/dem_parameters.h"
#include "dem/engine/averaging.h"
#include "dem/engine/experiments.h"
#include "dem/engine/field_maps.h"
#include "dem/engine/particle_io.h"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

namespace cosserat::dem
{
namespace fs = std::filesystem;

namespace
{
using Clock = std::chrono::steady_clock;

/**
 * The run's messages: stdout (unless --quiet) and <Output/Directory>/log.txt.
 * Lines before the directory exists are kept and written when it opens.
 * With --quiet only progress lines (at most one per progress interval),
 * warnings, errors and the summary are printed.
 */
class Log
{
public:
  bool quiet = false;
  double progress_interval = 2;
  void open(const std::string& path)
  {
    file.open(path, std::ios::app);
    file << pending;
    pending.clear();
    file.flush();
  }
  void info(const std::string& s)
  {
    if (!quiet)
      std::cout << s << std::endl;
    to_file(s);
  }
  void progress(const std::string& s)
  {
    const auto now = Clock::now();
    if (!quiet || !printed ||
        std::chrono::duration<double>(now - last).count() >= progress_interval)
    {
      std::cout << s << std::endl;
      last = now;
      printed = true;
    }
    to_file(s);
  }
  /// Printed even with --quiet.
  void always(const std::string& s)
  {
    std::cout << s << std::flush;
    to_file(s, false);
  }
  void warning(const std::string& s)
  {
    std::cerr << "cosserat-dem: warning: " << s << std::endl;
    to_file("warning: " + s);
  }
  /// To stderr and the log file.
  void error(const std::string& s)
  {
    std::cerr << s << std::endl;
    to_file(s);
  }

private:
  void to_file(const std::string& s, bool newline = true)
  {
    const std::string text = newline ? s + "\n" : s;
    if (file.is_open())
      file << text << std::flush;
    else
      pending += text;
  }
  std::ofstream file;
  std::string pending;
  Clock::time_point last{};
  bool printed = false;
};

Log& run_log()
{
  static Log log;
  return log;
}

std::string to_string_stream(const std::function<void(std::ostream&)>& f)
{
  std::ostringstream s;
  f(s);
  return s.str();
}
} // namespace

/// SIGINT or SIGTERM at a safe point: the message is printed by
/// cosserat_dem_main, which exits with 128 + the signal.
struct Interrupted : std::runtime_error
{
  Interrupted(int signal, const std::string& message)
      : std::runtime_error(message), signal(signal)
  {
  }
  int signal;
};

namespace
{
std::string snapshot_name(const std::string& kind, unsigned int k)
{
  std::ostringstream s;
  s << kind << '_' << std::setw(4) << std::setfill('0') << k << ".vtu";
  return s.str();
}

/// VTU/PVD writer of particles and contacts.
template <int dim>
struct Snapshots
{
  std::string dir;
  bool enabled;
  PvdSeries particles{dir + "/particles.pvd"}, contacts{dir + "/contacts.pvd"};
  unsigned int count = 0;
  void write(const Simulation<dim>& sim)
  {
    if (!enabled)
      return;
    const std::string p = snapshot_name("particles", count),
                      c = snapshot_name("contacts", count);
    write_particles_vtu<dim>(dir + "/" + p, sim);
    write_contacts_vtu<dim>(dir + "/" + c, sim);
    particles.add(sim.time, p);
    contacts.add(sim.time, c);
    ++count;
  }
};

/// "cosserat-dem VERSION (commit C)" for the first comment line of the CSVs.
std::string csv_origin()
{
  return version_text("cosserat-dem");
}

void write_biaxial_header(std::ostream& out, int dim, const std::string& test)
{
  out << "# " << csv_origin() << ": " << test << " (" << dim
      << "D); compression negative; stresses in kPa "
      << "(2D: per unit thickness); strains as fractions (engineering, from the wall "
      << "positions); sigma_1/sigma_3 most/least compressive of the axial and lateral "
         "wall stresses; lateral_stress_error = (|sigma_lateral| - target)/target\n"
      << "stage,step,time_s,eps_axial,eps_lateral,eps_vol,sigma_axial_kPa,sigma_lateral_"
         "kPa,"
         "sigma_plane_kPa,sigma_1_kPa,sigma_3_kPa,stress_ratio,pore_ratio,coordination,"
         "kinetic_energy_J,unbalanced_ratio,lateral_stress_error\n";
}

void write_biaxial_row(std::ostream& out, const TestRow& r)
{
  const double sa = 1e-3 * r.sigma_axial, sl = 1e-3 * r.sigma_lateral;
  const double s1 = std::min(sa, sl), s3 = std::max(sa, sl);
  out << r.stage << ',' << r.step << ',' << r.time << ',' << r.eps_axial << ','
      << r.eps_lateral << ',' << r.eps_vol << ',' << sa << ',' << sl << ','
      << 1e-3 * r.sigma_plane << ',' << s1 << ',' << s3 << ',' << (s3 != 0 ? s1 / s3 : 0)
      << ',' << r.pore_ratio << ',' << r.coordination << ',' << r.kinetic_energy << ','
      << r.unbalanced_ratio << ',' << r.servo_error << '\n';
}

void write_shear_header(std::ostream& out, int dim)
{
  out << "# " << csv_origin() << ": simple shear (" << dim
      << "D); compression negative; stresses in kPa; "
      << "gamma = tan(side wall angle); tau = shear stress on the top wall\n"
      << "stage,step,time_s,gamma,eps_vertical,eps_vol,tau_kPa,sigma_vertical_kPa,stress_"
         "ratio,"
         "pore_ratio,coordination,kinetic_energy_J,unbalanced_ratio,vertical_stress_"
         "error\n";
}

void write_shear_row(std::ostream& out, const TestRow& r)
{
  const double sv = 1e-3 * r.sigma_axial, t = 1e-3 * r.tau;
  out << r.stage << ',' << r.step << ',' << r.time << ',' << r.gamma << ',' << r.eps_axial
      << ',' << r.eps_vol << ',' << t << ',' << sv << ',' << (sv != 0 ? -t / sv : 0)
      << ',' << r.pore_ratio << ',' << r.coordination << ',' << r.kinetic_energy << ','
      << r.unbalanced_ratio << ',' << r.servo_error << '\n';
}

void plot_biaxial(const std::string& dir, const std::string& csv, bool shear)
{
  std::ofstream gp(dir + "/stress_strain.gp");
  gp << "set terminal pngcairo size 1200,500 noenhanced\nset output 'stress_strain.png'\n"
     << "set datafile separator ','\nset datafile commentschars '#'\nset grid\n"
     << "set multiplot layout 1,2 title '" << csv << "'\n";
  if (!shear)
    gp << "set xlabel 'axial strain -eps_1'\nset ylabel 'stress [kPa], compression "
          "positive'\n"
       << "plot '" << csv
       << "' every ::1 using (-$4):(-$10) with lines lw 2 title 'sigma_1', "
       << "'' every ::1 using (-$4):(-$11) with lines lw 2 title 'sigma_3'\n"
       << "set ylabel 'volumetric strain eps_v (dilation positive)'\n"
       << "plot '" << csv << "' every ::1 using (-$4):6 with lines lw 2 title 'eps_v'\n";
  else
    gp << "set xlabel 'shear strain gamma'\nset ylabel 'tau/sigma_v'\n"
       << "plot '" << csv << "' every ::1 using 4:9 with lines lw 2 title 'tau/sigma_v'\n"
       << "set ylabel 'volumetric strain eps_v (dilation positive)'\n"
       << "plot '" << csv << "' every ::1 using 4:6 with lines lw 2 title 'eps_v'\n";
  gp << "unset multiplot\n";
  gp.close();
  if (!run_gnuplot(dir, "stress_strain.gp"))
    run_log().info("gnuplot not available: stress_strain.gp written, no PNG");
}

template <int dim>
void post_process(const RunParameters& rp, Simulation<dim>& sim, const std::string& dir)
{
  Vec<dim> lo, hi;
  for (int d = 0; d < dim; ++d)
  {
    lo[d] = 1e300;
    hi[d] = -1e300;
  }
  double d50 = 0;
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = std::min(lo[d], sim.positions()[i][d] - sim.radii()[i]);
      hi[d] = std::max(hi[d], sim.positions()[i][d] + sim.radii()[i]);
    }
    d50 += 2 * sim.radii()[i];
  }
  d50 /= sim.n_particles();
  if (rp.output.averaging_study && rp.test != TestKind::simple_shear)
  {
    Vec<dim> alo = lo, ahi = hi;
    if constexpr (dim == 3)
    {
      // Average over the middle of the plane-strain depth.
      alo[1] = ahi[1] = 0.5 * (lo[1] + hi[1]);
    }
    const auto rows = stress_asymmetry_study<dim>(sim, alo, ahi);
    AtomicFile out(dir + "/stress_asymmetry.csv");
    out << "# Table 2.1: median skew stress over principal stresses, inside and outside "
           "the band "
           "(band = highest fifth of the local spin magnitude)\n"
        << "d_a_over_d50,inside_s_over_sigma1,inside_s_over_sigma3,outside_s_over_sigma1,"
           "outside_s_over_sigma3,n_inside,n_outside\n";
    for (const auto& r : rows)
      out << r.diameter_over_d50 << ',' << r.inside_s_sigma1 << ',' << r.inside_s_sigma3
          << ',' << r.outside_s_sigma1 << ',' << r.outside_s_sigma3 << ',' << r.n_inside
          << ',' << r.n_outside << '\n';
    out.commit();
    run_log().info("stress asymmetry (Table 2.1) written to stress_asymmetry.csv");
  }
  if (rp.output.grid_spacing > 0)
  {
    const double D = rp.output.grid_averaging_diameter * d50;
    Vec<dim> glo = lo, ghi = hi;
    for (int d = 0; d < dim; ++d)
    {
      glo[d] += 0.5 * D;
      ghi[d] -= 0.5 * D;
      if (ghi[d] < glo[d])
        glo[d] = ghi[d] = 0.5 * (lo[d] + hi[d]);
    }
    const auto g = map_to_grid<dim>(sim, glo, ghi, rp.output.grid_spacing * d50, D);
    write_grid_csv<dim>(dir + "/grid_averages.csv", g);
    write_grid_vtu<dim>(dir + "/grid_averages.vtu", g);
    run_log().info("averages on " + std::to_string(g.size()) +
                   " grid points written to grid_averages.csv/.vtu");
  }
}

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

/// Everything a free-motion run reads, checked before anything is written.
template <int dim>
std::size_t validate_free_motion(const RunParameters& rp)
{
  Simulation<dim> sim(rp.contact);
  add_free_motion_walls<dim>(rp, sim);
  const std::size_t n = read_particles_csv<dim>(rp.particle_file, sim);
  choose_free_motion_step<dim>(rp, sim);
  return n;
}

// ---------------------------------------------------------------------------
// Checkpoints: <Output/Directory>/checkpoint/checkpoint.bin, written through a
// temporary file and a rename (write_file_atomically), so a kill while it is
// written leaves the previous one.

constexpr std::uint64_t checkpoint_magic = 0x434f5353444d434bULL; // "COSSDMCK"
constexpr std::uint32_t checkpoint_version = 1;

std::string checkpoint_path(const std::string& dir)
{
  return dir + "/checkpoint/checkpoint.bin";
}

/// The output state of a biaxial or simple shear run that a restart needs.
struct OutputState
{
  std::string csv;            ///< the main CSV so far
  unsigned int snapshots = 0; ///< VTU files written
  std::vector<std::pair<double, std::string>> particles_pvd, contacts_pvd;
  unsigned int rotation_maps = 0; ///< rotation_map_NNNN.csv written
  double wall_seconds = 0;        ///< wall time of the earlier processes [s]
};

void write_pvd_entries(std::ostream& out,
                       const std::vector<std::pair<double, std::string>>& e)
{
  write_raw(out, static_cast<std::uint64_t>(e.size()));
  for (const auto& [t, f] : e)
  {
    write_raw(out, t);
    write_raw(out, f);
  }
}

void read_pvd_entries(std::istream& in, std::vector<std::pair<double, std::string>>& e)
{
  std::uint64_t n = 0;
  read_raw(in, n);
  if (n > 100000000)
    throw std::runtime_error("the checkpoint is damaged");
  e.resize(n);
  for (auto& [t, f] : e)
  {
    read_raw(in, t);
    read_raw(in, f);
  }
}

/// The parts of a checkpoint before the simulation state.
struct CheckpointHeader
{
  std::string build;      ///< version_text of the writer
  std::string parameters; ///< run_defining_parameters of the run
  std::int32_t dim = 0, test = 0;
};

void write_checkpoint_header(std::ostream& out, const CheckpointHeader& h)
{
  write_raw(out, checkpoint_magic);
  write_raw(out, checkpoint_version);
  write_raw(out, h.build);
  write_raw(out, h.parameters);
  write_raw(out, h.dim);
  write_raw(out, h.test);
}

CheckpointHeader read_checkpoint_header(std::istream& in)
{
  std::uint64_t magic = 0;
  std::uint32_t version = 0;
  read_raw(in, magic);
  read_raw(in, version);
  if (magic != checkpoint_magic || version != checkpoint_version)
    throw std::runtime_error("not a cosserat-dem checkpoint of this format");
  CheckpointHeader h;
  read_raw(in, h.build);
  read_raw(in, h.parameters);
  read_raw(in, h.dim);
  read_raw(in, h.test);
  return h;
}

/// What run_test needs besides the parameters.
struct RunContext
{
  const RunOptions* options = nullptr;
  std::string parameters; ///< run_defining_parameters, stored in checkpoints
  /// A restart: the whole checkpoint file.
  const std::string* checkpoint = nullptr;
};

/// "interrupted at step N (ε1 = ...)" and where the checkpoint is.
std::string interrupted_message(int sig, std::uint64_t step, const std::string& strain,
                                const std::string& where)
{
  std::ostringstream s;
  s << "cosserat-dem: interrupted at step " << step << " (" << strain << ") by "
    << interrupt_name(sig) << where;
  return s.str();
}

/// Peak and residual values of the main CSV, for the summary.
std::string curve_summary(const std::string& csv, bool shear)
{
  std::istringstream in(csv);
  std::string line;
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line))
  {
    if (line.empty() || line[0] == '#')
      continue;
    const auto cells = split_csv_line(line);
    if (col.empty())
    {
      for (std::size_t k = 0; k < cells.size(); ++k)
        col[cells[k]] = k;
      continue;
    }
    std::vector<double> v(cells.size(), 0.0);
    for (std::size_t k = 1; k < cells.size(); ++k)
      v[k] = std::strtod(cells[k].c_str(), nullptr);
    rows.push_back(v);
  }
  if (rows.empty())
    return "no rows\n";
  std::ostringstream s;
  s << std::setprecision(6);
  auto at = [&](const std::vector<double>& r, const char* name)
  {
    const auto it = col.find(name);
    return it == col.end() || it->second >= r.size() ? 0.0 : r[it->second];
  };
  const auto& last = rows.back();
  if (!shear)
  {
    std::size_t peak = 0;
    auto q = [&](const std::vector<double>& r)
    { return std::abs(at(r, "sigma_1_kPa") - at(r, "sigma_3_kPa")); };
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (q(rows[k]) > q(rows[peak]))
        peak = k;
    s << "peak deviatoric stress |sigma_1 - sigma_3|: " << q(rows[peak])
      << " kPa at eps_axial " << at(rows[peak], "eps_axial") << " (stress ratio "
      << at(rows[peak], "stress_ratio") << ", eps_vol " << at(rows[peak], "eps_vol")
      << ")\n"
      << "at the end: eps_axial " << at(last, "eps_axial") << ", |sigma_1 - sigma_3| "
      << q(last) << " kPa, stress ratio " << at(last, "stress_ratio") << ", eps_vol "
      << at(last, "eps_vol") << "\n";
  }
  else
  {
    std::size_t peak = 0;
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (std::abs(at(rows[k], "tau_kPa")) > std::abs(at(rows[peak], "tau_kPa")))
        peak = k;
    s << "peak shear stress tau: " << at(rows[peak], "tau_kPa") << " kPa at gamma "
      << at(rows[peak], "gamma") << " (tau/sigma_v " << at(rows[peak], "stress_ratio")
      << ")\n"
      << "at the end: gamma " << at(last, "gamma") << ", tau " << at(last, "tau_kPa")
      << " kPa, tau/sigma_v " << at(last, "stress_ratio") << ", eps_vol "
      << at(last, "eps_vol") << "\n";
  }
  s << "rows: " << rows.size() << "\n";
  return s.str();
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

template <int dim>
void run_test(const RunParameters& rp, const std::string& dir, const RunContext& ctx)
{
  if (rp.test == TestKind::free_motion)
  {
    run_free_motion<dim>(rp, dir);
    return;
  }
  Log& log = run_log();
  const auto wall_start = Clock::now();
  Simulation<dim> sim(rp.contact);
  sim.set_threads(rp.threads);
  Snapshots<dim> snaps{dir, rp.output.vtu};
  OutputState out;
  unsigned int& rotation_maps = out.rotation_maps;
  const bool shear = rp.test == TestKind::simple_shear;
  const std::string csv_name = shear ? "dem_simple_shear.csv" : "dem_biaxial.csv";
  const std::string csv_path = dir + "/" + csv_name;
  ExperimentState resume_state;
  if (ctx.checkpoint)
  {
    std::istringstream in(*ctx.checkpoint);
    read_checkpoint_header(in);
    read_raw(in, resume_state);
    sim.load_state(in);
    read_raw(in, out.csv);
    read_raw(in, out.snapshots);
    read_pvd_entries(in, out.particles_pvd);
    read_pvd_entries(in, out.contacts_pvd);
    read_raw(in, out.rotation_maps);
    read_raw(in, out.wall_seconds);
    std::uint64_t magic = 0;
    read_raw(in, magic);
    if (magic != checkpoint_magic)
      throw std::runtime_error("the checkpoint is damaged");
    snaps.count = out.snapshots;
    if (rp.output.vtu)
    {
      snaps.particles.restore(out.particles_pvd);
      snaps.contacts.restore(out.contacts_pvd);
    }
    log.info(to_string_stream(
        [&](std::ostream& o)
        {
          o << "restarted from the checkpoint at step " << sim.step_count << " ("
            << (resume_state.phase == ExperimentPhase::isotropic ? "isotropic stage"
                                                                 : "loading stage")
            << ")";
        }));
  }
  else
  {
    std::ostringstream h;
    shear ? write_shear_header(h, dim) : write_biaxial_header(h, dim, rp.test_name);
    out.csv = h.str();
  }
  // The rows of a killed run after its checkpoint are dropped here.
  write_file_atomically(csv_path, out.csv);

  ExperimentObserver<dim> obs;
  obs.row = [&](const TestRow& r)
  {
    // Nothing non-finite is written: the run stops (exit 3) before the row.
    sim.check_state();
    for (double x :
         {r.eps_axial, r.eps_lateral, r.eps_vol, r.sigma_axial, r.sigma_lateral,
          r.sigma_plane, r.tau, r.gamma, r.pore_ratio, r.kinetic_energy})
      if (!std::isfinite(x))
        throw InstabilityError(
            "a non-finite value in the " + r.stage + " row at step " +
            std::to_string(r.step) +
            ": the run is unstable; reduce the time step safety factor");
    std::ostringstream row;
    row << std::setprecision(9);
    shear ? write_shear_row(row, r) : write_biaxial_row(row, r);
    out.csv += row.str();
    // Whole file through a rename: complete rows only, whatever happens.
    write_file_atomically(csv_path, out.csv);
  };
  obs.progress = [&](const std::string& s) { log.progress(s); };
  double d_mean = 2 * rp.experiment.generation.mean_radius;
  obs.snapshot = [&](const Simulation<dim>& s, const std::string& stage, unsigned int)
  {
    s.check_state();
    snaps.write(s);
    const double spacing = rp.output.map_spacing * d_mean,
                 cell = rp.output.map_cell * d_mean;
    if (spacing <= 0)
      return;
    if (stage == "isotropic")
    {
      // The prepared sample: its pore-ratio map for the FE model, and the
      // particle rotations measured from here on.
      write_plane_grid_csv(dir + "/pore_ratio_map.csv",
                           pore_ratio_map<dim>(s, spacing, cell), "e");
      for (auto& th : sim.rotations())
        th = {};
      log.info("pore-ratio map of the prepared sample written to pore_ratio_map.csv");
    }
    else if (stage != "generated")
    {
      std::ostringstream name;
      name << "rotation_map_" << std::setw(4) << std::setfill('0') << rotation_maps++
           << ".csv";
      write_plane_grid_csv(dir + "/" + name.str(), rotation_map<dim>(s, spacing, cell),
                           "rotation");
    }
  };
  auto strain_text = [&](const ExperimentState& st)
  {
    std::ostringstream s;
    const double e = st.phase == ExperimentPhase::loading ? st.strain : 0.0;
    if (shear)
      s << "γ = " << e;
    else
      s << "ε1 = " << (e == 0 ? 0.0 : -e);
    if (st.phase == ExperimentPhase::isotropic)
      s << ", isotropic stage";
    return s.str();
  };
  auto last_checkpoint = Clock::now();
  const double checkpoint_seconds = 60 * rp.output.checkpoint_minutes;
  obs.safe_point = [&](const Simulation<dim>& s, const ExperimentState& st)
  {
    const int sig = interrupt_signal();
    const auto now = Clock::now();
    const bool due = sig != 0 ||
                     (rp.output.checkpoint_steps > 0 &&
                      s.step_count % rp.output.checkpoint_steps == 0) ||
                     (checkpoint_seconds > 0 &&
                      std::chrono::duration<double>(now - last_checkpoint).count() >=
                          checkpoint_seconds);
    if (!due)
      return;
    // Everything a restart needs; writing it does not touch the simulation.
    std::ostringstream c(std::ios::binary);
    write_checkpoint_header(c, {version_text("cosserat-dem"), ctx.parameters, dim,
                                static_cast<std::int32_t>(rp.test)});
    write_raw(c, st);
    s.save_state(c);
    write_raw(c, out.csv);
    write_raw(c, snaps.count);
    write_pvd_entries(c, snaps.particles.files());
    write_pvd_entries(c, snaps.contacts.files());
    write_raw(c, out.rotation_maps);
    write_raw(c,
              out.wall_seconds + std::chrono::duration<double>(now - wall_start).count());
    write_raw(c, checkpoint_magic);
    std::filesystem::create_directories(dir + "/checkpoint");
    write_file_atomically(checkpoint_path(dir), c.str());
    last_checkpoint = now;
    if (sig)
      throw Interrupted(sig,
                        interrupted_message(sig, s.step_count, strain_text(st),
                                            "; " + csv_name +
                                                " holds the rows so far; continue with: "
                                                "cosserat-dem " +
                                                ctx.options->file + " --restart " + dir +
                                                " (and the same --set options)"));
  };
  obs.poll = [&]()
  {
    if (const int sig = interrupt_signal())
      throw Interrupted(sig, interrupted_message(
                                 sig, sim.step_count, "sample generation",
                                 "; the generation cannot be resumed, no checkpoint: run "
                                 "it again"));
  };
  const ExperimentState* resume = ctx.checkpoint ? &resume_state : nullptr;
  const auto summary = shear ? run_simple_shear_test<dim>(sim, rp.experiment, obs, resume)
                             : run_biaxial_test<dim>(sim, rp.experiment, obs, resume);
  write_particles_csv<dim>(dir + "/particles_final.csv", sim);
  const double wall =
      out.wall_seconds + std::chrono::duration<double>(Clock::now() - wall_start).count();
  const std::string text = to_string_stream(
      [&](std::ostream& s)
      {
        s << "test: " << rp.test_name << " (" << dim << "D)\n"
          << "particles: " << summary.n_particles << "\n"
          << "time step: " << summary.time_step << " s\n"
          << "generation: pore ratio " << summary.generation.pore_ratio
          << ", relaxation steps " << summary.generation.relaxation_steps
          << (summary.generation.relaxed ? " (static)" : " (step limit)") << "\n"
          << "isotropic stage: " << summary.isotropic_steps << " steps"
          << (summary.isotropic_converged ? " (converged)" : " (step limit reached)")
          << "\n"
          << "loading stage: " << summary.loading_steps << " steps\n"
          << "steps: " << sim.step_count << " in all\n"
          << curve_summary(out.csv, shear) << "threads: " << sim.threads() << "\n"
          << "SIMD: " << sim.simd_description() << "\n"
          << "wall time: " << wall << " s"
          << (ctx.checkpoint ? " (over the restarts)" : "") << "\n"
          << "files: " << dir << "/" << csv_name
          << ", summary.txt, particles_final.csv, log.txt"
          << (rp.output.vtu ? ", particles.pvd, contacts.pvd" : "") << "\n";
      });
  write_file_atomically(dir + "/summary.txt", text);
  log.always(text);
  if (!summary.isotropic_converged)
    log.warning("the isotropic stage reached its step limit before the stress tolerance");
  // A signal during the post-processing: the test's results are complete.
  auto stop_if_interrupted = [&]()
  {
    if (const int sig = interrupt_signal())
      throw Interrupted(
          sig,
          interrupted_message(sig, sim.step_count, "after the loading",
                              "; the results of the test are complete, the "
                              "post-processing (plots, maps, calibration) was not done"));
  };
  stop_if_interrupted();
  if (rp.output.plots)
    plot_biaxial(dir, csv_name, shear);
  stop_if_interrupted();
  post_process<dim>(rp, sim, dir);
  stop_if_interrupted();
  if (!shear && rp.calibration.enabled)
  {
    LinkOptions lo;
    lo.initial_fraction = rp.calibration.initial_fraction;
    lo.initial_strain_range = rp.calibration.initial_strain_range;
    lo.window = rp.calibration.dilatancy_window;
    lo.internal_length = rp.calibration.internal_length;
    lo.void_ratio = rp.calibration.void_ratio;
    lo.plots = rp.output.plots;
    try
    {
      log.info(run_calibration_link(read_biaxial_curve(csv_path), lo, dir));
    }
    catch (const std::exception& e)
    {
      // The DEM results stand on their own; report why the link failed.
      log.info(std::string("calibration link not possible for this curve: ") + e.what());
      write_file_atomically(dir + "/calibration.txt",
                            std::string("calibration link not possible: ") + e.what() +
                                "\n");
    }
  }
}

/// Estimated memory of the run [bytes]: the simulation, the generation's
/// scratch arrays and the contact lists of the output.
template <int dim>
double estimate_run_memory(double n, unsigned int n_walls, unsigned int threads)
{
  return Simulation<dim>::estimate_memory_bytes(n, n_walls, threads) +
         n * (2 * sizeof(double) + sizeof(Vec<dim>) + 28) // generation
         + n * 4 * sizeof(ContactInfo<dim>);              // contacts() at output
}
} // namespace

void run_parameter_file(const std::string& file,
                        const std::vector<std::string>& overrides)
{
  RunOptions o;
  o.file = file;
  o.overrides = overrides;
  o.command_line = {"cosserat-dem", file};
  run_parameter_file(o);
}

void run_parameter_file(const RunOptions& options)
{
  const std::string& file = options.file;
  Log& log = run_log();
  log.quiet = options.quiet;
  dealii::ParameterHandler prm;
  RunParameters rp = read_run_parameters(file, prm, options.overrides);
  log.progress_interval = std::max(rp.experiment.progress_interval, 0.1);
  const bool restart = !options.restart.empty();
  const bool overwrite = options.overwrite || rp.output.overwrite;
  // {Subsection/Entry} in the directory name, from the values of this run.
  {
    const auto entries = flatten_parameters(prm);
    const std::map<std::string, std::string> values(entries.begin(), entries.end());
    rp.output.directory =
        expand_placeholders(rp.output.directory, "Output/Directory",
                            [&](const std::string& name)
                            {
                              const auto it = values.find(name);
                              if (it == values.end())
                                throw std::runtime_error("no such entry");
                              return it->second;
                            });
    if (rp.output.directory.empty())
      throw InputError(file +
                       ": entry 'Output/Directory' is empty after its placeholders");
  }
  if (restart)
    rp.output.directory = options.restart;
  // Relative particle files are taken from the parameter file's directory.
  if (!rp.particle_file.empty() && fs::path(rp.particle_file).is_relative())
  {
    const fs::path base = fs::path(file).parent_path();
    const fs::path candidate = base / rp.particle_file;
    if (fs::exists(candidate))
      rp.particle_file = candidate.string();
  }
  if (rp.test == TestKind::free_motion && !fs::exists(rp.particle_file))
    throw InputError(file + ": entry 'Sample/Particle file': cannot find '" +
                     rp.particle_file + "'");
  std::size_t n_particles = rp.experiment.generation.n_particles;
  if (rp.test == TestKind::free_motion)
  {
    n_particles =
        rp.dimension == 2 ? validate_free_motion<2>(rp) : validate_free_motion<3>(rp);
  }
  else if (n_particles < 10)
    log.warning(file + ": entry 'Sample/Number of particles' = " +
                std::to_string(n_particles) + ": a " + rp.test_name +
                " test of so few particles runs, but its stresses and strains say little "
                "about a granular material (use hundreds or more)");
  // A job that cannot fit is refused before anything is allocated or written.
  {
    const unsigned int walls =
        rp.test == TestKind::free_motion
            ? static_cast<unsigned int>(rp.free_motion.walls.size() +
                                        (rp.free_motion.box ? 2 * rp.dimension : 0))
            : 2 * rp.dimension;
    const double need = rp.dimension == 2
                            ? estimate_run_memory<2>(n_particles, walls, rp.threads)
                            : estimate_run_memory<3>(n_particles, walls, rp.threads);
    const std::uint64_t available = available_memory_bytes();
    log.info("memory estimate: " + format_bytes(need) + " for " +
             std::to_string(n_particles) + " particles (available: " +
             (available ? format_bytes(available) : std::string("unknown")) + ")");
    if (available > 0 && need > static_cast<double>(available))
    {
      const std::string entry = rp.test == TestKind::free_motion
                                    ? "Sample/Particle file"
                                    : "Sample/Number of particles";
      const std::string message =
          file + ": entry '" + entry + "' = " +
          (rp.test == TestKind::free_motion ? rp.particle_file
                                            : std::to_string(n_particles)) +
          ": the job needs about " + format_bytes(need) + " of memory, but only " +
          format_bytes(available) +
          " are available; use fewer particles, or give --force to run anyway";
      if (!options.force)
        throw InputError(message);
      log.warning(message + " (--force: running anyway)");
    }
  }
  RunContext ctx;
  ctx.options = &options;
  ctx.parameters = parameters_outside_output(prm);
  std::string checkpoint;
  const std::string& dir = rp.output.directory;
  if (restart)
  {
    const std::string path = checkpoint_path(dir);
    if (!fs::is_regular_file(path))
      throw InputError(
          "--restart " + dir + ": no checkpoint (" + path +
          "); a biaxial or simple shear run writes one as 'Output/Checkpoint every "
          "steps' "
          "and 'Output/Checkpoint every minutes' say, and when it is interrupted by "
          "SIGINT or SIGTERM after the sample generation");
    {
      std::ifstream in(path, std::ios::binary);
      std::ostringstream s;
      s << in.rdbuf();
      checkpoint = s.str();
    }
    CheckpointHeader h;
    try
    {
      std::istringstream in(checkpoint);
      h = read_checkpoint_header(in);
    }
    catch (const std::exception& e)
    {
      throw InputError("--restart " + dir + ": " + path + ": " + e.what());
    }
    if (h.build != version_text("cosserat-dem"))
      log.warning("the checkpoint was written by " + h.build + ", this is " +
                  version_text("cosserat-dem") +
                  ": the continuation is exact only with the same build");
    const std::string diff = first_parameter_difference(h.parameters, ctx.parameters);
    if (!diff.empty())
      throw InputError(file + ": " + diff +
                       "; a restart continues the same run, only entries of the Output "
                       "subsection may change (--restart " +
                       dir + ")");
    ctx.checkpoint = &checkpoint;
  }
  else
    check_output_directory(dir, "Output/Directory", overwrite);

  // Everything is validated: now write.
  if (restart)
  {
    std::ofstream info(dir + "/" + run_info_file, std::ios::app);
    info << "--- restart\n" << run_info_text("cosserat-dem", options.command_line);
  }
  else
    prepare_output_directory(dir, "Output/Directory", overwrite, "cosserat-dem",
                             options.command_line);
  log.open(dir + "/log.txt");
  write_used_parameters(prm, dir + "/parameters_used.prm");
  log.info("cosserat-dem: " + rp.test_name + " in " + std::to_string(rp.dimension) +
           "D, output in " + dir);
  if (rp.dimension == 2)
    run_test<2>(rp, dir, ctx);
  else
    run_test<3>(rp, dir, ctx);
}

int cosserat_dem_main(int argc, char** argv)
{
  const std::string usage =
      "usage: cosserat-dem FILE.prm [--set \"Subsection/Entry=value\"]... [--overwrite]\n"
      "           [--restart DIR] [--force] [--quiet]\n"
      "           --overwrite   replace the earlier run in Output/Directory\n"
      "           --restart DIR continue the run in DIR from its checkpoint\n"
      "           --force       run even if the memory estimate exceeds the available\n"
      "           --quiet       only progress lines and the summary\n"
      "       cosserat-dem calibrate RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial] "
      "[--overwrite]\n"
      "           (default biaxial: the DEM biaxial tests are plane strain)\n"
      "       cosserat-dem --parameters   (every entry with its default and help)\n"
      "       cosserat-dem --version\n";
  try
  {
    if (argc < 2)
    {
      std::cerr << usage;
      return 2;
    }
    const std::string a1 = argv[1];
    if (a1 == "--help" || a1 == "-h")
    {
      std::cout << usage;
      return 0;
    }
    if (a1 == "--version")
    {
      std::cout << version_text("cosserat-dem") << "\n";
      return 0;
    }
    if (a1 == "--parameters" || a1 == "--print-parameters")
    {
      dealii::ParameterHandler prm;
      declare_run_parameters(prm);
      prm.print_parameters(std::cout, dealii::ParameterHandler::PRM);
      return 0;
    }
    if (a1 == "calibrate")
    {
      if (argc < 3)
      {
        std::cerr << usage;
        return 2;
      }
      // RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial], in any order after RESULT.csv
      std::string csv, out_dir;
      LinkOptions options;
      bool overwrite = false;
      for (int i = 2; i < argc; ++i)
      {
        const std::string a = argv[i];
        if (a == "--overwrite")
        {
          if (overwrite)
          {
            std::cerr << "cosserat-dem calibrate: option --overwrite is given twice\n";
            return 2;
          }
          overwrite = true;
        }
        else if (a == "--test")
        {
          const std::string t = i + 1 < argc ? argv[++i] : "";
          if (t != "biaxial" && t != "triaxial")
          {
            std::cerr << "cosserat-dem calibrate: argument --test = '" << t
                      << "' is not allowed: it must be biaxial (plane strain, the "
                         "default for the DEM biaxial tests) or triaxial (eq. 3.43)\n";
            return 2;
          }
          options.test = t == "biaxial" ? LinkTest::biaxial : LinkTest::triaxial;
        }
        else if (a.rfind("--", 0) == 0)
        {
          std::cerr << "cosserat-dem calibrate: unknown argument '" << a
                    << "'; allowed: RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial] "
                       "[--overwrite]\n";
          return 2;
        }
        else if (csv.empty())
          csv = a;
        else if (out_dir.empty())
          out_dir = a;
        else
        {
          std::cerr << "cosserat-dem calibrate: unexpected argument '" << a << "'\n"
                    << usage;
          return 2;
        }
      }
      if (csv.empty())
      {
        std::cerr << usage;
        return 2;
      }
      std::vector<CurvePoint> curve;
      try
      {
        curve = read_biaxial_curve(csv);
      }
      catch (const std::exception& e)
      {
        std::cerr << "cosserat-dem calibrate: " << e.what() << "\n";
        return 2;
      }
      const std::string dir =
          !out_dir.empty() ? out_dir
                           : (fs::path(csv).parent_path() / "calibration").string();
      const fs::path target = dir.empty() ? "." : dir;
      const bool existed = fs::exists(target);
      // the output policy of the runs: an empty or new folder, or an earlier
      // run replaced with --overwrite
      try
      {
        prepare_output_directory(target.string(), "OUTPUT_DIR", overwrite,
                                 "cosserat-dem calibrate",
                                 std::vector<std::string>(argv, argv + argc));
      }
      catch (const InputError& e)
      {
        std::cerr << "cosserat-dem calibrate: " << e.what() << "\n";
        return 2;
      }
      // A refused calibration leaves nothing behind, not even the directory.
      auto refuse = [&](const std::exception& e)
      {
        std::cerr << "cosserat-dem calibrate: " << csv << ": " << e.what() << "\n";
        std::error_code ec;
        if (!existed)
          fs::remove_all(target, ec);
        else
          fs::remove(target / run_info_file, ec);
        return 2;
      };
      try
      {
        std::cout << run_calibration_link(curve, options, target.string());
      }
      catch (const std::invalid_argument& e)
      {
        return refuse(e);
      }
      catch (const std::runtime_error& e)
      {
        return refuse(e);
      }
      return 0;
    }
    // FILE.prm [--set "Subsection/Entry=value"]... [--overwrite] [--restart DIR] ...
    const std::vector<std::string> args(argv + 1, argv + argc);
    RunOptions options;
    options.command_line.assign(argv, argv + argc);
    for (std::size_t i = 0; i < args.size(); ++i)
    {
      if (take_override(args, i, options.overrides))
        continue;
      auto once = [&](bool& flag)
      {
        if (flag)
          throw InputError("option " + args[i] + " is given twice\n" + usage);
        flag = true;
      };
      if (args[i] == "--overwrite")
        once(options.overwrite);
      else if (args[i] == "--force")
        once(options.force);
      else if (args[i] == "--quiet")
        once(options.quiet);
      else if (args[i] == "--restart")
      {
        if (!options.restart.empty())
          throw InputError("option --restart is given twice\n" + usage);
        if (i + 1 >= args.size() || args[i + 1].empty())
          throw InputError("--restart needs the directory of the run to continue\n" +
                           usage);
        options.restart = args[++i];
      }
      else if (args[i].rfind("--", 0) == 0 || !options.file.empty())
        throw InputError("unexpected argument '" + args[i] + "'\n" + usage);
      else
        options.file = args[i];
    }
    if (options.file.empty())
      throw InputError("no parameter file\n" + usage);
    if (options.restart.size() && options.overwrite)
      throw InputError("--restart continues a run and --overwrite replaces it: give one");
    // SIGINT/SIGTERM stop the run at the next safe point (see Interrupted).
    install_interrupt_handlers();
    run_parameter_file(options);
    return 0;
  }
  catch (const Interrupted& e)
  {
    run_log().error(e.what());
    return interrupt_exit_status(e.signal);
  }
  catch (const InputError& e)
  {
    run_log().error(std::string("cosserat-dem: bad input: ") + e.what());
    return 2;
  }
  catch (const InstabilityError& e)
  {
    // The stop reason goes to stderr and the log file of the run.
    run_log().error(std::string("cosserat-dem: run stopped: ") + e.what());
    return 3;
  }
  catch (const std::exception& e)
  {
    run_log().error(std::string("cosserat-dem: error: ") + e.what());
    return 1;
  }
}
} // namespace cosserat::dem
