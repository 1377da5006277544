#pragma once
/**
 * @file
 * An output file stream that writes to "<path>.tmp" and renames it to @p path
 * when it is closed, so that @p path is always either absent, the old file or
 * the complete new one (a run killed while writing leaves no half file).
 */

#include <cstdio>
#include <exception>
#include <fstream>
#include <stdexcept>
#include <string>

namespace cosserat::dem
{
class AtomicFile : public std::ofstream
{
public:
  explicit AtomicFile(const std::string& path)
      : std::ofstream(path + ".tmp", std::ios::binary | std::ios::trunc), path(path),
        exceptions_at_start(std::uncaught_exceptions())
  {
  }
  AtomicFile(AtomicFile&& o) noexcept
      : std::ofstream(std::move(o)), path(std::move(o.path)), done(o.done),
        exceptions_at_start(o.exceptions_at_start)
  {
    o.done = true;
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Close and rename into place; throws std::runtime_error if the file could
  /// not be written (the temporary is removed).
  void commit()
  {
    if (done)
      return;
    done = true;
    flush();
    const bool ok = good();
    std::ofstream::close();
    if (!ok || std::rename((path + ".tmp").c_str(), path.c_str()) != 0)
    {
      std::remove((path + ".tmp").c_str());
      throw std::runtime_error("cannot write " + path);
    }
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
      std::ofstream::close();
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
  std::string path;
  bool done = false;
  int exceptions_at_start = 0;
};
} // namespace cosserat::dem
