#pragma once
/**
 * @file
 * The output policy shared by cosserat, cosserat-point and cosserat-dem.
 *
 * A run writes into one output directory. The directory must be absent or
 * empty, unless the run is started with --overwrite (or Output/Overwrite =
 * true); then the directory must hold a previous run of one of the three
 * programs (it has a run_info.txt) and everything in it is removed before the
 * new run writes its first file. A non-empty directory without run_info.txt
 * is never emptied. A restart (--restart) continues a run in its own
 * directory instead.
 *
 * Every file that an index names (pvd, pvtu) and every CSV is written to a
 * temporary name and renamed, so each file on disk is complete at any moment
 * (common/output_file.h).
 *
 * One run per directory at a time: a run holds an advisory lock on
 * "<dir>/run.lock" (flock(2), which also works on NFS), with the program,
 * host, process id and start time written into the file, for as long as it
 * writes there, as Abaqus' job.lck does. A second run, --overwrite or
 * --restart into a directory whose lock a live process holds is refused
 * (InputError naming the holder). The kernel releases the lock of a process
 * that dies, so a lock file left by a killed run is recognised as stale: the
 * next run says so and takes it over. A normal end removes the file.
 */

#include "common/output_file.h"

#include <string>
#include <vector>

namespace cosserat
{
/// The file that marks a run folder: program, version, commit, command line.
inline constexpr const char* run_info_file = "run_info.txt";
/// The lock file of a run folder (see above); not part of the results.
inline constexpr const char* lock_file = "run.lock";

/// Take the lock of run folder @p dir (which must exist) for @p program
/// until release_run_directory() or the end of the process. @p entry names
/// the directory in messages (e.g. "Output/Directory" or "--restart").
/// Throws InputError naming the holder if a live process holds the lock;
/// prints one line "PROGRAM: note: ..." on stderr when it takes over a stale
/// lock. Taking the lock of the folder this process already holds does
/// nothing; another folder is refused (one run per process).
void lock_run_directory(const std::string& dir, const std::string& entry,
                        const std::string& program);

/// Give up the lock and remove the lock file (at the normal end of a run;
/// the end of the process does the same).
void release_run_directory();

/// Who holds the lock of @p dir, as "cosserat (pid 123 on host h, started
/// 2024-01-01T12:00:00Z)", or "" if no live process holds it.
std::string run_directory_holder(const std::string& dir);

/// Check, without creating or removing anything, that @p dir may receive a
/// new run. @p entry names the parameter (e.g. "Output/Directory") in the
/// messages. Throws InputError if @p dir is a file, is held by a live run, is
/// non-empty without @p overwrite, or is non-empty without run_info.txt.
/// @p can_restart: whether the refusal may suggest --restart.
void check_output_directory(const std::string& dir, const std::string& entry,
                            bool overwrite, bool can_restart = true);

/// Create @p dir (with parents), take its lock (lock_run_directory), check it
/// again (check_output_directory) and empty it, and write run_info.txt with
/// @p program, the version, the commit, the date and @p command_line. Throws
/// InputError naming @p entry if @p dir is held by another run or cannot be
/// created or written.
void prepare_output_directory(const std::string& dir, const std::string& entry,
                              bool overwrite, const std::string& program,
                              const std::vector<std::string>& command_line,
                              bool can_restart = true);

/// The text of run_info.txt for @p program and @p command_line (also put into
/// CSV header comments).
std::string run_info_text(const std::string& program,
                          const std::vector<std::string>& command_line);

/// Replace every "{Subsection/Entry}" in @p pattern by @p lookup(path); a
/// lookup that throws turns into an InputError naming @p entry. Characters
/// that are not safe in file names ('/', spaces) in the values become '_'.
template <typename Lookup>
std::string expand_placeholders(const std::string& pattern, const std::string& entry,
                                Lookup&& lookup);

/// Implementation helpers of expand_placeholders.
std::string placeholder_safe(const std::string& value);
[[noreturn]] void throw_bad_placeholder(const std::string& entry,
                                        const std::string& pattern,
                                        const std::string& name, const std::string& why);

template <typename Lookup>
std::string expand_placeholders(const std::string& pattern, const std::string& entry,
                                Lookup&& lookup)
{
  std::string out;
  std::size_t i = 0;
  while (i < pattern.size())
  {
    const auto open = pattern.find('{', i);
    if (open == std::string::npos)
    {
      out += pattern.substr(i);
      break;
    }
    const auto close = pattern.find('}', open);
    if (close == std::string::npos)
      throw_bad_placeholder(entry, pattern, pattern.substr(open), "no closing '}'");
    out += pattern.substr(i, open - i);
    const std::string name = pattern.substr(open + 1, close - open - 1);
    try
    {
      out += placeholder_safe(lookup(name));
    }
    catch (const std::exception& e)
    {
      throw_bad_placeholder(entry, pattern, name, e.what());
    }
    i = close + 1;
  }
  return out;
}
} // namespace cosserat
