#include "dem/app/element_test.h"

#include "common/binary_io.h"
#include "common/interrupt.h"
#include "common/run_directory.h"
#include "common/version.h"
#include "dem/app/calibration_link.h"
#include "dem/app/checkpoint.h"
#include "dem/app/lammps_export.h"
#include "dem/app/run_log.h"
#include "dem/app/test_output.h"
#include "dem/engine/computes.h"
#include "dem/engine/experiments.h"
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
} // namespace

template <int dim>
void run_element_test(const RunParameters& rp, const std::string& dir,
                      const RunContext& ctx)
{
  Log& log = run_log();
  const auto wall_start = Clock::now();
  Simulation<dim> sim(rp.contact);
  sim.set_threads(rp.threads);
  Snapshots<dim> snaps{dir, rp.output.vtu};
  OutputState out;
  const bool periodic = rp.test == TestKind::periodic_shear;
  const bool shear = rp.test == TestKind::simple_shear || periodic;
  const std::string csv_name = periodic ? "dem_periodic_shear.csv"
                               : shear  ? "dem_simple_shear.csv"
                                        : "dem_biaxial.csv";
  const std::string csv_path = dir + "/" + csv_name;
  ExperimentState resume_state;
  if (ctx.checkpoint)
  {
    std::istringstream in(ctx.checkpoint->body);
    read_raw(in, resume_state);
    sim.load_state(in);
    read_output_state(in, out);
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
    shear ? write_shear_header(h, dim, periodic)
          : write_biaxial_header(h, dim, rp.test_name);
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
  obs.warning = [&](const std::string& s) { log.warning(s); };
  // The computes: maps for the FE model at the snapshots, the averages on a
  // grid and the stress asymmetry at the end.
  std::vector<std::shared_ptr<Compute<dim>>> computes;
  {
    if (periodic)
      computes.push_back(shear_profile_compute<dim>(dir, 1.0));
    const double d_mean = 2 * rp.experiment.generation.mean_radius;
    const double spacing = rp.output.map_spacing * d_mean,
                 cell = rp.output.map_cell * d_mean;
    if (spacing > 0)
    {
      computes.push_back(pore_ratio_map_compute<dim>(dir, spacing, cell));
      computes.push_back(rotation_map_compute<dim>(dir, spacing, cell));
    }
    if (rp.output.averaging_study && !shear)
      computes.push_back(stress_asymmetry_compute<dim>(dir));
    if (rp.output.grid_spacing > 0)
      computes.push_back(grid_average_compute<dim>(dir, rp.output.grid_spacing,
                                                   rp.output.grid_averaging_diameter));
  }
  if (ctx.checkpoint)
    restore_computes(computes, out.computes);
  obs.snapshot = [&](const Simulation<dim>& s, const std::string& stage, unsigned int)
  {
    s.check_state();
    snaps.write(s);
    if (stage == "isotropic" && rp.output.lammps_export)
    {
      export_lammps_biaxial<dim>(dir + "/lammps", rp, s);
      log.info("the prepared sample and the axial loading written as a LAMMPS run to " +
               dir + "/lammps (run there: mpirun -np 2 lmp -in in.biaxial)");
    }
    for (const auto& line : notify(computes, s, stage))
      log.info(line);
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
    write_raw(c, st);
    s.save_state(c);
    OutputState o;
    o.csv = out.csv;
    o.snapshots = snaps.count;
    o.particles_pvd = snaps.particles.files();
    o.contacts_pvd = snaps.contacts.files();
    o.computes = save_computes(computes);
    o.wall_seconds =
        out.wall_seconds + std::chrono::duration<double>(now - wall_start).count();
    write_output_state(c, o);
    write_raw(c, checkpoint_magic);
    write_checkpoint(dir,
                     {version_text("cosserat-dem"), ctx.parameters, dim,
                      static_cast<std::int32_t>(rp.test),
                      Simulation<dim>::state_format()},
                     c.str());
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
  const auto summary =
      periodic ? run_periodic_shear_test<dim>(sim, rp.experiment, obs, resume)
      : shear  ? run_simple_shear_test<dim>(sim, rp.experiment, obs, resume)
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
          << curve_summary(out.csv, shear, summary) << "threads: " << sim.threads()
          << "\n"
          << "SIMD: " << sim.simd_description() << "\n"
          << "wall time: " << wall << " s"
          << (ctx.checkpoint ? " (over the restarts)" : "") << "\n"
          << "files: " << dir << "/" << csv_name
          << (periodic ? ", profile.csv, profile_NNNN.csv" : "")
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
  {
    plot_biaxial(dir, csv_name, shear);
    if (periodic)
      plot_profile(dir);
  }
  stop_if_interrupted();
  for (const auto& line : notify(computes, sim, "end"))
    log.info(line);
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
      std::vector<std::string> warnings;
      log.info(run_calibration_link(read_biaxial_curve(csv_path), lo, dir, &warnings));
      for (const auto& w : warnings)
        log.warning("calibration: " + w);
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

template void run_element_test<2>(const RunParameters&, const std::string&,
                                  const RunContext&);
template void run_element_test<3>(const RunParameters&, const std::string&,
                                  const RunContext&);
} // namespace cosserat::dem
