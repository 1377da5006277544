#pragma once
/**
 * @file
 * An output file stream that writes to "<path>.tmp" and renames it to @p path
 * when it is committed, so that @p path is always either absent, the old file
 * or the complete new one (a run killed while writing leaves no half file).
 * A write that fails (a full disk, a file-size limit, a missing directory)
 * throws WriteError naming the file and the reason (strerror) and
 * removes the temporary. Header-only, so that the DEM engine needs no library
 * for it.
 */

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fcntl.h>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace cosserat
{
/// A file that could not be written: the message names it and the reason.
struct WriteError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// A file buffer that keeps the errno of its first failed write.
class ErrnoFileBuf : public std::filebuf
{
public:
  int error = 0;

protected:
  int_type overflow(int_type c) override
  {
    errno = 0;
    const int_type r = std::filebuf::overflow(c);
    if (traits_type::eq_int_type(r, traits_type::eof()) && !error)
      error = errno ? errno : EIO;
    return r;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override
  {
    errno = 0;
    const std::streamsize r = std::filebuf::xsputn(s, n);
    if (r < n && !error)
      error = errno ? errno : EIO;
    return r;
  }
  int sync() override
  {
    errno = 0;
    const int r = std::filebuf::sync();
    if (r != 0 && !error)
      error = errno ? errno : EIO;
    return r;
  }
};

class AtomicFile : public std::ostream
{
public:
  /// Open "<path>.tmp". With @p durable the file and its directory are
  /// flushed to the disk (fsync) at the commit, so that the rename survives
  /// a power loss (checkpoints); otherwise the kernel writes them back later.
  explicit AtomicFile(const std::string& path, bool durable = false)
      : std::ostream(nullptr), path(path), durable(durable),
        exceptions_at_start(std::uncaught_exceptions())
  {
    rdbuf(&buf);
    errno = 0;
    if (!buf.open(path + ".tmp", std::ios::out | std::ios::binary | std::ios::trunc))
    {
      open_errno = errno ? errno : EIO;
      setstate(std::ios::badbit);
    }
  }
  AtomicFile(AtomicFile&& o) noexcept
      : std::ostream(std::move(o)), buf(std::move(o.buf)), path(std::move(o.path)),
        durable(o.durable), done(o.done), open_errno(o.open_errno),
        exceptions_at_start(o.exceptions_at_start)
  {
    rdbuf(&buf);
    o.done = true;
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Close and rename into place; throws WriteError naming the file and the
  /// reason if it could not be written (the temporary is removed).
  void commit()
  {
    if (done)
      return;
    done = true;
    const std::string tmp = path + ".tmp";
    flush();
    bool ok = buf.is_open() && good() && !buf.error;
    int error = open_errno ? open_errno : buf.error;
    if (buf.is_open() && !buf.close() && ok)
      ok = false, error = buf.error ? buf.error : (errno ? errno : EIO);
    if (ok && durable && !sync_file(tmp))
      ok = false, error = errno;
    if (ok && std::rename(tmp.c_str(), path.c_str()) != 0)
      ok = false, error = errno;
    if (!ok)
    {
      std::remove(tmp.c_str());
      throw WriteError("cannot write " + path + ": " + reason(error));
    }
    if (durable)
      sync_file(directory_of(path));
  }
  /// As commit(), the usual name of a stream's close.
  void close() { commit(); }

  /// Commits, unless an exception is unwinding the writer: then the
  /// half-written temporary is discarded and @p path stays as it was.
  ~AtomicFile()
  {
    if (done)
      return;
    if (std::uncaught_exceptions() > exceptions_at_start)
    {
      done = true;
      buf.close();
      std::remove((path + ".tmp").c_str());
      return;
    }
    try
    {
      commit();
    }
    catch (...)
    {
    }
  }

private:
  static std::string reason(int error)
  {
    return error ? std::strerror(error) : "the stream failed";
  }
  static std::string directory_of(const std::string& p)
  {
    const auto slash = p.find_last_of('/');
    return slash == std::string::npos ? "." : (slash == 0 ? "/" : p.substr(0, slash));
  }
  /// fsync of a file or directory; false (errno set) on failure.
  static bool sync_file(const std::string& p)
  {
    const int fd = ::open(p.c_str(), O_RDONLY);
    if (fd < 0)
      return false;
    const int r = ::fsync(fd);
    const int e = errno;
    ::close(fd);
    errno = e;
    return r == 0;
  }

  ErrnoFileBuf buf;
  std::string path;
  bool durable = false;
  bool done = false;
  int open_errno = 0;
  int exceptions_at_start = 0;
};
} // namespace cosserat
