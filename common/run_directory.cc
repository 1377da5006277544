#include "common/run_directory.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/version.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cosserat
{
namespace fs = std::filesystem;

void check_output_directory(const std::string& dir, const std::string& entry,
                            bool overwrite)
{
  std::error_code ec;
  const fs::path p(dir);
  if (!fs::exists(p, ec))
    return;
  if (!fs::is_directory(p, ec))
    throw InputError("entry '" + entry + "' = " + dir +
                     " is a file, not a directory: give a directory for the results");
  if (fs::is_empty(p, ec))
    return;
  const bool is_run = fs::exists(p / run_info_file, ec);
  if (!is_run)
    throw InputError("entry '" + entry + "' = " + dir +
                     " is a non-empty directory that holds no earlier run (no " +
                     run_info_file +
                     "): it is never emptied; choose a new or empty directory");
  // a command-line directory (calibrate) has neither the entry nor restarts
  const bool run = entry.rfind("Output/", 0) == 0;
  if (!overwrite)
    throw InputError(
        (run ? "entry '" + entry + "' = " : entry + " ") + dir +
        " holds the results of an earlier run: choose another directory, or give "
        "--overwrite" +
        (run ? " (or set Output/Overwrite = true) to replace them, or --restart " + dir +
                   " to continue that run"
             : std::string(" to replace them")));
}

std::string run_info_text(const std::string& program,
                          const std::vector<std::string>& command_line)
{
  std::ostringstream s;
  const std::time_t now =
      std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  s << "program: " << program << "\n"
    << "version: " << version() << "\n"
    << "commit: " << git_commit() << "\n"
    << "started: " << date << "\n"
    << "host: " << host << "\n"
    << "command:";
  for (const auto& a : command_line)
    s << " " << (a.find_first_of(" \t\"'") == std::string::npos ? a : "\"" + a + "\"");
  s << "\n";
  return s.str();
}

void prepare_output_directory(const std::string& dir, const std::string& entry,
                              bool overwrite, const std::string& program,
                              const std::vector<std::string>& command_line)
{
  check_output_directory(dir, entry, overwrite);
  std::error_code ec;
  const fs::path p(dir);
  if (fs::exists(p, ec) && !fs::is_empty(p, ec))
    for (const auto& item : fs::directory_iterator(p))
    {
      fs::remove_all(item.path(), ec);
      if (ec)
        throw InputError("entry '" + entry + "' = " + dir + ": cannot remove '" +
                         item.path().string() + "' of the earlier run (" + ec.message() +
                         ")");
    }
  fs::create_directories(p, ec);
  if (ec || !fs::is_directory(p))
    throw InputError("entry '" + entry + "' = " + dir +
                     ": cannot create the output directory (" +
                     (ec ? ec.message() : std::string("not a directory")) + ")");
  try
  {
    write_file_atomically((p / run_info_file).string(),
                          run_info_text(program, command_line));
  }
  catch (const std::exception& e)
  {
    throw InputError("entry '" + entry + "' = " + dir +
                     ": the output directory is not writable (" + e.what() + ")");
  }
}

void write_file_atomically(const std::string& path, const std::string& text)
{
  AtomicFile out(path);
  out << text;
  out.commit();
}

std::string placeholder_safe(const std::string& value)
{
  std::string out;
  for (char c : value)
    out += (c == '/' || c == ' ' || c == '\t' || c == '\\' || c == ':' || c == '*' ||
            c == '?' || c == '"' || c == '<' || c == '>' || c == '|')
               ? '_'
               : c;
  return out;
}

void throw_bad_placeholder(const std::string& entry, const std::string& pattern,
                           const std::string& name, const std::string& why)
{
  throw InputError("entry '" + entry + "' = " + pattern + ": the placeholder {" + name +
                   "} does not name an entry (" + why +
                   "); write {Subsection/Entry}, e.g. {Material/Internal length}");
}
} // namespace cosserat
