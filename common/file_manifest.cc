#include "common/file_manifest.h"

#include "common/output_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <vector>

namespace cosserat
{
namespace fs = std::filesystem;

namespace
{
std::string hex(std::uint32_t x)
{
  std::ostringstream s;
  s << "0x" << std::hex << std::setw(8) << std::setfill('0') << x;
  return s.str();
}
} // namespace

void write_manifest(const std::string& folder, const std::string& format)
{
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(folder, ec))
  {
    const std::string name = item.path().filename().string();
    if (item.is_regular_file() && name != manifest_file &&
        !(name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0))
      names.push_back(name);
  }
  if (ec)
    throw OutputError("cannot list '" + folder + "': " + ec.message());
  std::sort(names.begin(), names.end());
  std::ostringstream text;
  text << format << "\n";
  for (const auto& name : names)
  {
    std::uint64_t size = 0;
    std::uint32_t crc = 0;
    try
    {
      crc = file_checksum(folder + "/" + name, size);
    }
    catch (const std::exception& e)
    {
      throw OutputError(std::string("cannot check what was written: ") + e.what());
    }
    text << "file " << name << " " << size << " " << hex(crc) << "\n";
  }
  write_file_atomically(folder + "/" + manifest_file, text.str());
}

std::string check_manifest(const std::string& folder, const std::string& format)
{
  const std::string path = folder + "/" + manifest_file;
  std::ifstream in(path);
  if (!in)
    return "'" + path + "' is missing: the folder was not written completely, or by a " +
           "version that wrote no manifest";
  std::string first;
  std::getline(in, first);
  if (first != format)
    return "'" + path + "' says '" + first.substr(0, 80) + "', but this program reads '" +
           format + "'";
  std::string line;
  unsigned int n = 0;
  while (std::getline(in, line))
  {
    if (line.empty())
      continue;
    std::istringstream words(line);
    std::string word, name, crc_text;
    std::uint64_t size = 0;
    if (!(words >> word >> name >> size >> crc_text) || word != "file")
      return "'" + path + "' is corrupt (line '" + line.substr(0, 80) + "')";
    ++n;
    const std::string file = folder + "/" + name;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      return "'" + file + "' is missing";
    std::uint64_t actual_size = 0;
    std::uint32_t crc = 0;
    try
    {
      crc = file_checksum(file, actual_size);
    }
    catch (const std::exception& e)
    {
      return e.what();
    }
    if (actual_size != size)
      return "'" + file + "' has " + std::to_string(actual_size) + " bytes, but " +
             std::to_string(size) + " were written (truncated or changed since)";
    if (hex(crc) != crc_text)
      return "'" + file + "' is corrupt: its checksum " + hex(crc) +
             " differs from the one recorded when it was written, " + crc_text;
  }
  if (n == 0)
    return "'" + path + "' lists no files";
  return "";
}
} // namespace cosserat
