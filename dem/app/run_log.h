#pragma once
/**
 * @file
 * The messages of a cosserat-dem run (stdout, stderr and the run's
 * log.txt), the interruption by a signal, and the origin line of its CSVs.
 */

#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>

namespace cosserat::dem
{
/**
 * The run's messages: stdout (unless --quiet) and <Output/Directory>/log.txt.
 * Lines before the directory exists are kept and written when it opens.
 * With --quiet only progress lines (at most one per progress interval),
 * warnings, errors and the summary are printed.
 */
class Log
{
  using Clock = std::chrono::steady_clock;

public:
  bool quiet = false;
  double progress_interval = 2;
  void open(const std::string& path)
  {
    file.open(path, std::ios::app);
    file << pending;
    pending.clear();
    file.flush();
  }
  void info(const std::string& s)
  {
    if (!quiet)
      std::cout << s << std::endl;
    to_file(s);
  }
  void progress(const std::string& s)
  {
    const auto now = Clock::now();
    if (!quiet || !printed ||
        std::chrono::duration<double>(now - last).count() >= progress_interval)
    {
      std::cout << s << std::endl;
      last = now;
      printed = true;
    }
    to_file(s);
  }
  /// Printed even with --quiet.
  void always(const std::string& s)
  {
    std::cout << s << std::flush;
    to_file(s, false);
  }
  void warning(const std::string& s)
  {
    std::cerr << "cosserat-dem: warning: " << s << std::endl;
    to_file("warning: " + s);
  }
  /// To stderr and the log file.
  void error(const std::string& s)
  {
    std::cerr << s << std::endl;
    to_file(s);
  }

private:
  void to_file(const std::string& s, bool newline = true)
  {
    const std::string text = newline ? s + "\n" : s;
    if (file.is_open())
      file << text << std::flush;
    else
      pending += text;
  }
  std::ofstream file;
  std::string pending;
  Clock::time_point last{};
  bool printed = false;
};

/// The log of this process.
Log& run_log();

/// The text @p f writes into a stream.
std::string to_string_stream(const std::function<void(std::ostream&)>& f);

/// SIGINT or SIGTERM at a safe point: the message is printed by
/// cosserat_dem_main, which exits with 128 + the signal.
struct Interrupted : std::runtime_error
{
  Interrupted(int signal, const std::string& message)
      : std::runtime_error(message), signal(signal)
  {
  }
  int signal;
};

/// "cosserat-dem: interrupted at step N (@p strain) by SIGTERM@p where".
std::string interrupted_message(int sig, std::uint64_t step, const std::string& strain,
                                const std::string& where);

/// "cosserat-dem VERSION (commit C)" for the first comment line of the CSVs.
std::string csv_origin();
} // namespace cosserat::dem
