// The link to LAMMPS: a sample exported by cosserat-dem, run by Debian's
// lmp on 2 MPI ranks, read back by `cosserat-dem lammps`.
#include "dem/tests/command_line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

using namespace dem_test;

namespace
{
/// Run LAMMPS on 2 ranks in @p dir (the environment CI needs as root).
int run_lammps(const fs::path& dir)
{
  const std::string cmd =
      "cd '" + dir.string() +
      "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_mpi_yield_when_idle=1 OMP_NUM_THREADS=1 mpirun --oversubscribe -np 2 lmp "
      "-in in.biaxial -log log.lammps > lammps_screen.txt 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Export a 300-disk biaxial test (the shipped 2D input, smaller) and run it
/// to @p strain with our engine; @p extra: more --set options.
void export_sample(const fs::path& out, double strain, const std::string& extra)
{
  ASSERT_EQ(run("'" COSSERAT_DEM_PARAMETER_DIR
                "/dem_biaxial.prm' --quiet --set Threads=1 "
                "--set 'Sample/Number of particles=300' --set 'Contact/Local damping=0' "
                "--set 'Output/LAMMPS export=true' --set 'Output/Plots=false' --set "
                "'Loading/Final strain=" +
                    std::to_string(strain) + "' --set 'Output/Directory=" + out.string() +
                    "' " + extra,
                out.string() + ".log"),
            0)
      << slurp(out.string() + ".log");
  ASSERT_TRUE(fs::exists(out / "lammps" / "in.biaxial"));
  ASSERT_TRUE(fs::exists(out / "lammps" / "data.sample"));
}

/// C1..C4 and the Table 3.1 quantities of a calibration.txt.
std::map<std::string, double> calibration(const fs::path& file)
{
  std::map<std::string, double> q;
  const std::string text = slurp(file);
  for (const char* key :
       {"C1 = ", "C2 = ", "C3 = ", "C4 = ", "E_i/|sigma_c| = ", "R_f = ", "nu_i = "})
  {
    const auto at = text.find(key);
    EXPECT_NE(at, std::string::npos) << key << " in " << file;
    if (at != std::string::npos)
      q[key] = std::stod(text.substr(at + std::string(key).size()));
  }
  const std::string psi = "plane-strain convention (sin psi = eps_v_rate/|eps1_rate - "
                          "eps2_rate| = d/|2 + d|): psi = ";
  const auto at = text.find(psi);
  EXPECT_NE(at, std::string::npos);
  if (at != std::string::npos)
    q["psi"] = std::stod(text.substr(at + psi.size()));
  return q;
}
} // namespace

TEST(LammpsLink, DumpsOfATwoRankRunAverageToTheStressLammpsComputes)
{
  // Undamped contacts (restitution 1): compute pair/local evaluates the
  // contact forces again at the dump, with the velocities of the end of the
  // step, which change a dashpot's force (by 2-3 % of the stress here); the
  // springs alone are evaluated as in the step.
  const auto d = scratch("lammps_stress");
  export_sample(d / "run", 0.002,
                "--set 'Contact/Restitution coefficient=1' --set 'Loading/Axial start-up "
                "steps=0'");
  ASSERT_EQ(run_lammps(d / "run" / "lammps"), 0)
      << slurp(d / "run" / "lammps" / "lammps_screen.txt");
  ASSERT_EQ(run("lammps '" + (d / "run" / "lammps").string() + "' '" +
                    (d / "back").string() + "' --no-calibration",
                d / "log_back"),
            0)
      << slurp(d / "log_back");
  const auto rows = data_lines(slurp(d / "back" / "lammps_stress_check.csv"));
  ASSERT_GE(rows.size(), 5u);
  for (const auto& r : rows)
  {
    const auto c = cells(r);
    EXPECT_GT(std::stod(c[1]), 400.0) << r; // contacts
    // The sum of eq. 2.16 over the dumped contacts against LAMMPS's own
    // compute stress/atom: round-off.
    EXPECT_LT(std::stod(c.back()), 1e-11) << r;
    EXPECT_LT(std::stod(c[2]), 0.0) << r; // compression negative
  }
  // The LAMMPS rows as a biaxial CSV, and the fields of the dumps.
  EXPECT_GE(data_lines(slurp(d / "back" / "lammps_biaxial.csv")).size(), 10u);
  for (const char* f : {"grid_averages.csv", "grid_averages.vtu", "pore_ratio_map.csv",
                        "rotation_map_last.csv"})
    EXPECT_TRUE(fs::exists(d / "back" / f)) << f;
}

TEST(LammpsLink, ACalibrationFromLammpsMatchesTheOneFromOurEngine)
{
  // The same prepared sample, loaded to 5 % (the peak is near 3.3 %) by our
  // engine and by LAMMPS on 2 ranks with the exported contact law, walls and
  // servo: the two curves are two realisations of one test, and their
  // calibrations agree within 10 % in C1..C4 (measured: 0.5-3.6 %), 3 % in
  // E_i and R_f and 2 degrees in psi.
  const auto d = scratch("lammps_calibration");
  export_sample(d / "run", 0.05, "");
  ASSERT_EQ(run_lammps(d / "run" / "lammps"), 0)
      << slurp(d / "run" / "lammps" / "lammps_screen.txt");
  ASSERT_EQ(run("lammps '" + (d / "run" / "lammps").string() + "' '" +
                    (d / "back").string() + "'",
                d / "log_back"),
            0)
      << slurp(d / "log_back");
  const auto ours = calibration(d / "run" / "calibration.txt");
  const auto theirs = calibration(d / "back" / "calibration.txt");
  for (const char* c : {"C1 = ", "C2 = ", "C3 = ", "C4 = "})
    EXPECT_NEAR(theirs.at(c) / ours.at(c), 1.0, 0.1)
        << c << ours.at(c) << " vs " << theirs.at(c);
  EXPECT_NEAR(theirs.at("E_i/|sigma_c| = ") / ours.at("E_i/|sigma_c| = "), 1.0, 0.03);
  EXPECT_NEAR(theirs.at("R_f = ") / ours.at("R_f = "), 1.0, 0.03);
  EXPECT_NEAR(theirs.at("psi"), ours.at("psi"), 2.0);
}
