#include "common/plot.h"

#include "common/run_directory.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fcntl.h>
#include <sstream>

extern char** environ;

namespace cosserat::plot
{
namespace
{
/// Run @p argv (argv[0] looked up on PATH) with its output discarded, in
/// @p directory if not empty; returns its exit status, or -1 if it could not
/// be started.
int run_quietly(const std::vector<std::string>& argv, const std::string& directory)
{
  std::vector<char*> args;
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  if (!directory.empty())
    posix_spawn_file_actions_addchdir_np(&actions, directory.c_str());
  pid_t pid;
  const int started =
      posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (started != 0)
    return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR)
      return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// gnuplot's single-quoted string: a quote is doubled.
std::string quoted(const std::string& s)
{
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}
} // namespace

std::string gnuplot_script(const Figure& figure, const std::string& csv,
                           const std::string& png)
{
  std::ostringstream gp;
  gp << "set datafile separator ','\n"
     << "set terminal pngcairo size " << figure.width << "," << figure.height
     << " font ',11'\n"
     << "set output " << quoted(png) << "\n"
     << "set multiplot layout "
     << (figure.side_by_side ? "1," + std::to_string(figure.panels.size())
                             : std::to_string(figure.panels.size()) + ",1")
     << " title " << quoted(figure.title) << "\n"
     << "set grid\nset key off\n";
  for (const Panel& p : figure.panels)
  {
    gp << "set xlabel " << quoted(p.x_label) << "\n"
       << "set ylabel " << quoted(p.y_label) << "\n"
       << "plot ";
    for (std::size_t i = 0; i < p.curves.size(); ++i)
    {
      const Curve& c = p.curves[i];
      gp << (i ? ", " : "") << quoted(csv) << " every ::" << figure.header_rows
         << " using " << c.x << ":" << c.y
         << (c.points ? " with linespoints lw 2 pt 7 ps 0.4" : " with lines lw 2");
      if (!c.color.empty())
        gp << " lc rgb " << quoted(c.color);
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return gp.str();
}

bool gnuplot_available()
{
  return run_quietly({"gnuplot", "--version"}, "") == 0;
}

std::string run_gnuplot(const std::string& script, const std::string& directory)
{
  const int status = run_quietly({"gnuplot", script}, directory);
  if (status == 0)
    return "";
  if (!gnuplot_available())
    return "gnuplot not found";
  return "gnuplot failed on " + script;
}

std::string draw(const Figure& figure, const std::string& csv, const std::string& png,
                 const std::string& script)
{
  write_file_atomically(script, gnuplot_script(figure, csv, png));
  return run_gnuplot(script);
}
} // namespace cosserat::plot
