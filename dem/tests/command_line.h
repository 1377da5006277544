#pragma once
// Helpers of the tests that run the cosserat-dem program: scratch folders,
// files, running it in the foreground or the background, the standard short
// runs and reading their CSVs.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace dem_test
{
namespace fs = std::filesystem;

/// An empty folder in the temporary directory, named after @p name and the
/// process (two builds' suites running at once must not share it).
inline fs::path scratch(const std::string& name)
{
  const fs::path p = fs::temp_directory_path() /
                     ("cosserat_dem_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

inline std::string slurp(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write(const fs::path& p, const std::string& text)
{
  std::ofstream(p) << text;
}

/// Run cosserat-dem with @p args (shell words), returning the exit code;
/// stdout and stderr in @p log. @p prefix (e.g. "prlimit --fsize=1000")
/// goes before the program.
inline int run(const std::string& args, const fs::path& log,
               const std::string& prefix = "")
{
  const std::string cmd = prefix + (prefix.empty() ? "" : " ") + "'" +
                          COSSERAT_DEM_EXECUTABLE + "' " + args + " > '" + log.string() +
                          "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// As run(), in the working directory @p dir.
inline int run_in(const fs::path& dir, const std::string& args, const fs::path& log)
{
  const std::string cmd = "cd '" + dir.string() + "' && '" + COSSERAT_DEM_EXECUTABLE +
                          "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Start cosserat-dem with @p args in the background, stdout and stderr in
/// @p log; returns the pid.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& log)
{
  const pid_t pid = fork();
  if (pid == 0)
  {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(COSSERAT_DEM_EXECUTABLE));
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(COSSERAT_DEM_EXECUTABLE, argv.data());
    _exit(127);
  }
  return pid;
}

/// Wait until @p ready() or the process ends; true if ready() while it runs.
template <typename F>
bool wait_until(pid_t pid, F ready, double seconds = 120)
{
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end)
  {
    if (ready())
      return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid)
      return false; // ended before
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

/// A free-motion run of two disks, a fraction of a second.
inline std::string free_motion_prm(const std::string& dir, const std::string& extra = "")
{
  return "set Test = free motion\nsubsection Sample\n set Particle file = p.csv\nend\n"
         "subsection Free motion\n set End time = 1e-4\n set Snapshots = 1\nend\n" +
         extra + "subsection Output\n set Directory = " + dir + "\nend\n";
}

/// A short 2D biaxial run of 300 disks (about 7000 steps, a second).
inline std::string biaxial_prm(const std::string& dir, const std::string& extra = "")
{
  return "set Threads = 1\nset Time step safety factor = 0.2\n"
         "subsection Contact\n set Normal stiffness = 2e8\nend\n"
         "subsection Sample\n set Number of particles = 300\n set Expansion stages = 10\n"
         " set Steps per stage = 100\nend\n"
         "subsection Loading\n set Confining pressure = 1000\n set Strain rate = 10\n"
         " set Final strain = 0.04\nend\n"
         "subsection Calibration\n set Enabled = false\nend\n"
         "subsection Output\n set Directory = " +
         dir +
         "\n set Snapshot strain interval = 0.01\n set Plots = false\n"
         " set Averaging study = false\n set Grid spacing = 0\n" +
         extra + "end\n";
}

/// Data lines of a CSV (not '#' comments, not the header).
inline std::vector<std::string> data_lines(const std::string& csv)
{
  std::vector<std::string> out;
  std::istringstream in(csv);
  std::string line;
  bool header = false;
  while (std::getline(in, line))
  {
    if (line.empty() || line[0] == '#')
      continue;
    if (!header)
    {
      header = true;
      continue;
    }
    out.push_back(line);
  }
  return out;
}

inline std::vector<std::string> cells(const std::string& line)
{
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string c;
  while (std::getline(s, c, ','))
    out.push_back(c);
  return out;
}
} // namespace dem_test
