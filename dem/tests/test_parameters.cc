// The cosserat-dem command line: bad input, an unstable run, a small
// biaxial run with its outputs and the calibrate command.
#include "dem/app/calibration_link.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace
{
fs::path scratch(const std::string& name)
{
  const fs::path p = fs::temp_directory_path() / ("cosserat_dem_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p)
{
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Run cosserat-dem with @p args, returning the exit code; output in @p log.
int run(const std::string& args, const fs::path& log)
{
  const std::string cmd = std::string("'") + COSSERAT_DEM_EXECUTABLE + "' " + args +
                          " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void write(const fs::path& p, const std::string& text)
{
  std::ofstream(p) << text;
}
} // namespace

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

TEST(DemCommandLine, UnstableTimeStepStopsWithAMessage)
{
  const auto d = scratch("unstable");
  write(d / "p.csv", "0,0,0.001,1,0,0\n0.0025,0,0.001,-1,0,0\n");
  write(d / "run.prm",
        "set Test = free motion\nsubsection Sample\n set Particle file = p.csv\nend\n"
        "subsection Contact\n set Restitution coefficient = 1\nend\n"
        "subsection Free motion\n set End time = 1e-2\n set Time step = 1e-4\nend\n"
        "subsection Output\n set Directory = " +
            (d / "out").string() + "\nend\n");
  const int rc = run((d / "run.prm").string(), d / "log");
  const auto log = slurp(d / "log");
  EXPECT_EQ(rc, 3) << log;
  EXPECT_NE(log.find("unstable"), std::string::npos) << log;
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
        "set Threads = 1\n"
        "subsection Contact\n set Normal stiffness = 2e8\nend\n"
        "subsection Sample\n set Number of particles = 300\n set Expansion stages = 10\n"
        " set Steps per stage = 100\nend\n"
        "subsection Loading\n set Confining stress = 1000\n set Strain rate = 10\n"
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
