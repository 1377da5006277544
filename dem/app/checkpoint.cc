#include "dem/app/checkpoint.h"

#include "common/atomic_file.h"
#include "common/binary_io.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cosserat::dem
{
namespace fs = std::filesystem;

std::string checkpoint_path(const std::string& dir)
{
  return dir + "/checkpoint/checkpoint.bin";
}

std::string previous_checkpoint_path(const std::string& dir)
{
  return dir + "/checkpoint/checkpoint_previous.bin";
}

namespace
{
void write_pvd_entries(std::ostream& out,
                       const std::vector<std::pair<double, std::string>>& e)
{
  write_raw(out, static_cast<std::uint64_t>(e.size()));
  for (const auto& [t, f] : e)
  {
    write_raw(out, t);
    write_raw(out, f);
  }
}

void read_pvd_entries(std::istream& in, std::vector<std::pair<double, std::string>>& e)
{
  std::uint64_t n = 0;
  read_raw(in, n);
  if (n > 100000000)
    throw std::runtime_error("the checkpoint is damaged");
  e.resize(n);
  for (auto& [t, f] : e)
  {
    read_raw(in, t);
    read_raw(in, f);
  }
}

/// magic, version, body size, checksum.
constexpr std::size_t preamble_bytes = 8 + 4 + 8 + 8;
} // namespace

void write_checkpoint(const std::string& dir, const CheckpointHeader& h,
                      const std::string& rest)
{
  std::ostringstream b(std::ios::binary);
  write_raw(b, h.build);
  write_raw(b, h.parameters);
  write_raw(b, h.dim);
  write_raw(b, h.test);
  write_raw(b, h.state_format);
  b << rest;
  const std::string body = b.str();
  {
    std::error_code ec;
    fs::create_directories(dir + "/checkpoint", ec);
    if (ec)
      throw WriteError("cannot create " + dir + "/checkpoint: " + ec.message());
  }
  const std::string path = checkpoint_path(dir);
  AtomicFile out(path + ".new", true);
  write_raw(out, checkpoint_magic);
  write_raw(out, checkpoint_version);
  write_raw(out, static_cast<std::uint64_t>(body.size()));
  write_raw(out, checksum64(body));
  out << body;
  out.commit(); // checkpoint.bin.new, complete and on the disk
  // The last good checkpoint becomes the previous one (a second name for the
  // same file), then the new one takes its place: checkpoint.bin is the old
  // or the new file at every moment.
  std::error_code ec;
  const std::string previous = previous_checkpoint_path(dir);
  if (fs::exists(path))
  {
    fs::remove(previous + ".new", ec);
    fs::create_hard_link(path, previous + ".new", ec);
    if (ec)
      fs::copy_file(path, previous + ".new", fs::copy_options::overwrite_existing, ec);
    if (!ec)
      fs::rename(previous + ".new", previous, ec);
    if (ec)
    {
      fs::remove(path + ".new");
      throw WriteError("cannot write " + previous + ": " + ec.message());
    }
  }
  fs::rename(path + ".new", path, ec);
  if (ec)
  {
    fs::remove(path + ".new");
    throw WriteError("cannot write " + path + ": " + ec.message());
  }
}

Checkpoint read_checkpoint(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!fs::is_regular_file(path) || !in)
    throw CheckpointError(path + " does not exist or cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  const std::string file = s.str();
  std::istringstream p(file);
  std::uint64_t magic = 0, size = 0, sum = 0;
  std::uint32_t version = 0;
  if (file.size() < preamble_bytes)
    throw CheckpointError(path + " is truncated (" + std::to_string(file.size()) +
                          " bytes, not even its header)");
  read_raw(p, magic);
  read_raw(p, version);
  read_raw(p, size);
  read_raw(p, sum);
  if (magic != checkpoint_magic)
    throw CheckpointError(path + " is not a cosserat-dem checkpoint");
  if (version != checkpoint_version)
    throw CheckpointError(path + " is a checkpoint of format " + std::to_string(version) +
                          "; this build reads format " +
                          std::to_string(checkpoint_version));
  if (file.size() != preamble_bytes + size)
    throw CheckpointError(
        path + " is " + (file.size() < preamble_bytes + size ? "truncated" : "too long") +
        " (" + std::to_string(file.size()) + " bytes, " +
        std::to_string(preamble_bytes + size) + " written)");
  Checkpoint c;
  c.body = file.substr(preamble_bytes);
  if (checksum64(c.body) != sum)
    throw CheckpointError(path + " is corrupted (its checksum does not match its "
                                 "contents)");
  std::istringstream b(c.body);
  try
  {
    read_raw(b, c.header.build);
    read_raw(b, c.header.parameters);
    read_raw(b, c.header.dim);
    read_raw(b, c.header.test);
    read_raw(b, c.header.state_format);
  }
  catch (const std::exception& e)
  {
    throw CheckpointError(path + ": " + e.what());
  }
  c.body = c.body.substr(static_cast<std::size_t>(b.tellg()));
  return c;
}

void write_output_state(std::ostream& out, const OutputState& s)
{
  write_raw(out, s.csv);
  write_raw(out, s.snapshots);
  write_pvd_entries(out, s.particles_pvd);
  write_pvd_entries(out, s.contacts_pvd);
  write_raw(out, s.computes);
  write_raw(out, s.wall_seconds);
}

void read_output_state(std::istream& in, OutputState& s)
{
  read_raw(in, s.csv);
  read_raw(in, s.snapshots);
  read_pvd_entries(in, s.particles_pvd);
  read_pvd_entries(in, s.contacts_pvd);
  read_raw(in, s.computes);
  read_raw(in, s.wall_seconds);
}
} // namespace cosserat::dem
