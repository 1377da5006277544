#pragma once
/**
 * @file
 * Checked writing of output files, shared by the three programs.
 *
 * Every file goes to "<path>.tmp" first: the bytes are written with write(2)
 * in a loop, the size on disk is compared with the size meant, the data are
 * flushed to the device (fdatasync), the descriptor is closed (NFS reports
 * late errors there), and only then is the file renamed into place and the
 * folder synced, so that @p path is always either the old or the new complete
 * file, also after a crash of the machine. A failure removes the temporary
 * file and throws an OutputError whose message names the file and the reason
 * (strerror), e.g. "cannot write 'out/response.csv': File too large".
 *
 * With a file-size limit (ulimit -f, prlimit --fsize) the kernel sends
 * SIGXFSZ, whose default action kills the process; the programs ignore it
 * (ignore_file_size_signal()) so that the write fails with EFBIG instead and
 * is reported like a full disk.
 */

#include <cstdint>
#include <stdexcept>
#include <string>

namespace cosserat
{
/// An output that could not be written: before a run the programs report it
/// as bad input (exit 2: the folder is not writable), during a run they stop
/// with exit 3 and keep what was written completely before.
class OutputError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// "strerror(@p errnum)" (thread-safe).
std::string error_text(int errnum);

/// Write @p text to @p path through "<path>.tmp", checked as described
/// above. Throws OutputError.
void write_file_atomically(const std::string& path, const std::string& text);

/// Rename @p from to @p to and sync the folder of @p to, so the rename
/// survives a crash. Throws OutputError naming both.
void rename_durably(const std::string& from, const std::string& to);

/// Flush the entries of folder @p dir to the device (fsync of the folder).
/// Throws OutputError.
void sync_directory(const std::string& dir);

/// Make sure that files of at most @p largest bytes, @p total together, fit
/// into folder @p dir now: the process's file-size limit (RLIMIT_FSIZE) and
/// the free space of the file system. For writers that cannot report a failed
/// write themselves (p4est aborts the process). Throws OutputError naming
/// @p what and the reason.
void check_room(const std::string& dir, std::uint64_t largest, std::uint64_t total,
                const std::string& what);

/// Ignore SIGXFSZ, so that exceeding a file-size limit fails the write
/// (EFBIG) instead of killing the process. Idempotent.
void ignore_file_size_signal();

/// CRC-32 (zlib's polynomial) of the file @p path and its size; throws
/// std::runtime_error if it cannot be read.
std::uint32_t file_checksum(const std::string& path, std::uint64_t& size);
} // namespace cosserat
