// The cosserat-dem command line: bad input, an unstable run, a small
// biaxial run with its outputs and the calibrate command.
#include "dem/app/calibration_link.h"
#include "dem/tests/command_line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

using namespace dem_test;

TEST(DemCommandLine, UnknownSelectionNamesEntryAndFile)
{
  const auto d = scratch("bad_selection");
  write(d / "bad.prm", "set Test = triaxial\nsubsection Output\n set Directory = " +
                           (d / "out").string() + "\nend\n");
  const int rc = run((d / "bad.prm").string(), d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(log.find("Test"), std::string::npos) << log;
  EXPECT_NE(log.find("bad.prm"), std::string::npos) << log;
  EXPECT_EQ(log.find("Stacktrace"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(DemCommandLine, OutOfRangeValueNamesEntry)
{
  const auto d = scratch("bad_range");
  write(d / "bad.prm", "subsection Sample\n set Pore ratio = -0.5\nend\n");
  const int rc = run((d / "bad.prm").string(), d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(log.find("Pore ratio"), std::string::npos) << log;
  EXPECT_NE(log.find("bad.prm"), std::string::npos) << log;
}

TEST(DemCommandLine, MissingParticleFileIsReported)
{
  const auto d = scratch("no_particles");
  write(d / "bad.prm", "set Test = free motion\nsubsection Output\n set Directory = " +
                           (d / "out").string() + "\nend\n");
  const int rc = run((d / "bad.prm").string(), d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(rc, 2);
  EXPECT_NE(log.find("Sample/Particle file"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(DemCommandLine, BadParticleCsvNamesTheLine)
{
  const auto d = scratch("bad_csv");
  write(d / "p.csv", "x,y,r,vx,vy,w\n0,0,0.001,0,0,0\n0.003,0,0.001,0,0\n");
  write(d / "run.prm",
        "set Test = free motion\nsubsection Sample\n set Particle file = p.csv\nend\n"
        "subsection Output\n set Directory = " +
            (d / "out").string() + "\nend\n");
  const int rc = run((d / "run.prm").string(), d / "log");
  const auto log = slurp(d / "log");
  EXPECT_NE(rc, 0);
  EXPECT_NE(log.find("line 3"), std::string::npos) << log;
}

/// A free-motion parameter file for the particles in p.csv, output in d/out.
std::string free_motion_prm_in(const fs::path& d, const std::string& extra = "")
{
  return "set Test = free motion\nsubsection Sample\n set Particle file = p.csv\nend\n" +
         extra + "subsection Output\n set Directory = " + (d / "out").string() +
         "\nend\n";
}

TEST(DemCommandLine, UnstableRunStopsWithExitThreeBeforeWritingNonFiniteValues)
{
  // Three disks in a row between two walls, all contacts pre-compressed by
  // 1 % of the radius: the chain's highest frequency is sqrt(3.41 k/m), so
  // the step 0.87 t_crit of one pair (accepted: below t_crit) is unstable.
  const auto d = scratch("unstable");
  write(d / "p.csv",
        "0,0,0.001,0,0,0\n0.00199,0,0.001,0.01,0,0\n0.00398,0,0.001,0,0,0\n");
  write(d / "run.prm",
        free_motion_prm_in(
            d, "subsection Contact\n set Restitution coefficient = 1\n"
               " set Local damping = 0\n set Friction coefficient = 0\nend\n"
               "subsection Free motion\n set End time = 1e-3\n"
               " set Time step = 5.6e-6\n set Snapshots = 0\n set Box = true\n"
               " set Lower corner = -0.00099, -0.01, 0\n"
               " set Upper corner = 0.00497, 0.01, 0\nend\n"));
  const int rc = run((d / "run.prm").string(), d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(rc, 3) << log;
  EXPECT_NE(log.find("unstable"), std::string::npos) << log;
  // The stop reason is in the run's log file as well as on stderr.
  EXPECT_NE(slurp(d / "out" / "log.txt").find("cosserat-dem: run stopped: "),
            std::string::npos);
  const auto energy = slurp(d / "out" / "energy.csv");
  EXPECT_FALSE(energy.empty());
  for (const char* bad : {"nan", "inf", "NaN", "Inf"})
    EXPECT_EQ(energy.find(bad), std::string::npos) << energy;
  // No row after the jump: every written total is within 10 % of the first.
  std::istringstream rows(energy);
  std::string line;
  std::vector<double> totals;
  while (std::getline(rows, line))
  {
    if (line.empty() || !std::isdigit(static_cast<unsigned char>(line[0])))
      continue;
    std::stringstream cells(line);
    std::string cell;
    for (int k = 0; k < 6; ++k)
      std::getline(cells, cell, ',');
    totals.push_back(std::stod(cell));
  }
  ASSERT_FALSE(totals.empty());
  for (double t : totals)
    EXPECT_LT(t, 1.1 * totals.front()) << energy;
  EXPECT_FALSE(fs::exists(d / "out" / "particles_final.csv"));
}

TEST(DemCommandLine, ExplicitTimeStepAboveTheCriticalOneIsRefused)
{
  const auto d = scratch("step_too_large");
  write(d / "p.csv", "0,0,0.001,1,0,0\n0.0025,0,0.001,-1,0,0\n");
  write(d / "run.prm",
        free_motion_prm_in(d, "subsection Free motion\n set Time step = 1e-4\nend\n"));
  const int rc = run((d / "run.prm").string(), d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("Free motion/Time step"), std::string::npos) << log;
  // t_crit = pi / omega (eqs. 2.12-2.13), m_eff = rho pi r^2 / 2, k_n = 1e9 N/m and
  // e = 0.5 (defaults): omega = sqrt(k/m_eff) sqrt(1 + zeta^2).
  const double l = std::log(0.5), zeta = -l / std::sqrt(M_PI * M_PI + l * l);
  const double t_crit =
      M_PI * std::sqrt(2650 * M_PI * 1e-6 / 2 / 1e9) / std::sqrt(1 + zeta * zeta);
  std::ostringstream expected;
  expected << "critical time step " << t_crit;
  EXPECT_NE(log.find(expected.str().substr(0, 25)), std::string::npos)
      << log << expected.str();
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(DemCommandLine, AutomaticHertzStepIsSetByTheContactDuration)
{
  // Chung & Ooi test 1 (parameters/dem_impact.prm) at the automatic step: the
  // log names the limit, and the elastic impact returns the speed to 1 %
  // (the former automatic step gave 3 steps per contact and e = 1.05).
  const auto d = scratch("hertz_step");
  const std::string prm = std::string(COSSERAT_DEM_PARAMETER_DIR) + "/dem_impact.prm";
  ASSERT_EQ(run("'" + prm +
                    "' --set 'Free motion/Time step=0' --set 'Free motion/Snapshots=0'" +
                    " --set 'Output/Directory=" + (d / "out").string() + "'",
                d / "log"),
            0)
      << slurp(d / "log");
  const auto log = slurp(d / "log");
  EXPECT_NE(log.find("Hertz contact duration"), std::string::npos) << log;
  EXPECT_NE(log.find("resolved by 55 steps"), std::string::npos) << log;
  std::ifstream in(d / "out" / "particles_final.csv");
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::stringstream cells(line);
  std::string cell;
  for (int k = 0; k < 5; ++k)
    std::getline(cells, cell, ',');
  EXPECT_NEAR(std::stod(cell), -10.0, 0.02) << line; // vx of the left sphere, reversed
}

TEST(DemCommandLine, FreeMotionRunsBetweenPlanarWalls)
{
  // A sphere at rest and a rigid wall coming at 1 m/s: after the elastic
  // impact the sphere leaves at 2 m/s (the wall's mass is infinite), and
  // energy.csv books the kinetic energy gained as wall work.
  const auto d = scratch("planar_walls");
  write(d / "p.csv", "0,0.0011,0,0.001,0,0,0,0,0,0\n");
  const std::string contact = "subsection Contact\n set Normal law = hertz\n"
                              " set Restitution coefficient = 1\n set Local damping = 0\n"
                              " set Wall material = rigid\nend\n";
  write(d / "run.prm",
        "set Dimension = 3\n" +
            free_motion_prm_in(d, contact +
                                      "subsection Free motion\n set End time = 2e-4\n"
                                      " set Snapshots = 0\n"
                                      " set Walls = 0, 0, 0 : 0, 1, 0 : 0, 1, 0\nend\n"));
  ASSERT_EQ(run((d / "run.prm").string(), d / "log"), 0) << slurp(d / "log");
  const auto fin = slurp(d / "out" / "particles_final.csv");
  std::istringstream rows(fin);
  std::string line;
  std::getline(rows, line);
  std::getline(rows, line);
  std::stringstream cells(line);
  std::string cell;
  for (int k = 0; k < 6; ++k)
    std::getline(cells, cell, ',');
  EXPECT_NEAR(std::stod(cell), 2.0, 0.02) << fin; // vy
  // Last row of energy.csv: kinetic energy = wall work (0.5 m 2^2).
  const auto energy = slurp(d / "out" / "energy.csv");
  const auto last = energy.substr(energy.rfind('\n', energy.size() - 2) + 1);
  std::vector<double> v;
  std::stringstream lc(last);
  while (std::getline(lc, cell, ','))
    v.push_back(std::stod(cell));
  ASSERT_EQ(v.size(), 8u) << last;
  const double m = 2650 * 4.0 / 3.0 * M_PI * 1e-9;
  EXPECT_NEAR(v[2] / (0.5 * m * 4), 1.0, 0.02) << last;
  EXPECT_NEAR(v[6] / v[2], 1.0, 0.01) << last;

  // Bad wall entries name the entry and the wall.
  for (const std::string walls :
       {"0, 0, 0 : 0, 0, 0", "0, 0 : 0, 1", "0, 0, 0 : 0, 1, x"})
  {
    write(d / "bad.prm",
          "set Dimension = 3\n" +
              free_motion_prm_in(d, "subsection Free motion\n set Walls = 1, 1, 1 : "
                                    "1, 0, 0; " +
                                        walls + "\nend\n"));
    fs::remove_all(d / "out");
    EXPECT_EQ(run((d / "bad.prm").string(), d / "log2"), 2) << walls;
    EXPECT_NE(slurp(d / "log2").find("'Free motion/Walls', wall 2"), std::string::npos)
        << slurp(d / "log2");
    EXPECT_FALSE(fs::exists(d / "out"));
  }
}

TEST(DemCommandLine, MisspeltEntriesAndSubsectionsAreRefused)
{
  const auto d = scratch("typo");
  const std::string out =
      "subsection Output\n set Directory = " + (d / "out").string() + "\nend\n";
  write(d / "entry.prm", "set Tset = biaxial\n" + out);
  write(d / "sub.prm", "subsection Contakt\n set Density = 2000\nend\n" + out);
  write(d / "nested.prm", "subsection Contact\n set Densty = 2000\nend\n" + out);
  EXPECT_EQ(run((d / "entry.prm").string(), d / "log1"), 2);
  EXPECT_NE(slurp(d / "log1").find("Tset"), std::string::npos) << slurp(d / "log1");
  EXPECT_EQ(run((d / "sub.prm").string(), d / "log2"), 2);
  EXPECT_NE(slurp(d / "log2").find("Contakt"), std::string::npos) << slurp(d / "log2");
  EXPECT_EQ(run((d / "nested.prm").string(), d / "log3"), 2);
  EXPECT_NE(slurp(d / "log3").find("Densty"), std::string::npos) << slurp(d / "log3");
  EXPECT_NE(slurp(d / "log3").find("nested.prm"), std::string::npos) << slurp(d / "log3");
  EXPECT_FALSE(fs::exists(d / "out"));
  // A misspelt override is refused too.
  write(d / "good.prm", "set Threads = 1\n" + out);
  EXPECT_EQ(run((d / "good.prm").string() + " --set 'Contact/Densty=1'", d / "log4"), 2);
  EXPECT_NE(slurp(d / "log4").find("Densty"), std::string::npos) << slurp(d / "log4");
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(DemCommandLine, EmptyFileAndDirectoryAreRefused)
{
  const auto d = scratch("empty");
  write(d / "empty.prm", "");
  write(d / "comments.prm", "# only a comment\n\n");
  fs::create_directories(d / "dir.prm");
  // Run in d: the default output directory would be d/results/dem_biaxial.
  EXPECT_EQ(run_in(d, "empty.prm", d / "log1"), 2);
  EXPECT_NE(slurp(d / "log1").find("'empty.prm' is empty"), std::string::npos)
      << slurp(d / "log1");
  EXPECT_EQ(run_in(d, "comments.prm", d / "log2"), 2);
  EXPECT_NE(slurp(d / "log2").find("is empty"), std::string::npos) << slurp(d / "log2");
  EXPECT_EQ(run_in(d, "dir.prm", d / "log3"), 2);
  EXPECT_NE(slurp(d / "log3").find("'dir.prm' is a directory"), std::string::npos)
      << slurp(d / "log3");
  EXPECT_FALSE(fs::exists(d / "results"));
}

TEST(DemCommandLine, ParticleFileErrorsNameTheLineAndCreateNothing)
{
  struct Case
  {
    const char* name;
    std::string csv, extra, expected;
  };
  const std::vector<Case> cases = {
      {"nan", "x,y,r,vx,vy,w\n0,0,0.001,0,0,0\n0.003,0,0.001,nan,0,0\n", "", "line 3"},
      {"inf", "0,0,0.001,0,0,0\n0.003,inf,0.001,0,0,0\n", "", "line 2"},
      {"coincident", "0,0,0.001,0,0,0\n0.01,0,0.001,0,0,0\n0,0,0.001,0,0,0\n", "",
       "line 3: the particle coincides with the particle of line 1"},
      // 60 % overlap: refused by default; 30 % where the limit is 20 %; 5 %
      // is a normal packing overlap (below).
      {"overlap", "0,0,0.001,0,0,0\n0.0014,0,0.001,0,0,0\n", "",
       "line 2: the particle overlaps"},
      {"overlap_limit", "0,0,0.001,0,0,0\n0.0017,0,0.001,0,0,0\n",
       "subsection Sample\n set Maximum overlap = 0.2\nend\n",
       "30 % of the smaller radius); allowed: an overlap up to 20 %"},
      {"outside", "0,0,0.001,0,0,0\n0.0025,0,0.001,-1,0,0\n",
       "subsection Free motion\n set Box = true\n set Lower corner = -0.01, -0.01, 0\n"
       " set Upper corner = 0.002, 0.01, 0\nend\n",
       "line 2: the particle (radius 0.001 m) lies outside wall 2"}};
  for (const auto& c : cases)
  {
    const auto d = scratch(std::string("particles_") + c.name);
    write(d / "p.csv", c.csv);
    write(d / "run.prm", free_motion_prm_in(d, c.extra));
    EXPECT_EQ(run((d / "run.prm").string(), d / "log"), 2) << c.name << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find(c.expected), std::string::npos)
        << c.name << slurp(d / "log");
    EXPECT_FALSE(fs::exists(d / "out")) << c.name;
  }
  const auto d = scratch("particles_ok");
  write(d / "p.csv", "0,0,0.001,0,0,0\n0.00195,0,0.001,0,0,0\n");
  write(d / "run.prm",
        free_motion_prm_in(d, "subsection Free motion\n set End time = 1e-5\nend\n"));
  EXPECT_EQ(run((d / "run.prm").string(), d / "log"), 0) << slurp(d / "log");
}

TEST(DemCommandLine, InternalLengthZeroIsRefused)
{
  const auto d = scratch("internal_length");
  write(d / "run.prm", "subsection Calibration\n set Internal length = 0\nend\n"
                       "subsection Output\n set Directory = " +
                           (d / "out").string() + "\nend\n");
  EXPECT_EQ(run((d / "run.prm").string(), d / "log"), 2);
  EXPECT_NE(slurp(d / "log").find("Calibration/Internal length"), std::string::npos)
      << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("> 0"), std::string::npos) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(DemCommandLine, VersionParametersAndSetOverridesWork)
{
  const auto d = scratch("version");
  EXPECT_EQ(run("--version", d / "log1"), 0);
  EXPECT_NE(slurp(d / "log1").find("cosserat-dem "), std::string::npos)
      << slurp(d / "log1");
  EXPECT_NE(slurp(d / "log1").find("(commit "), std::string::npos) << slurp(d / "log1");
  EXPECT_EQ(run("--parameters", d / "log2"), 0);
  EXPECT_NE(slurp(d / "log2").find("set Time step safety factor"), std::string::npos);
  // --set replaces the file's value: the output goes to the overridden directory.
  write(d / "p.csv", "0,0,0.001,0.1,0,0\n0.0025,0,0.001,-0.1,0,0\n");
  write(d / "run.prm",
        free_motion_prm_in(d, "subsection Free motion\n set End time = 1e-5\nend\n"));
  EXPECT_EQ(run((d / "run.prm").string() + " --set 'Output/Directory=" +
                    (d / "other").string() + "' --set 'Free motion/Snapshots=0'",
                d / "log3"),
            0)
      << slurp(d / "log3");
  EXPECT_TRUE(fs::exists(d / "other" / "energy.csv"));
  EXPECT_FALSE(fs::exists(d / "out"));
  const auto used = slurp(d / "other" / "parameters_used.prm");
  const auto at = used.find("set Snapshots");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(used.substr(at, used.find('\n', at) - at).find("= 10"), std::string::npos)
      << used;
  EXPECT_NE(used.substr(at, used.find('\n', at) - at).find("= 0"), std::string::npos)
      << used;
}

TEST(DemCommandLine, FreeMotionOfTwoDisksConservesEnergy)
{
  const auto d = scratch("free");
  write(d / "p.csv", "x,y,r,vx,vy,w\n0,0,0.001,0.1,0,0\n0.0025,0,0.001,-0.1,0,0\n");
  write(d / "run.prm",
        "set Test = free motion\nset Time step safety factor = 0.02\n"
        "subsection Sample\n set Particle file = p.csv\nend\n"
        "subsection Contact\n set Restitution coefficient = 1\n set Normal stiffness = "
        "1e5\n"
        " set Local damping = 0\nend\n"
        "subsection Free motion\n set End time = 2e-2\n set Snapshots = 2\nend\n"
        "subsection Output\n set Directory = " +
            (d / "out").string() + "\nend\n");
  ASSERT_EQ(run((d / "run.prm").string(), d / "log"), 0) << slurp(d / "log");
  EXPECT_TRUE(fs::exists(d / "out" / "parameters_used.prm"));
  EXPECT_TRUE(fs::exists(d / "out" / "particles.pvd"));
  EXPECT_TRUE(fs::exists(d / "out" / "contacts_0001.vtu"));
  std::ifstream in(d / "out" / "energy.csv");
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  double first = -1, last = -1;
  while (std::getline(in, line))
  {
    std::stringstream s(line);
    std::string cell;
    for (int k = 0; k < 6; ++k)
      std::getline(s, cell, ',');
    (first < 0 ? first : last) = std::stod(cell);
  }
  ASSERT_GT(first, 0);
  EXPECT_NEAR(last / first, 1.0, 1e-3);
  // The disks bounced: the final velocities are reversed.
  const auto fin = slurp(d / "out" / "particles_final.csv");
  EXPECT_NE(fin.find(",-0.09"), std::string::npos) << fin;
}

TEST(DemCommandLine, SmallBiaxialRunWritesResultsAndCalibrates)
{
  const auto d = scratch("biaxial");
  write(d / "run.prm",
        "set Threads = 1\nset Time step safety factor = 0.2\n"
        "subsection Contact\n set Normal stiffness = 2e8\nend\n"
        "subsection Sample\n set Number of particles = 300\n set Expansion stages = 10\n"
        " set Steps per stage = 100\nend\n"
        "subsection Loading\n set Confining pressure = 1000\n set Strain rate = 10\n"
        " set Final strain = 0.04\nend\n"
        "subsection Output\n set Directory = " +
            (d / "out").string() +
            "\n set Snapshot strain interval = 0.02\n set Grid spacing = 4\nend\n");
  ASSERT_EQ(run((d / "run.prm").string(), d / "log"), 0) << slurp(d / "log");
  const auto out = d / "out";
  for (const char* f :
       {"dem_biaxial.csv", "parameters_used.prm", "particles.pvd", "contacts.pvd",
        "particles_0002.vtu", "summary.txt", "stress_asymmetry.csv", "grid_averages.csv",
        "grid_averages.vtu", "calibration.txt"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto csv = slurp(out / "dem_biaxial.csv");
  EXPECT_NE(csv.find("compression negative"), std::string::npos);
  EXPECT_NE(csv.find("lateral_stress_error"), std::string::npos);
  // Dense rows over the start of loading (every 1e-4 up to 0.5 %): about 50.
  {
    std::istringstream rows(csv);
    std::string line;
    int dense = 0;
    while (std::getline(rows, line))
      if (line.rfind("axial,", 0) == 0)
      {
        std::stringstream cells(line);
        std::string cell;
        for (int k = 0; k < 4; ++k)
          std::getline(cells, cell, ',');
        dense += std::stod(cell) > -0.005;
      }
    EXPECT_GE(dense, 45);
  }
  // The pore-ratio map of the prepared sample (x,y in mm from the lower-left
  // corner) agrees with the sample's pore ratio on average, and rotation maps
  // are written at the snapshots.
  {
    std::ifstream map(out / "pore_ratio_map.csv");
    std::string line;
    std::getline(map, line);
    EXPECT_EQ(line, "x,y,e");
    double phi_sum = 0, x_max = 0, y_max = 0;
    int n = 0;
    bool origin = false;
    while (std::getline(map, line))
    {
      std::stringstream cells(line);
      std::string x, y, e;
      std::getline(cells, x, ',');
      std::getline(cells, y, ',');
      std::getline(cells, e, ',');
      origin = origin || (std::stod(x) == 0 && std::stod(y) == 0);
      x_max = std::max(x_max, std::stod(x));
      y_max = std::max(y_max, std::stod(y));
      phi_sum += 1 / (1 + std::stod(e));
      ++n;
    }
    EXPECT_TRUE(origin);
    EXPECT_GT(n, 50);
    EXPECT_GT(y_max, 1.5 * x_max); // aspect ratio 2
    // First axial row of the CSV: the sample's pore ratio.
    std::istringstream rows(csv);
    double e_sample = -1;
    while (std::getline(rows, line) && e_sample < 0)
      if (line.rfind("axial,", 0) == 0)
      {
        std::stringstream cells(line);
        std::string cell;
        for (int k = 0; k < 13; ++k)
          std::getline(cells, cell, ',');
        e_sample = std::stod(cell);
      }
    EXPECT_NEAR(phi_sum / n, 1 / (1 + e_sample), 0.05) << e_sample;
    EXPECT_TRUE(fs::exists(out / "rotation_map_0000.csv"));
    EXPECT_EQ(slurp(out / "rotation_map_0000.csv").substr(0, 15), "x,y,rotation\n0,");
  }
  const auto cal = slurp(out / "calibration.txt");
  EXPECT_NE(cal.find("kPa (standard error)"), std::string::npos) << cal;
  EXPECT_NE(cal.find("seed's convention"), std::string::npos) << cal;
  EXPECT_NE(cal.find("plane-strain convention"), std::string::npos) << cal;
  const auto log = slurp(d / "log");
  EXPECT_NE(log.find("steps/s"), std::string::npos) << log; // progress line
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0)
  {
    EXPECT_TRUE(fs::exists(out / "stress_strain.png"));
  }
  if (cosserat::dem::calibration_available())
  {
    const auto m = slurp(out / "calibrated_material.prm");
    EXPECT_NE(m.find("C1"), std::string::npos) << m;
    EXPECT_TRUE(fs::exists(out / "material_point_triaxial.csv"));
    EXPECT_TRUE(fs::exists(out / "material_point_biaxial.csv"));
    // The stand-alone command on the same CSV.
    ASSERT_EQ(run("calibrate '" + (out / "dem_biaxial.csv").string() + "' '" +
                      (d / "cal").string() + "'",
                  d / "log2"),
              0)
        << slurp(d / "log2");
    EXPECT_EQ(slurp(d / "cal" / "calibrated_material.prm"), m);
    // the output policy: a second calibration into the folder is refused and
    // leaves it as it was; --overwrite replaces it
    std::ofstream(d / "cal" / "calibrated_material.prm") << "marker";
    EXPECT_EQ(run("calibrate '" + (out / "dem_biaxial.csv").string() + "' '" +
                      (d / "cal").string() + "'",
                  d / "log3"),
              2);
    EXPECT_NE(slurp(d / "log3").find("holds the results of an earlier run"),
              std::string::npos)
        << slurp(d / "log3");
    EXPECT_EQ(slurp(d / "cal" / "calibrated_material.prm"), "marker");
    EXPECT_EQ(run("calibrate '" + (out / "dem_biaxial.csv").string() + "' '" +
                      (d / "cal").string() + "' --overwrite",
                  d / "log4"),
              0)
        << slurp(d / "log4");
    EXPECT_EQ(slurp(d / "cal" / "calibrated_material.prm"), m);
  }
}

TEST(DemCommandLine, CalibrateRejectsAForeignCsv)
{
  const auto d = scratch("foreign");
  write(d / "x.csv", "a,b\n1,2\n");
  EXPECT_EQ(run("calibrate '" + (d / "x.csv").string() + "'", d / "log"), 2);
  EXPECT_NE(slurp(d / "log").find("eps_axial"), std::string::npos);
}

TEST(DemCommandLine, CalibrateRefusesAnUnknownTest)
{
  const auto d = scratch("calibrate_test");
  write(d / "x.csv", "eps_axial,eps_lateral,eps_vol,sigma_axial_kPa,sigma_lateral_kPa\n");
  EXPECT_EQ(run("calibrate '" + (d / "x.csv").string() + "' '" + (d / "cal").string() +
                    "' --test shear",
                d / "log"),
            2);
  EXPECT_NE(slurp(d / "log").find("--test"), std::string::npos) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(d / "cal"));
}
