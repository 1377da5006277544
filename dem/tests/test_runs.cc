// cosserat-dem runs that must not go wrong silently: checked checkpoints, a
// failed write, free motion with progress and restarts, prestressed files
// read back, and the messages on bad input.
#include "dem/tests/command_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace dem_test;

namespace
{
/// Flip @p n bytes of @p file at its middle.
void corrupt(const fs::path& file, int n = 8)
{
  std::string s = slurp(file);
  ASSERT_GT(s.size(), 100u);
  for (int k = 0; k < n; ++k)
    s[s.size() / 2 + k] ^= 0x5a;
  std::ofstream(file, std::ios::binary) << s;
}

/// Largest overlap of the particles of a 3D particle CSV, over the smaller radius.
double worst_overlap_3d(const fs::path& csv)
{
  std::vector<std::array<double, 4>> p;
  for (const auto& line : data_lines(slurp(csv)))
  {
    const auto c = cells(line);
    p.push_back({std::stod(c[0]), std::stod(c[1]), std::stod(c[2]), std::stod(c[3])});
  }
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
    {
      const double dx = p[i][0] - p[j][0], dy = p[i][1] - p[j][1], dz = p[i][2] - p[j][2];
      const double overlap = p[i][3] + p[j][3] - std::sqrt(dx * dx + dy * dy + dz * dz);
      worst = std::max(worst, overlap / std::min(p[i][3], p[j][3]));
    }
  return worst;
}

/// A free-motion run of a 30 x 30 lattice of touching disks, shaken, in a
/// box: about 1 s and 10^4 steps.
std::string shaken_lattice(const fs::path& d, const std::string& extra = "")
{
  std::ostringstream csv;
  csv << "x,y,r,vx,vy,w\n";
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j)
      csv << i * 1.99e-3 << ',' << j * 1.99e-3 << ",0.001,"
          << 0.05 * ((i * 7 + j * 3) % 5 - 2) << ',' << 0.05 * ((i * 3 + j * 5) % 5 - 2)
          << ",0\n";
  write(d / "p.csv", csv.str());
  return "set Threads = 1\nset Test = free motion\n"
         "subsection Contact\n set Normal stiffness = 1e7\n set Local damping = 0\n"
         " set Restitution coefficient = 0.9\nend\n"
         "subsection Sample\n set Particle file = p.csv\nend\n"
         "subsection Free motion\n set End time = 0.02\n set Snapshots = 4\n set Box = "
         "true\n"
         " set Lower corner = -0.0011, -0.0011, 0\n set Upper corner = 0.0588, 0.0588, "
         "0\n"
         "end\n"
         "subsection Output\n set Directory = " +
         (d / "out").string() + "\n set Progress interval = 0.1\n" + extra + "end\n";
}
} // namespace

TEST(DemRuns, CorruptedOrTruncatedCheckpointsAreRefusedAndTheEarlierOneIsKept)
{
  const auto d = scratch("runs_checkpoint");
  const auto out = d / "out";
  write(d / "run.prm", biaxial_prm(out.string(), " set Checkpoint every steps = 2000\n"));
  ASSERT_EQ(run("'" + (d / "run.prm").string() + "' --quiet", d / "log"), 0)
      << slurp(d / "log");
  const fs::path last = out / "checkpoint" / "checkpoint.bin",
                 previous = out / "checkpoint" / "checkpoint_previous.bin";
  ASSERT_TRUE(fs::exists(last));
  ASSERT_TRUE(fs::exists(previous));
  const std::string csv = slurp(out / "dem_biaxial.csv");
  const std::string good_previous = slurp(previous);
  const std::string restart =
      "'" + (d / "run.prm").string() + "' --restart '" + out.string() + "'";
  for (const bool truncate : {false, true})
  {
    if (truncate)
      fs::resize_file(last, fs::file_size(last) / 2);
    else
      corrupt(last);
    const std::string info = slurp(out / "run_info.txt"), log = slurp(out / "log.txt");
    const std::string bad = slurp(last);
    EXPECT_EQ(run(restart, d / "log_bad"), 2) << slurp(d / "log_bad");
    const std::string message = slurp(d / "log_bad");
    EXPECT_NE(
        message.find(last.string() + (truncate ? " is truncated" : " is corrupted")),
        std::string::npos)
        << message;
    EXPECT_NE(message.find(previous.string() + " is intact"), std::string::npos)
        << message;
    // Nothing written: the run's files and both checkpoints are as they were.
    EXPECT_EQ(slurp(out / "run_info.txt"), info);
    EXPECT_EQ(slurp(out / "log.txt"), log);
    EXPECT_EQ(slurp(out / "dem_biaxial.csv"), csv);
    EXPECT_EQ(slurp(last), bad);
    EXPECT_EQ(slurp(previous), good_previous);
  }
  // The earlier checkpoint continues the run to the same end.
  fs::rename(previous, last);
  ASSERT_EQ(run(restart + " --quiet", d / "log_previous"), 0)
      << slurp(d / "log_previous");
  EXPECT_EQ(slurp(out / "dem_biaxial.csv"), csv);
}

