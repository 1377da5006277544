// Reliability of cosserat-dem runs: the output-directory policy, atomic
// files, SIGTERM and kill -9 with --restart, the memory refusal, --quiet and
// the summary; and the exact restoration of a Simulation state.
#include "dem/engine/experiments.h"
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"
#include "dem/tests/command_line.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace cosserat::dem;

using namespace dem_test;

TEST(DemReliability, SaveAndLoadStateContinuesBitwise)
{
  // A settling packing on two threads (the parallel path): stepping on after
  // save_state and from a fresh Simulation after load_state give the same bits.
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.friction = 0.5;
  p.local_damping = 0.1;
  p.rolling_stiffness_ratio = 0.5;
  p.rolling_friction = 0.05;
  Simulation<2> a(p);
  a.set_threads(2);
  a.set_parallel_threshold(0);
  add_box_walls<2>(a, Vec<2>{}, Vec<2>{{0.02, 0.02}});
  a.set_gravity(Vec<2>{{0, -9.81}});
  SeededRandom rng(7);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      a.add_particle(
          Vec<2>{{0.0007 + 0.00115 * i + rng.uniform(0, 5e-5), 0.0007 + 0.00115 * j}},
          rng.uniform(0.00055, 0.0006), Vec<2>{{rng.uniform(-0.1, 0.1), 0}});
  a.set_time_step(0.2 * a.critical_time_step());
  a.walls()[3].velocity = Vec<2>{{0, -0.01}};
  a.step(400);
  std::stringstream state;
  a.save_state(state);
  a.step(600);
  Simulation<2> b;
  b.load_state(state);
  b.step(600);
  ASSERT_EQ(a.n_particles(), b.n_particles());
  ASSERT_GT(a.n_contacts(), 20u); // contacts with tangential and rolling history
  EXPECT_EQ(a.step_count, b.step_count);
  EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.positions().data(), b.positions().data(),
                        a.positions().size() * sizeof(a.positions()[0])),
            0);
  EXPECT_EQ(std::memcmp(a.velocities().data(), b.velocities().data(),
                        a.velocities().size() * sizeof(a.velocities()[0])),
            0);
  EXPECT_EQ(std::memcmp(a.spins().data(), b.spins().data(),
                        a.spins().size() * sizeof(a.spins()[0])),
            0);
  EXPECT_EQ(std::memcmp(&a.walls()[3].force, &b.walls()[3].force, sizeof(Vec<2>)), 0);
  EXPECT_EQ(a.n_neighbour_builds(), b.n_neighbour_builds());
  // A damaged stream is refused.
  std::stringstream junk("not a state");
  Simulation<2> c;
  EXPECT_THROW(c.load_state(junk), std::runtime_error);
}

TEST(DemReliability, MemoryEstimateGrowsWithParticlesAndThreads)
{
  const double one = Simulation<3>::estimate_memory_bytes(1e6, 6, 1);
  EXPECT_GT(one, 1e8); // hundreds of bytes per sphere at least
  EXPECT_LT(one, 5e9);
  EXPECT_NEAR(Simulation<3>::estimate_memory_bytes(2e6, 6, 1) / one, 2.0, 1e-12);
  EXPECT_GT(Simulation<3>::estimate_memory_bytes(1e6, 6, 8), one);
}

