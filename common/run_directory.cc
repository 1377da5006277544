#include "common/run_directory.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/version.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace cosserat
{
namespace fs = std::filesystem;

namespace
{
std::string now_utc()
{
  const std::time_t now =
      std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return date;
}

std::string host_name()
{
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  host[sizeof host - 1] = 0;
  return host;
}

/// "entry 'Output/Directory' = DIR" or "--restart DIR".
std::string directory_text(const std::string& entry, const std::string& dir)
{
  return entry.rfind("--", 0) == 0 ? entry + " " + dir : "entry '" + entry + "' = " + dir;
}

/// The fields of a lock file ("key: value" lines).
std::map<std::string, std::string> read_lock_fields(int fd)
{
  std::string text;
  char buffer[512];
  ssize_t n;
  ::lseek(fd, 0, SEEK_SET);
  while ((n = ::read(fd, buffer, sizeof buffer)) > 0 && text.size() < 4096)
    text.append(buffer, std::size_t(n));
  std::map<std::string, std::string> fields;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    const auto colon = line.find(": ");
    if (colon != std::string::npos)
      fields[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return fields;
}

std::string holder_text(const std::map<std::string, std::string>& f)
{
  auto get = [&](const char* key)
  {
    const auto it = f.find(key);
    return it == f.end() ? std::string("?") : it->second;
  };
  if (f.empty())
    return "a process that recorded nothing in the lock file";
  return get("program") + " (pid " + get("pid") + " on host " + get("host") +
         ", started " + get("started") + ")";
}

struct HeldLock
{
  std::string dir; ///< canonical
  std::string path;
  int fd = -1;
  dev_t device = 0;
  ino_t inode = 0;
  ~HeldLock() { release(); }
  void release()
  {
    if (fd < 0)
      return;
    struct stat st;
    // remove the file only while it is still ours
    if (::stat(path.c_str(), &st) == 0 && st.st_dev == device && st.st_ino == inode)
      ::unlink(path.c_str());
    ::close(fd);
    fd = -1;
    dir.clear();
  }
};
HeldLock held;

std::string canonical(const std::string& dir)
{
  std::error_code ec;
  const auto c = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  return ec ? dir : c.string();
}

/// Whether folder @p p holds anything besides a lock file.
bool has_results(const fs::path& p)
{
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(p, ec))
    if (item.path().filename() != lock_file)
      return true;
  return false;
}
} // namespace

std::string run_directory_holder(const std::string& dir)
{
  if (held.fd >= 0 && held.dir == canonical(dir))
    return ""; // this process
  const std::string path = dir + "/" + lock_file;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return "";
  std::string holder;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK)
    holder = holder_text(read_lock_fields(fd));
  ::close(fd); // also gives up the shared lock taken for the test
  return holder;
}

void lock_run_directory(const std::string& dir, const std::string& entry,
                        const std::string& program)
{
  const std::string where = directory_text(entry, dir);
  const std::string key = canonical(dir);
  if (held.fd >= 0)
  {
    if (held.dir == key)
      return;
    throw InputError(where + ": this process already runs in " + held.dir);
  }
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(where + ": no such directory");
  const std::string path = dir + "/" + lock_file;
  int fd = -1;
  struct stat st;
  for (int attempt = 0; attempt < 20; ++attempt)
  {
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0)
      throw InputError(where + ": cannot create the lock file '" + path +
                       "': " + error_text(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    {
      const int e = errno;
      if (e == EWOULDBLOCK)
      {
        const std::string holder = holder_text(read_lock_fields(fd));
        ::close(fd);
        throw InputError(where + " is in use by " + holder +
                         ", which holds its lock file " + lock_file +
                         ": wait until that run ends (or stop it), or choose another "
                         "directory");
      }
      // a file system without locks: run, but say that nothing guards the folder
      std::cerr << program << ": note: " << path
                << " cannot be locked (" + error_text(e) +
                       "): nothing keeps a second run out of this directory\n";
      break;
    }
    // the file may have been removed by the run that ended just now: then the
    // lock is on a file nobody else sees, and a new one must be made
    struct stat now;
    if (::fstat(fd, &st) == 0 && ::stat(path.c_str(), &now) == 0 &&
        st.st_dev == now.st_dev && st.st_ino == now.st_ino)
      break;
    ::close(fd);
    fd = -1;
  }
  if (fd < 0)
    throw InputError(where + ": cannot take the lock file '" + path +
                     "' (it keeps being replaced)");
  const auto previous = read_lock_fields(fd);
  if (!previous.empty())
  {
    std::string why = "which no longer runs";
    const auto pid = previous.find("pid");
    const auto host = previous.find("host");
    if (pid != previous.end() && host != previous.end() && host->second == host_name())
    {
      const long n = std::atol(pid->second.c_str());
      if (n > 0 && ::kill(pid_t(n), 0) == 0)
        why = "whose process id now belongs to a process that does not hold the lock";
    }
    else if (host != previous.end())
      why = "which holds the lock no longer";
    std::cerr << program << ": note: a stale lock " << path << " of "
              << holder_text(previous) << ", " << why
              << " (killed?), was found and is taken over\n";
  }
  std::ostringstream text;
  text << "program: " << program << "\nhost: " << host_name() << "\npid: " << ::getpid()
       << "\nstarted: " << now_utc() << "\n";
  const std::string t = text.str();
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, t.data(), t.size(), 0) != ssize_t(t.size()))
  {
    const int e = errno;
    ::close(fd);
    throw InputError(where + ": cannot write the lock file '" + path +
                     "': " + error_text(e));
  }
  ::fsync(fd);
  held.dir = key;
  held.path = path;
  held.fd = fd;
  held.device = st.st_dev;
  held.inode = st.st_ino;
}

