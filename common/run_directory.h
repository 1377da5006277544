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
 * temporary name and renamed, so each file on disk is complete at any moment.
 */

#include <string>
#include <vector>

namespace cosserat
{
/// The file that marks a run folder: program, version, commit, command line.
inline constexpr const char* run_info_file = "run_info.txt";

/// Check, without creating or removing anything, that @p dir may receive a
/// new run. @p entry names the parameter (e.g. "Output/Directory") in the
/// messages. Throws InputError if @p dir is a file, is non-empty without
/// @p overwrite, or is non-empty without run_info.txt.
void check_output_directory(const std::string& dir, const std::string& entry,
                            bool overwrite);

/// Create @p dir (with parents) or empty it (after check_output_directory), and
/// write run_info.txt with @p program, the version, the commit, the date and
/// @p command_line. Throws InputError naming @p entry if @p dir cannot be
/// created or written.
void prepare_output_directory(const std::string& dir, const std::string& entry,
                              bool overwrite, const std::string& program,
                              const std::vector<std::string>& command_line);

/// Write @p text to @p path through "<path>.tmp" and a rename, so that @p path
/// is always either the old or the new complete file (common/atomic_file.h).
/// Throws std::runtime_error naming the file and the reason on failure; the
/// temporary is removed.
void write_file_atomically(const std::string& path, const std::string& text);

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