TEST(DemRuns, AFailedWriteNamesTheReasonStopsTheRunAndLeavesNoTemporary)
{
  // A file-size limit of 50 kB: the first VTU files of 900 disks are larger.
  const auto d = scratch("runs_fsize");
  write(d / "run.prm", shaken_lattice(d));
  const int rc =
      run("'" + (d / "run.prm").string() + "'", d / "log", "prlimit --fsize=50000");
  const std::string log = slurp(d / "log");
  EXPECT_EQ(rc, 3) << log;
  const auto at = log.find("cannot write " + (d / "out").string() + "/");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_NE(log.find(".vtu: File too large", at), std::string::npos) << log;
  for (const auto& e : fs::directory_iterator(d / "out"))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

TEST(DemRuns, FreeMotionPrintsProgressAndRestartsFromItsCheckpoint)
{
  const auto d = scratch("runs_free_motion");
  write(d / "full.prm", shaken_lattice(d));
  ASSERT_EQ(run("'" + (d / "full.prm").string() + "'", d / "log_full"), 0)
      << slurp(d / "log_full");
  const std::string full_log = slurp(d / "log_full");
  EXPECT_NE(full_log.find("free motion: t "), std::string::npos) << full_log;
  EXPECT_NE(full_log.find(" / 0.02 s, step "), std::string::npos) << full_log;
  EXPECT_EQ(full_log.find("ETA -"), std::string::npos) << full_log;
  fs::rename(d / "out", d / "full");

  // Interrupted by SIGTERM once rows are written, then continued.
  write(d / "run.prm", shaken_lattice(d));
  const pid_t pid = spawn({(d / "run.prm").string()}, d / "log_int");
  ASSERT_TRUE(wait_until(
      pid, [&] { return data_lines(slurp(d / "out" / "energy.csv")).size() >= 30; }))
      << slurp(d / "log_int");
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143) << slurp(d / "log_int");
  EXPECT_NE(slurp(d / "log_int").find("--restart"), std::string::npos);
  ASSERT_TRUE(fs::exists(d / "out" / "checkpoint" / "checkpoint.bin"));
  ASSERT_EQ(
      run("'" + (d / "run.prm").string() + "' --restart '" + (d / "out").string() + "'",
          d / "log_restart"),
      0)
      << slurp(d / "log_restart");
  EXPECT_NE(slurp(d / "log_restart").find("restarted from the checkpoint at step "),
            std::string::npos);
  for (const char* f : {"energy.csv", "particles_final.csv", "particles.pvd",
                        "particles_0002.vtu", "contacts_0004.vtu"})
    EXPECT_EQ(slurp(d / "out" / f), slurp(d / "full" / f)) << f;
}

TEST(DemRuns, TheFinalStateOfA3DBiaxialTestIsReadBackForFreeMotion)
{
  // dem_biaxial_3d.prm, smaller and shorter: its particles_final.csv is a
  // prestressed packing with overlaps above the old 10 % limit.
  const auto d = scratch("runs_prestressed");
  ASSERT_EQ(run("'" COSSERAT_DEM_PARAMETER_DIR "/dem_biaxial_3d.prm' --quiet --set "
                "Threads=1 --set 'Sample/Number of particles=300' --set 'Loading/Final "
                "strain=0.05' --set 'Calibration/Enabled=false' --set 'Output/VTU=false' "
                "--set 'Output/Plots=false' --set 'Output/Averaging study=false' --set "
                "'Output/Grid spacing=0' --set 'Output/Map spacing=0' --set "
                "'Output/Directory=" +
                    (d / "biaxial").string() + "'",
                d / "log_biaxial"),
            0)
      << slurp(d / "log_biaxial");
  EXPECT_GT(worst_overlap_3d(d / "biaxial" / "particles_final.csv"), 0.1);
  write(d / "free.prm",
        "set Dimension = 3\nset Test = free motion\nset Threads = 1\n"
        "subsection Contact\n set Normal stiffness = 1e6\n"
        " set Friction coefficient = 0.577\n set Local damping = 0.7\nend\n"
        "subsection Sample\n set Particle file = " +
            (d / "biaxial" / "particles_final.csv").string() +
            "\nend\n"
            "subsection Free motion\n set End time = 1e-3\n"
            " set Snapshots = 0\nend\nsubsection Output\n set Directory = " +
            (d / "free").string() + "\nend\n");
  EXPECT_EQ(run("'" + (d / "free.prm").string() + "' --quiet", d / "log_free"), 0)
      << slurp(d / "log_free");
  // The elastic energy of the prestress is released, not created.
  const auto rows = data_lines(slurp(d / "free" / "energy.csv"));
  ASSERT_GT(rows.size(), 2u);
  EXPECT_GT(std::stod(cells(rows.front())[3]), 0.0); // elastic energy at the start
  EXPECT_LT(std::stod(cells(rows.back())[5]), std::stod(cells(rows.front())[5]));
}

