#include "dem/app/run.h"

#include "common/parameter_file.h"
#include "common/version.h"

#include "dem/app/calibration_link.h"
#include "dem/app/dem_parameters.h"
#include "dem/engine/averaging.h"
#include "dem/engine/experiments.h"
#include "dem/engine/field_maps.h"
#include "dem/engine/particle_io.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace cosserat::dem
{
namespace fs = std::filesystem;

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

void write_biaxial_header(std::ostream& out, int dim, const std::string& test)
{
  out << "# cosserat-dem " << test << " (" << dim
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
  out.flush();
}

void write_shear_header(std::ostream& out, int dim)
{
  out << "# cosserat-dem simple shear (" << dim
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
  out.flush();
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
    std::cout << "gnuplot not available: stress_strain.gp written, no PNG\n";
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
      lo[d] = std::min(lo[d], sim.x[i][d] - sim.r[i]);
      hi[d] = std::max(hi[d], sim.x[i][d] + sim.r[i]);
    }
    d50 += 2 * sim.r[i];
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
    std::ofstream out(dir + "/stress_asymmetry.csv");
    out << "# Table 2.1: median skew stress over principal stresses, inside and outside "
           "the band "
           "(band = highest fifth of the local spin magnitude)\n"
        << "d_a_over_d50,inside_s_over_sigma1,inside_s_over_sigma3,outside_s_over_sigma1,"
           "outside_s_over_sigma3,n_inside,n_outside\n";
    for (const auto& r : rows)
      out << r.diameter_over_d50 << ',' << r.inside_s_sigma1 << ',' << r.inside_s_sigma3
          << ',' << r.outside_s_sigma1 << ',' << r.outside_s_sigma3 << ',' << r.n_inside
          << ',' << r.n_outside << '\n';
    std::cout << "stress asymmetry (Table 2.1) written to stress_asymmetry.csv\n";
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
    std::cout << "averages on " << g.size()
              << " grid points written to grid_averages.csv/.vtu\n";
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
  Vec<dim> lo = sim.x[0], hi = sim.x[0];
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    v_max = std::max(v_max, norm(sim.v[i]));
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = std::min(lo[d], sim.x[i][d] - sim.r[i]);
      hi[d] = std::max(hi[d], sim.x[i][d] + sim.r[i]);
    }
  }
  double wall = 0;
  for (const auto& wl : sim.walls)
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
void validate_free_motion(const RunParameters& rp)
{
  Simulation<dim> sim(rp.contact);
  add_free_motion_walls<dim>(rp, sim);
  read_particles_csv<dim>(rp.particle_file, sim);
  choose_free_motion_step<dim>(rp, sim);
}

template <int dim>
void run_test(const RunParameters& rp, const std::string& dir)
{
  Simulation<dim> sim(rp.contact);
  sim.set_threads(rp.threads);
  Snapshots<dim> snaps{dir, rp.output.vtu};
  auto progress = [](const std::string& s) { std::cout << s << std::endl; };

  if (rp.test == TestKind::free_motion)
  {
    add_free_motion_walls<dim>(rp, sim);
    const std::size_t n = read_particles_csv<dim>(rp.particle_file, sim);
    Vec<dim> g;
    for (int d = 0; d < dim; ++d)
      g[d] = rp.free_motion.gravity[d];
    sim.set_gravity(g);
    const TimeStepChoice ts = choose_free_motion_step<dim>(rp, sim);
    sim.set_time_step(ts.dt);
    const double dt = ts.dt;
    std::cout << "time step " << dt << " s: " << ts.reason << std::endl;
    std::ofstream csv(dir + "/energy.csv");
    csv << std::setprecision(12);
    csv << "# free motion of " << n
        << " particles; energies in J; wall_work_J = work done "
        << "by the moving walls on the particles\n"
        << "step,time_s,kinetic_J,elastic_J,gravitational_J,total_J,wall_work_J,n_"
           "contacts\n";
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
    double wall_work = 0;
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
        if (row)
          csv << sim.step_count << ',' << sim.time << ',' << ke << ',' << ee << ',' << ge
              << ',' << ke + ee + ge << ',' << wall_work << ',' << sim.n_contacts()
              << '\n';
      }
      if (snap)
        snaps.write(sim);
      if (s < steps)
      {
        sim.step();
        // Work of the walls on the particles: -F_wall . v_wall dt (walls translate).
        for (const auto& wl : sim.walls)
          wall_work -= dot(wl.force, wl.velocity) * dt;
      }
    }
    write_particles_csv<dim>(dir + "/particles_final.csv", sim);
    std::cout << "free motion: " << steps << " steps of " << dt
              << " s; energy.csv, particles_final.csv\n";
    return;
  }

  const bool shear = rp.test == TestKind::simple_shear;
  const std::string csv_name = shear ? "dem_simple_shear.csv" : "dem_biaxial.csv";
  std::ofstream csv(dir + "/" + csv_name);
  if (!csv)
    throw std::runtime_error("cannot write " + dir + "/" + csv_name);
  csv << std::setprecision(9);
  if (shear)
    write_shear_header(csv, dim);
  else
    write_biaxial_header(csv, dim, rp.test_name);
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
    shear ? write_shear_row(csv, r) : write_biaxial_row(csv, r);
  };
  obs.progress = progress;
  double d_mean = 2 * rp.experiment.generation.mean_radius;
  unsigned int rotation_maps = 0;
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
      for (auto& th : sim.rotation)
        th = {};
      std::cout << "pore-ratio map of the prepared sample written to pore_ratio_map.csv"
                << std::endl;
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
  const auto summary = shear ? run_simple_shear_test<dim>(sim, rp.experiment, obs)
                             : run_biaxial_test<dim>(sim, rp.experiment, obs);
  csv.close();
  write_particles_csv<dim>(dir + "/particles_final.csv", sim);
  {
    std::ofstream s(dir + "/summary.txt");
    s << "test: " << rp.test_name << " (" << dim << "D)\n"
      << "particles: " << summary.n_particles << "\n"
      << "time step: " << summary.time_step << " s\n"
      << "generation: pore ratio " << summary.generation.pore_ratio
      << ", relaxation steps " << summary.generation.relaxation_steps
      << (summary.generation.relaxed ? " (static)" : " (step limit)") << "\n"
      << "isotropic stage: " << summary.isotropic_steps << " steps"
      << (summary.isotropic_converged ? " (converged)" : " (step limit reached)") << "\n"
      << "loading stage: " << summary.loading_steps << " steps\n"
      << "threads: " << sim.threads() << "\n"
      << "wall time: " << summary.wall_seconds << " s\n";
  }
  {
    std::ifstream in(dir + "/summary.txt");
    std::cout << in.rdbuf();
  }
  if (!summary.isotropic_converged)
    std::cout << "warning: the isotropic stage reached its step limit before the stress "
                 "tolerance\n";
  if (rp.output.plots)
    plot_biaxial(dir, csv_name, shear);
  post_process<dim>(rp, sim, dir);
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
      std::cout << run_calibration_link(read_biaxial_curve(dir + "/" + csv_name), lo,
                                        dir);
    }
    catch (const std::exception& e)
    {
      // The DEM results stand on their own; report why the link failed.
      std::cout << "calibration link not possible for this curve: " << e.what() << "\n";
      std::ofstream(dir + "/calibration.txt")
          << "calibration link not possible: " << e.what() << "\n";
    }
  }
}
} // namespace

