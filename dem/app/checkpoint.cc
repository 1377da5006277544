#include "dem/app/checkpoint.h"

#include "common/binary_io.h"

#include <stdexcept>

namespace cosserat::dem
{
std::string checkpoint_path(const std::string& dir)
{
  return dir + "/checkpoint/checkpoint.bin";
}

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

void write_checkpoint_header(std::ostream& out, const CheckpointHeader& h)
{
  write_raw(out, checkpoint_magic);
  write_raw(out, checkpoint_version);
  write_raw(out, h.build);
  write_raw(out, h.parameters);
  write_raw(out, h.dim);
  write_raw(out, h.test);
}

CheckpointHeader read_checkpoint_header(std::istream& in)
{
  std::uint64_t magic = 0;
  std::uint32_t version = 0;
  read_raw(in, magic);
  read_raw(in, version);
  if (magic != checkpoint_magic || version != checkpoint_version)
    throw std::runtime_error("not a cosserat-dem checkpoint of this format");
  CheckpointHeader h;
  read_raw(in, h.build);
  read_raw(in, h.parameters);
  read_raw(in, h.dim);
  read_raw(in, h.test);
  return h;
}
} // namespace cosserat::dem