TEST(DemReliability, OutputDirectoryPolicyIsEnforced)
{
  const auto d = scratch("policy");
  write(d / "p.csv", "x,y,r,vx,vy,w\n0,0,0.001,0.1,0,0\n0.0025,0,0.001,-0.1,0,0\n");
  const std::string out = (d / "out").string();
  write(d / "run.prm", free_motion_prm(out));
  const std::string prm = "'" + (d / "run.prm").string() + "'";
  ASSERT_EQ(run(prm, d / "log1"), 0) << slurp(d / "log1");
  const auto info = slurp(d / "out" / "run_info.txt");
  EXPECT_NE(info.find("program: cosserat-dem"), std::string::npos) << info;
  EXPECT_NE(info.find("commit: "), std::string::npos) << info;
  // The CSV's first comment line names the version and the commit.
  const auto energy = slurp(d / "out" / "energy.csv");
  EXPECT_EQ(energy.rfind("# cosserat-dem ", 0), 0u) << energy;
  EXPECT_NE(energy.substr(0, energy.find('\n')).find("commit"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "out" / "summary.txt"));
  EXPECT_TRUE(fs::exists(d / "out" / "log.txt"));
  for (const auto& e : fs::directory_iterator(d / "out"))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();

  // A second run into the same directory is refused and changes nothing.
  write(d / "out" / "keep.txt", "mine");
  EXPECT_EQ(run(prm, d / "log2"), 2);
  EXPECT_NE(slurp(d / "log2").find("--overwrite"), std::string::npos)
      << slurp(d / "log2");
  EXPECT_NE(slurp(d / "log2").find("Output/Directory"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "out" / "keep.txt"));
  // A run that fails validation leaves the earlier run alone, even with --overwrite.
  write(d / "bad.prm",
        free_motion_prm(out, "subsection Contact\n set Density = -1\nend\n"));
  EXPECT_EQ(run("'" + (d / "bad.prm").string() + "' --overwrite", d / "log3"), 2);
  EXPECT_TRUE(fs::exists(d / "out" / "keep.txt"));
  // --overwrite empties the earlier run first; Output/Overwrite does the same.
  ASSERT_EQ(run(prm + " --overwrite", d / "log4"), 0) << slurp(d / "log4");
  EXPECT_FALSE(fs::exists(d / "out" / "keep.txt"));
  EXPECT_TRUE(fs::exists(d / "out" / "energy.csv"));
  write(d / "out" / "keep.txt", "mine");
  ASSERT_EQ(run(prm + " --set Output/Overwrite=true", d / "log5"), 0)
      << slurp(d / "log5");
  EXPECT_FALSE(fs::exists(d / "out" / "keep.txt"));

  // A non-empty directory that holds no run is never emptied.
  fs::create_directories(d / "foreign");
  write(d / "foreign" / "thesis.tex", "precious");
  EXPECT_EQ(
      run(prm + " --overwrite --set 'Output/Directory=" + (d / "foreign").string() + "'",
          d / "log6"),
      2);
  EXPECT_NE(slurp(d / "log6").find("never emptied"), std::string::npos)
      << slurp(d / "log6");
  EXPECT_EQ(slurp(d / "foreign" / "thesis.tex"), "precious");

  // A directory that cannot be created: exit 2, one line naming the entry.
  write(d / "afile", "x");
  EXPECT_EQ(run(prm + " --quiet --set 'Output/Directory=" +
                    (d / "afile" / "out").string() + "'",
                d / "log7"),
            2);
  const auto log7 = slurp(d / "log7");
  EXPECT_NE(log7.find("entry 'Output/Directory'"), std::string::npos) << log7;
  EXPECT_NE(log7.find("cannot create"), std::string::npos) << log7;
  EXPECT_EQ(std::count(log7.begin(), log7.end(), '\n'), 1) << log7;

  // Placeholders from the parameter values; an unknown one is refused.
  ASSERT_EQ(run(prm + " --set 'Output/Directory=" +
                    (d / "r_{Free motion/End time}_{Dimension}").string() + "'",
                d / "log8"),
            0)
      << slurp(d / "log8");
  EXPECT_TRUE(fs::exists(d / "r_1e-4_2" / "energy.csv"));
  EXPECT_EQ(
      run(prm + " --set 'Output/Directory=" + (d / "r_{Sample/Nope}").string() + "'",
          d / "log9"),
      2);
  EXPECT_NE(slurp(d / "log9").find("{Sample/Nope}"), std::string::npos)
      << slurp(d / "log9");
  EXPECT_FALSE(fs::exists(d / "r_{Sample/Nope}"));
}