TEST(DemRuns, BadInputNamesTheRealProblem)
{
  const auto d = scratch("runs_bad_input");
  write(d / "p.csv", "0,0,0.001,0,0,0\n0.003,0,0.001,0,0,0\n");
  // Free motion of no time.
  write(d / "zero.prm", free_motion_prm((d / "zero").string()));
  EXPECT_EQ(run_in(d, "zero.prm --set 'Free motion/End time=0'", d / "log_zero"), 2);
  EXPECT_NE(slurp(d / "log_zero").find("'Free motion/End time' = 0 is not allowed"),
            std::string::npos)
      << slurp(d / "log_zero");
  EXPECT_FALSE(fs::exists(d / "zero"));
  // A directory as particle file.
  fs::create_directories(d / "particles_dir");
  write(d / "dir.prm", "set Test = free motion\nsubsection Sample\n set Particle file = "
                       "particles_dir\nend\nsubsection Output\n set Directory = " +
                           (d / "dir").string() + "\nend\n");
  EXPECT_EQ(run_in(d, "dir.prm", d / "log_dir"), 2);
  EXPECT_NE(slurp(d / "log_dir").find("is a directory"), std::string::npos)
      << slurp(d / "log_dir");
  EXPECT_EQ(slurp(d / "log_dir").find("contains no particles"), std::string::npos);
  // calibrate given a run's directory.
  fs::create_directories(d / "a_run");
  write(d / "a_run" / "dem_biaxial.csv", "eps_axial\n");
  EXPECT_EQ(run_in(d, "calibrate a_run", d / "log_cal"), 2);
  EXPECT_NE(slurp(d / "log_cal").find("a_run is a directory"), std::string::npos)
      << slurp(d / "log_cal");
  EXPECT_NE(slurp(d / "log_cal").find("did you mean a_run/dem_biaxial.csv"),
            std::string::npos)
      << slurp(d / "log_cal");
  // Without Output/Directory a run writes into results/dem_{Test}.
  write(d / "default.prm", free_motion_prm("results/dem_{Test}"));
  std::string prm = slurp(d / "default.prm");
  prm = prm.substr(0, prm.find("subsection Output"));
  write(d / "default.prm", prm);
  EXPECT_EQ(run_in(d, "default.prm --quiet", d / "log_default"), 0)
      << slurp(d / "log_default");
  EXPECT_TRUE(fs::exists(d / "results" / "dem_free_motion" / "energy.csv"));
}

TEST(DemRuns, ACalibrationFromOneDiskWarns)
{
  // One disk between the walls: the walls carry the "sample", whose volume
  // follows the axial strain (psi near -80 deg) and whose constants describe
  // no soil. Both calibrations warn (the plane-strain one also refuses).
  const auto d = scratch("runs_one_disk");
  ASSERT_EQ(run("'" COSSERAT_DEM_PARAMETER_DIR "/dem_biaxial.prm' --quiet --set "
                "Threads=1 --set 'Sample/Number of particles=1' --set "
                "'Calibration/Enabled=false' --set 'Output/Plots=false' --set "
                "'Output/Directory=" +
                    (d / "one").string() + "'",
                d / "log_run"),
            0)
      << slurp(d / "log_run");
  const std::string csv = (d / "one" / "dem_biaxial.csv").string();
  EXPECT_EQ(run("calibrate '" + csv + "' '" + (d / "ps").string() + "'", d / "log_ps"),
            2);
  EXPECT_NE(slurp(d / "log_ps").find("warning: the dilatancy angle psi = -"),
            std::string::npos)
      << slurp(d / "log_ps");
  EXPECT_EQ(run("calibrate '" + csv + "' '" + (d / "tx").string() + "' --test triaxial",
                d / "log_tx"),
            0)
      << slurp(d / "log_tx");
  EXPECT_NE(slurp(d / "log_tx").find("warning: the calibrated constants"),
            std::string::npos)
      << slurp(d / "log_tx");
  EXPECT_NE(slurp(d / "tx" / "calibrated_material.prm").find("# WARNING: "),
            std::string::npos);
}
