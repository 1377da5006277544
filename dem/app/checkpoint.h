#pragma once
/**
 * @file
 * Checkpoints of cosserat-dem runs: <Output/Directory>/checkpoint/checkpoint.bin.
 *
 * File layout: the magic "COSSDMCK", the format version, the size of the
 * body and its 64-bit FNV-1a checksum, then the body (the header below and
 * what the run saves). A checkpoint is verified whole (magic, version, size,
 * checksum) before anything of it is used, so a truncated or corrupted file
 * is refused before the run writes anything.
 *
 * Writing: the new file goes to a temporary name, is flushed to the disk
 * and renamed into place; the checkpoint it replaces is kept as
 * checkpoint_previous.bin. A kill, a full disk or a file-size limit during
 * the write leaves both the last and the earlier checkpoint as they were.
 */

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cosserat::dem
{
inline constexpr std::uint64_t checkpoint_magic = 0x434f5353444d434bULL; // "COSSDMCK"
/// Version 2: size and checksum; the state format of the engine in the header.
inline constexpr std::uint32_t checkpoint_version = 2;

/// <dir>/checkpoint/checkpoint.bin and the one it replaced.
std::string checkpoint_path(const std::string& dir);
std::string previous_checkpoint_path(const std::string& dir);

/// What identifies the run a checkpoint belongs to.
struct CheckpointHeader
{
  std::string build;              ///< version_text of the writer
  std::string parameters;         ///< run_defining_parameters of the run
  std::int32_t dim = 0, test = 0; ///< Dimension and TestKind
  std::uint64_t state_format = 0; ///< the engine's state format (Simulation)
};

/// A checkpoint that cannot be used: what is wrong with the file.
struct CheckpointError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// A verified checkpoint: its header and the rest of its body.
struct Checkpoint
{
  CheckpointHeader header;
  std::string body;
};

/// Write a checkpoint of @p header and @p body into @p dir (see the file
/// comment); throws std::runtime_error (from common/atomic_file.h) naming
/// the file and the reason when it cannot be written.
void write_checkpoint(const std::string& dir, const CheckpointHeader& header,
                      const std::string& body);

/// Read and verify the checkpoint @p path; throws CheckpointError saying
/// what is wrong (missing, truncated, corrupted, another format).
Checkpoint read_checkpoint(const std::string& path);

/// The output state of a run that a restart needs.
struct OutputState
{
  std::string csv;            ///< the main CSV so far
  unsigned int snapshots = 0; ///< VTU files written
  std::vector<std::pair<double, std::string>> particles_pvd, contacts_pvd;
  std::string computes;    ///< the computes' restart data (save_computes)
  double wall_seconds = 0; ///< wall time of the earlier processes [s]
};
void write_output_state(std::ostream& out, const OutputState& s);
void read_output_state(std::istream& in, OutputState& s);
} // namespace cosserat::dem