void release_run_directory()
{
  held.release();
}

void check_output_directory(const std::string& dir, const std::string& entry,
                            bool overwrite, bool can_restart)
{
  std::error_code ec;
  const fs::path p(dir);
  if (!fs::exists(p, ec))
    return;
  if (!fs::is_directory(p, ec))
    throw InputError("entry '" + entry + "' = " + dir +
                     " is a file, not a directory: give a directory for the results");
  const std::string holder = run_directory_holder(dir);
  if (!holder.empty())
    throw InputError(directory_text(entry, dir) + " is in use by " + holder +
                     ", which holds its lock file " + lock_file +
                     ": wait until that run ends (or stop it), or choose another "
                     "directory");
  if (!has_results(p))
    return;
  const bool is_run = fs::exists(p / run_info_file, ec);
  if (!is_run)
    throw InputError("entry '" + entry + "' = " + dir +
                     " is a non-empty directory that holds no earlier run (no " +
                     run_info_file +
                     "): it is never emptied; choose a new or empty directory");
  // a command-line directory (calibrate) has neither the entry nor restarts
  const bool run = entry.rfind("Output/", 0) == 0;
  const std::string restart =
      can_restart ? ", or --restart " + dir + " to continue that run" : std::string();
  if (!overwrite)
    throw InputError(
        (run ? "entry '" + entry + "' = " : entry + " ") + dir +
        " holds the results of an earlier run: choose another directory, or give "
        "--overwrite" +
        (run ? " (or set Output/Overwrite = true) to replace them" + restart
             : std::string(" to replace them")));
}

std::string run_info_text(const std::string& program,
                          const std::vector<std::string>& command_line)
{
  std::ostringstream s;
  s << "program: " << program << "\n"
    << "version: " << version() << "\n"
    << "commit: " << git_commit() << "\n"
    << "started: " << now_utc() << "\n"
    << "host: " << host_name() << "\n"
    << "command:";
  for (const auto& a : command_line)
    s << " " << (a.find_first_of(" \t\"'") == std::string::npos ? a : "\"" + a + "\"");
  s << "\n";
  return s.str();
}

void prepare_output_directory(const std::string& dir, const std::string& entry,
                              bool overwrite, const std::string& program,
                              const std::vector<std::string>& command_line,
                              bool can_restart)
{
  check_output_directory(dir, entry, overwrite, can_restart);
  std::error_code ec;
  const fs::path p(dir);
  fs::create_directories(p, ec);
  if (ec || !fs::is_directory(p))
    throw InputError("entry '" + entry + "' = " + dir +
                     ": cannot create the output directory (" +
                     (ec ? ec.message() : std::string("not a directory")) + ")");
  // the folder's state counts once the lock is held: check it again
  lock_run_directory(dir, entry, program);
  check_output_directory(dir, entry, overwrite, can_restart);
  if (has_results(p))
    for (const auto& item : fs::directory_iterator(p))
    {
      if (item.path().filename() == lock_file)
        continue;
      fs::remove_all(item.path(), ec);
      if (ec)
        throw InputError("entry '" + entry + "' = " + dir + ": cannot remove '" +
                         item.path().string() + "' of the earlier run (" + ec.message() +
                         ")");
    }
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
