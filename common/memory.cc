#include "common/memory.h"

#include <sys/resource.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace cosserat
{
namespace
{
std::uint64_t read_number(const char* path)
{
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max")
    return std::numeric_limits<std::uint64_t>::max();
  try
  {
    return std::stoull(word);
  }
  catch (...)
  {
    return std::numeric_limits<std::uint64_t>::max();
  }
}
/// A "Key:  N kB" line of /proc/self/status in bytes (0 if absent).
std::uint64_t process_status_bytes(const std::string& key)
{
  std::ifstream status("/proc/self/status");
  std::string word;
  while (status >> word)
    if (word == key)
    {
      std::uint64_t kb = 0;
      status >> kb;
      return kb * 1024;
    }
  return 0;
}
} // namespace

std::uint64_t available_memory_bytes()
{
  std::uint64_t available = std::numeric_limits<std::uint64_t>::max();
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kb;
  std::string unit;
  while (meminfo >> key >> kb >> unit)
    if (key == "MemAvailable:")
    {
      available = kb * 1024;
      break;
    }
  // cgroup v2, then v1
  std::uint64_t limit = read_number("/sys/fs/cgroup/memory.max");
  std::uint64_t used = read_number("/sys/fs/cgroup/memory.current");
  if (limit == std::numeric_limits<std::uint64_t>::max())
  {
    limit = read_number("/sys/fs/cgroup/memory/memory.limit_in_bytes");
    used = read_number("/sys/fs/cgroup/memory/memory.usage_in_bytes");
  }
  if (limit < (std::uint64_t(1) << 60) && used < limit)
    available = std::min(available, limit - used);
  // ulimit -v (address space) and -d (data segment), less what is mapped now
  const std::uint64_t mapped = process_status_bytes("VmSize:");
  for (const int resource : {RLIMIT_AS, RLIMIT_DATA})
  {
    struct rlimit r;
    if (::getrlimit(resource, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
      available = std::min<std::uint64_t>(available,
                                          r.rlim_cur > mapped ? r.rlim_cur - mapped : 0);
  }
  return available == std::numeric_limits<std::uint64_t>::max() ? 0 : available;
}

std::string format_bytes(double bytes)
{
  std::ostringstream s;
  s.precision(3);
  if (bytes >= 1e12)
    s << bytes / 1e12 << " TB";
  else if (bytes >= 1e9)
    s << bytes / 1e9 << " GB";
  else if (bytes >= 1e6)
    s << bytes / 1e6 << " MB";
  else
    s << bytes / 1e3 << " kB";
  return s.str();
}
} // namespace cosserat
