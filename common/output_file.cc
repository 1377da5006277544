#include "common/output_file.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace cosserat
{
namespace fs = std::filesystem;

std::string error_text(int errnum)
{
  char buffer[256];
  // the GNU strerror_r returns the text (maybe not in buffer)
  return strerror_r(errnum, buffer, sizeof buffer);
}

namespace
{
std::string parent_of(const std::string& path)
{
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

/// Write all of @p size bytes to @p fd; returns 0 or the errno of the failure.
int write_all(int fd, const char* data, std::size_t size)
{
  std::size_t done = 0;
  while (done < size)
  {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0)
    {
      if (errno == EINTR)
        continue;
      return errno;
    }
    if (n == 0)
      return ENOSPC; // no progress: the device takes no more
    done += std::size_t(n);
  }
  return 0;
}
} // namespace

void sync_directory(const std::string& dir)
{
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    throw OutputError("cannot open the folder '" + dir +
                      "' to sync it: " + error_text(errno));
  // EINVAL: the file system does not sync folders (e.g. some network mounts)
  const int status = ::fsync(fd) == 0 || errno == EINVAL ? 0 : errno;
  ::close(fd);
  if (status != 0)
    throw OutputError("cannot sync the folder '" + dir + "': " + error_text(status));
}

void write_file_atomically(const std::string& path, const std::string& text)
{
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0)
    throw OutputError("cannot write '" + path + "': cannot create '" + tmp +
                      "': " + error_text(errno));
  auto fail = [&](const std::string& step, int errnum, bool close_fd)
  {
    if (close_fd)
      ::close(fd);
    ::unlink(tmp.c_str());
    throw OutputError("cannot write '" + path + "'" + step + ": " + error_text(errnum));
  };
  if (const int e = write_all(fd, text.data(), text.size()))
    fail("", e, true);
  struct stat st;
  if (::fstat(fd, &st) != 0)
    fail(" (size check)", errno, true);
  if (std::uint64_t(st.st_size) != text.size())
    fail(" (" + std::to_string(st.st_size) + " of " + std::to_string(text.size()) +
             " bytes on disk)",
         ENOSPC, true);
  if (::fdatasync(fd) != 0 && errno != EINVAL)
    fail(" (flush to disk)", errno, true);
  if (::close(fd) != 0)
    fail(" (close)", errno, false);
  if (::rename(tmp.c_str(), path.c_str()) != 0)
  {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw OutputError("cannot rename '" + tmp + "' to '" + path + "': " + error_text(e));
  }
  sync_directory(parent_of(path));
}

void rename_durably(const std::string& from, const std::string& to)
{
  if (::rename(from.c_str(), to.c_str()) != 0)
    throw OutputError("cannot rename '" + from + "' to '" + to +
                      "': " + error_text(errno));
  sync_directory(parent_of(to));
}

void check_room(const std::string& dir, std::uint64_t largest, std::uint64_t total,
                const std::string& what)
{
  struct rlimit limit;
  if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      largest > limit.rlim_cur)
    throw OutputError(
        "cannot write " + what + " into '" + dir + "': " + error_text(EFBIG) +
        " (its largest file needs about " + std::to_string(largest / 1000 + 1) +
        " kB, the file-size limit is " + std::to_string(limit.rlim_cur / 1000) + " kB)");
  struct statvfs fs_stat;
  if (::statvfs(dir.c_str(), &fs_stat) == 0 &&
      std::uint64_t(fs_stat.f_bavail) * fs_stat.f_frsize < total)
    throw OutputError(
        "cannot write " + what + " into '" + dir + "': " + error_text(ENOSPC) +
        " (it needs about " + std::to_string(total / 1000000 + 1) + " MB, " +
        std::to_string(std::uint64_t(fs_stat.f_bavail) * fs_stat.f_frsize / 1000000) +
        " MB are free)");
}

void ignore_file_size_signal()
{
  std::signal(SIGXFSZ, SIG_IGN);
}

std::uint32_t file_checksum(const std::string& path, std::uint64_t& size)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot read '" + path + "'");
  uLong crc = crc32(0L, Z_NULL, 0);
  size = 0;
  std::vector<char> buffer(1 << 16);
  while (in)
  {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0)
      break;
    crc = crc32(crc, reinterpret_cast<const Bytef*>(buffer.data()), uInt(n));
    size += std::uint64_t(n);
  }
  if (in.bad())
    throw std::runtime_error("cannot read '" + path + "'");
  return std::uint32_t(crc);
}
} // namespace cosserat
