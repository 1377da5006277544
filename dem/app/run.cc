#include "dem/app/run.h"

#include "common/atomic_file.h"
#include "common/exit_status.h"
#include "common/interrupt.h"
#include "common/memory.h"
#include "common/parameter_file.h"
#include "common/run_directory.h"
#include "common/version.h"
#include "dem/app/calibrate_command.h"
#include "dem/app/checkpoint.h"
#include "dem/app/dem_parameters.h"
#include "dem/app/element_test.h"
#include "dem/app/free_motion.h"
#include "dem/app/lammps_command.h"
#include "dem/app/run_log.h"
#include "dem/engine/simulation.h"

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
  if (rp.test == TestKind::free_motion && fs::is_directory(rp.particle_file))
    throw InputError(file + ": entry 'Sample/Particle file' = " + rp.particle_file +
                     " is a directory; it must be a CSV file of particles (the "
                     "particles_final.csv of a run, for example)");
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
  Checkpoint checkpoint;
  const std::string& dir = rp.output.directory;
  if (restart)
  {
    lock_run_directory(dir, "--restart", "cosserat-dem"); // one run per directory
    const std::string path = checkpoint_path(dir);
    if (!fs::exists(path) && !fs::exists(previous_checkpoint_path(dir)))
      throw InputError(
          "--restart " + dir + ": no checkpoint (" + path +
          "); a run writes one as 'Output/Checkpoint every steps' and 'Output/Checkpoint "
          "every minutes' say, and when it is interrupted by SIGINT or SIGTERM (a "
          "biaxial or simple shear test after its sample generation)");
    // The whole file is verified (size, checksum, format) before anything is
    // written; a bad one is refused and both checkpoints are left as they are.
    try
    {
      checkpoint = read_checkpoint(path);
    }
    catch (const CheckpointError& e)
    {
      std::string earlier;
      const std::string previous = previous_checkpoint_path(dir);
      if (fs::exists(previous))
      {
        try
        {
          read_checkpoint(previous);
          earlier = "; the earlier checkpoint " + previous +
                    " is intact: to continue from it, move it to " + path +
                    " and restart";
        }
        catch (const CheckpointError& e2)
        {
          earlier = "; the earlier checkpoint is not usable either (" +
                    std::string(e2.what()) + ")";
        }
      }
      throw InputError("--restart " + dir +
                       ": the checkpoint cannot be used: " + e.what() + earlier);
    }
    const CheckpointHeader& h = checkpoint.header;
    const std::uint64_t format =
        rp.dimension == 2 ? Simulation<2>::state_format() : Simulation<3>::state_format();
    if (h.dim != rp.dimension || h.test != static_cast<std::int32_t>(rp.test) ||
        h.state_format != format)
      throw InputError("--restart " + dir + ": " + path +
                       " was written by another kind of run or engine (" + h.build +
                       "); a restart continues the same run with a build of the same "
                       "checkpoint format");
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
  if (rp.test == TestKind::free_motion)
    rp.dimension == 2 ? run_free_motion<2>(rp, dir, ctx)
                      : run_free_motion<3>(rp, dir, ctx);
  else if (rp.dimension == 2)
    run_element_test<2>(rp, dir, ctx);
  else
    run_element_test<3>(rp, dir, ctx);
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
      "       cosserat-dem lammps LAMMPS_RUN_DIR [OUTPUT_DIR] [--no-calibration] "
      "[--overwrite]\n"
      "           (read back a LAMMPS run of an export: 'Output/LAMMPS export')\n"
      "       cosserat-dem --parameters   (every entry with its default and help)\n"
      "       cosserat-dem --version\n" +
      exit_status_help(); // the list of the three programs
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
      return run_calibrate_command(argc, argv, usage);
    if (a1 == "lammps")
      return run_lammps_command(argc, argv, usage);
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
    // Beyond a file-size limit a write fails (and is reported) instead of
    // the process being killed.
    std::signal(SIGXFSZ, SIG_IGN);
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
  catch (const WriteError& e)
  {
    // A full disk or a file-size limit: the files written so far stay as
    // they were (each is replaced whole), the run stops.
    run_log().error(std::string("cosserat-dem: run stopped: ") + e.what());
    return 3;
  }
  catch (const OutputError& e)
  {
    // the same from the shared checked writes (common/output_file.h)
    run_log().error(std::string("cosserat-dem: run stopped: ") + e.what());
    return 3;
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