void run_parameter_file(const std::string& file,
                        const std::vector<std::string>& overrides)
{
  dealii::ParameterHandler prm;
  RunParameters rp = read_run_parameters(file, prm, overrides);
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
  if (rp.test == TestKind::free_motion)
  {
    if (rp.dimension == 2)
      validate_free_motion<2>(rp);
    else
      validate_free_motion<3>(rp);
  }
  // Everything is validated: now write.
  fs::create_directories(rp.output.directory);
  write_used_parameters(prm, rp.output.directory + "/parameters_used.prm");
  std::cout << "cosserat-dem: " << rp.test_name << " in " << rp.dimension
            << "D, output in " << rp.output.directory << std::endl;
  if (rp.dimension == 2)
    run_test<2>(rp, rp.output.directory);
  else
    run_test<3>(rp, rp.output.directory);
}

int cosserat_dem_main(int argc, char** argv)
{
  const std::string usage =
      "usage: cosserat-dem FILE.prm [--set \"Subsection/Entry=value\"]...\n"
      "       cosserat-dem calibrate RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial]\n"
      "           (default biaxial: the DEM biaxial tests are plane strain)\n"
      "       cosserat-dem --parameters   (every entry with its default and help)\n"
      "       cosserat-dem --version\n";
  try
  {
    if (argc < 2)
    {
      std::cerr << usage;
      return 1;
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
        return 1;
      }
      // RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial], in any order after RESULT.csv
      std::string csv, out_dir;
      LinkOptions options;
      for (int i = 2; i < argc; ++i)
      {
        const std::string a = argv[i];
        if (a == "--test")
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
                    << "'; allowed: RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial]\n";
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
        return 1;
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
      fs::create_directories(target);
      // A refused calibration leaves nothing behind, not even the directory.
      auto refuse = [&](const std::exception& e)
      {
        std::cerr << "cosserat-dem calibrate: " << csv << ": " << e.what() << "\n";
        std::error_code ec;
        if (!existed && fs::is_empty(target, ec))
          fs::remove(target, ec);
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
    // FILE.prm [--set "Subsection/Entry=value"]...
    const std::vector<std::string> args(argv + 1, argv + argc);
    std::string file;
    std::vector<std::string> overrides;
    for (std::size_t i = 0; i < args.size(); ++i)
    {
      if (take_override(args, i, overrides))
        continue;
      if (args[i].rfind("--", 0) == 0 || !file.empty())
        throw InputError("unexpected argument '" + args[i] + "'\n" + usage);
      file = args[i];
    }
    run_parameter_file(file, overrides);
    return 0;
  }
  catch (const InputError& e)
  {
    std::cerr << "cosserat-dem: bad input: " << e.what() << "\n";
    return 2;
  }
  catch (const InstabilityError& e)
  {
    std::cerr << "cosserat-dem: run stopped: " << e.what() << "\n";
    return 3;
  }
  catch (const std::exception& e)
  {
    std::cerr << "cosserat-dem: error: " << e.what() << "\n";
    return 1;
  }
}
} // namespace cosserat::dem
