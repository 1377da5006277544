#pragma once
/**
 * @file
 * Checkpoints of the element tests: <Output/Directory>/checkpoint/checkpoint.bin,
 * written through a temporary file and a rename, so a kill while it is
 * written leaves the previous one.
 */

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace cosserat::dem
{
inline constexpr std::uint64_t checkpoint_magic = 0x434f5353444d434bULL; // "COSSDMCK"
inline constexpr std::uint32_t checkpoint_version = 1;

/// <dir>/checkpoint/checkpoint.bin
std::string checkpoint_path(const std::string& dir);

/// The output state of a biaxial or simple shear run that a restart needs.
struct OutputState
{
  std::string csv;            ///< the main CSV so far
  unsigned int snapshots = 0; ///< VTU files written
  std::vector<std::pair<double, std::string>> particles_pvd, contacts_pvd;
  std::string rotation_maps; ///< the rotation-map compute's restart data
  double wall_seconds = 0;   ///< wall time of the earlier processes [s]
};

/// The file names and times of a PVD series.
void write_pvd_entries(std::ostream& out,
                       const std::vector<std::pair<double, std::string>>& e);
void read_pvd_entries(std::istream& in, std::vector<std::pair<double, std::string>>& e);

/// The parts of a checkpoint before the simulation state.
struct CheckpointHeader
{
  std::string build;      ///< version_text of the writer
  std::string parameters; ///< run_defining_parameters of the run
  std::int32_t dim = 0, test = 0;
};

void write_checkpoint_header(std::ostream& out, const CheckpointHeader& h);
/// Throws std::runtime_error for a file of another format.
CheckpointHeader read_checkpoint_header(std::istream& in);
} // namespace cosserat::dem