TEST(DemReliability, JobAboveTheAvailableMemoryIsRefusedQuickly)
{
  const auto d = scratch("memory");
  write(d / "run.prm", "subsection Sample\n set Number of particles = 2000000000\nend\n"
                       "subsection Output\n set Directory = " +
                           (d / "out").string() + "\nend\n");
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(run("'" + (d / "run.prm").string() + "'", d / "log"), 2);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 10.0);
  const auto log = slurp(d / "log");
  EXPECT_NE(log.find("entry 'Sample/Number of particles' = 2000000000"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("of memory, but only"), std::string::npos) << log;
  EXPECT_NE(log.find("--force"), std::string::npos) << log;
  EXPECT_NE(log.find("TB"), std::string::npos) << log; // 2e9 disks need terabytes
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(DemReliability, FewParticlesGiveAWarning)
{
  const auto d = scratch("few");
  write(d / "run.prm",
        "subsection Sample\n set Number of particles = 4\n set Expansion stages = 1\n"
        " set Steps per stage = 10\n set Maximum relaxation steps = 100\nend\n"
        "subsection Loading\n set Maximum isotropic steps = 200\n set Final strain = "
        "0.001\n"
        " set Strain rate = 50\nend\n"
        "subsection Calibration\n set Enabled = false\nend\n"
        "subsection Output\n set Directory = " +
            (d / "out").string() +
            "\n set VTU = false\n set Plots = false\n set Averaging study = false\n"
            " set Grid spacing = 0\n set Map spacing = 0\nend\n");
  const int rc = run("'" + (d / "run.prm").string() + "'", d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("warning: "), std::string::npos) << log;
  EXPECT_NE(log.find("'Sample/Number of particles' = 4"), std::string::npos) << log;
}

TEST(DemReliability, SigtermWritesTheRowsACheckpointAndExits143)
{
  const auto d = scratch("sigterm");
  const auto out = d / "out";
  write(d / "run.prm", biaxial_prm(out.string(), " set Checkpoint every minutes = 0\n"));
  const pid_t pid = spawn({(d / "run.prm").string()}, d / "log");
  // Signal once loading rows are being written.
  const bool loading = wait_until(pid,
                                  [&]
                                  {
                                    const auto csv = slurp(out / "dem_biaxial.csv");
                                    return data_lines(csv).size() >= 5;
                                  });
  ASSERT_TRUE(loading) << slurp(d / "log");
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(WEXITSTATUS(status), 143) << log;
  const auto at = log.find("cosserat-dem: interrupted at step ");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_NE(log.find("by SIGTERM", at), std::string::npos) << log;
  EXPECT_NE(log.find("ε1 = -0.0", at), std::string::npos) << log;
  EXPECT_NE(slurp(out / "log.txt").find("interrupted at step"), std::string::npos);
  // The CSV holds complete rows up to the interruption, none after it.
  const unsigned long long step = std::stoull(log.substr(at + 34));
  const auto csv = slurp(out / "dem_biaxial.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n');
  const auto rows = data_lines(csv);
  ASSERT_GE(rows.size(), 5u);
  for (const auto& r : rows)
    ASSERT_EQ(cells(r).size(), 17u) << r;
  EXPECT_LE(std::stoull(cells(rows.back())[1]), step);
  EXPECT_GT(std::stoull(cells(rows.back())[1]), step - 400); // rows every ~170 steps
  EXPECT_TRUE(fs::exists(out / "checkpoint" / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(out / "summary.txt"));

  // Continued from the loading stage (frictional contacts with tangential
  // springs), the run ends as one that was never interrupted.
  ASSERT_EQ(run("'" + (d / "run.prm").string() + "' --restart '" + out.string() + "'",
                d / "log_restart"),
            0)
      << slurp(d / "log_restart");
  EXPECT_NE(slurp(d / "log_restart").find("(loading stage)"), std::string::npos)
      << slurp(d / "log_restart");
  write(d / "full.prm", biaxial_prm((d / "full").string()));
  ASSERT_EQ(run("'" + (d / "full.prm").string() + "' --quiet", d / "log_full"), 0);
  EXPECT_EQ(slurp(d / "full" / "dem_biaxial.csv"), slurp(out / "dem_biaxial.csv"));
  EXPECT_EQ(slurp(d / "full" / "particles_final.csv"),
            slurp(out / "particles_final.csv"));
}

TEST(DemReliability, KillNineAfterACheckpointAndRestartGiveTheSameResults)
{
  const auto d = scratch("kill9");
  // The uninterrupted run (--quiet: progress lines and the summary only).
  write(d / "full.prm", biaxial_prm((d / "full").string()));
  ASSERT_EQ(run("'" + (d / "full.prm").string() + "' --quiet", d / "log_full"), 0)
      << slurp(d / "log_full");
  {
    const auto log = slurp(d / "log_full");
    EXPECT_EQ(log.find("radius expansion 5/10"), std::string::npos) << log;
    EXPECT_EQ(log.find("pore-ratio map"), std::string::npos) << log;
    EXPECT_NE(log.find("peak deviatoric stress"), std::string::npos) << log;
    EXPECT_LT(std::count(log.begin(), log.end(), '\n'), 25) << log;
    // The log file has everything.
    EXPECT_NE(slurp(d / "full" / "log.txt").find("pore-ratio map"), std::string::npos);
  }
  // The summary's peak is taken over every step: at least the CSV's largest
  // |sigma_1 - sigma_3|, and close to it (rows every 1e-4 to 1e-3 of strain).
  {
    double peak = 0;
    for (const auto& r : data_lines(slurp(d / "full" / "dem_biaxial.csv")))
      peak = std::max(peak, std::abs(std::stod(cells(r)[9]) - std::stod(cells(r)[10])));
    const auto summary = slurp(d / "full" / "summary.txt");
    const std::string key = "peak deviatoric stress |sigma_1 - sigma_3|: ";
    const auto at = summary.find(key);
    ASSERT_NE(at, std::string::npos) << summary;
    const double every_step = std::stod(summary.substr(at + key.size()));
    EXPECT_GE(every_step, peak * (1 - 1e-6)) << summary;
    EXPECT_LT(every_step, 1.1 * peak) << summary;
    EXPECT_GT(peak, 100);
    EXPECT_NE(summary.find("wall time: "), std::string::npos);
  }

  // The same run, checkpointed every 2500 steps and killed with SIGKILL as
  // soon as the first checkpoint is there (in the isotropic stage).
  const auto out = d / "killed";
  write(d / "run.prm", biaxial_prm(out.string(), " set Checkpoint every steps = 2500\n"));
  const pid_t pid = spawn({(d / "run.prm").string()}, d / "log_killed");
  ASSERT_TRUE(
      wait_until(pid, [&] { return fs::exists(out / "checkpoint" / "checkpoint.bin"); }))
      << slurp(d / "log_killed");
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << slurp(d / "log_killed");
  EXPECT_FALSE(fs::exists(out / "summary.txt"));

  // A restart with a different run-defining entry is refused and names it.
  EXPECT_EQ(run("'" + (d / "run.prm").string() + "' --restart '" + out.string() +
                    "' --set 'Loading/Strain rate=11'",
                d / "log_refused"),
            2);
  EXPECT_NE(slurp(d / "log_refused").find("entry 'Loading/Strain rate' = 11"),
            std::string::npos)
      << slurp(d / "log_refused");
  // A directory without a checkpoint cannot be restarted.
  EXPECT_EQ(
      run("'" + (d / "run.prm").string() + "' --restart '" + (d / "full").string() + "'",
          d / "log_none"),
      2);
  EXPECT_NE(slurp(d / "log_none").find("no checkpoint"), std::string::npos);

  // The restart (a changed Output entry is allowed) ends as the uninterrupted run.
  ASSERT_EQ(run("'" + (d / "run.prm").string() + "' --restart '" + out.string() +
                    "' --set 'Output/Checkpoint every steps=0'",
                d / "log_restart"),
            0)
      << slurp(d / "log_restart");
  {
    // From the first checkpoint, or a later one if the kill came late.
    const auto log = slurp(d / "log_restart");
    const std::string key = "restarted from the checkpoint at step ";
    const auto at = log.find(key);
    ASSERT_NE(at, std::string::npos) << log;
    const auto step = std::stoull(log.substr(at + key.size()));
    EXPECT_EQ(step % 2500, 0u) << log;
    EXPECT_GT(step, 0u) << log;
  }
  const int cmp_csv = std::system(("cmp '" + (d / "full" / "dem_biaxial.csv").string() +
                                   "' '" + (out / "dem_biaxial.csv").string() + "'")
                                      .c_str());
  EXPECT_EQ(cmp_csv, 0);
  for (const char* f : {"particles_final.csv", "particles.pvd", "contacts.pvd",
                        "particles_0004.vtu", "rotation_map_0003.csv"})
    EXPECT_EQ(slurp(d / "full" / f), slurp(out / f)) << f;
  EXPECT_GT(data_lines(slurp(out / "dem_biaxial.csv")).size(), 60u);
  const auto info = slurp(out / "run_info.txt");
  EXPECT_NE(info.find("--- restart"), std::string::npos) << info;
}
