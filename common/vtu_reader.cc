#include "common/vtu_reader.h"

#include "common/input_error.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace cosserat
{
namespace
{
/// The attribute @p name of the XML start tag @p tag ("" if absent).
std::string attribute(const std::string& tag, const std::string& name)
{
  const std::string key = " " + name + "=\"";
  const auto a = tag.find(key);
  if (a == std::string::npos)
    return "";
  const auto b = tag.find('"', a + key.size());
  return tag.substr(a + key.size(), b - (a + key.size()));
}

std::vector<unsigned char> base64_decode(const std::string& text)
{
  static const auto table = []()
  {
    std::vector<int> t(256, -1);
    const char* chars =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i)
      t[static_cast<unsigned char>(chars[i])] = i;
    return t;
  }();
  std::vector<unsigned char> out;
  out.reserve(text.size() * 3 / 4);
  unsigned int buffer = 0;
  int bits = 0;
  for (const char c : text)
  {
    if (c == '=')
    {
      // padding ends a block: VTK may encode a header and its data apart
      buffer = 0;
      bits = 0;
      continue;
    }
    const int v = table[static_cast<unsigned char>(c)];
    if (v < 0)
      continue; // white space
    buffer = (buffer << 6) | unsigned(v);
    bits += 6;
    if (bits >= 8)
    {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

std::string without_spaces(const std::string& s)
{
  std::string t;
  t.reserve(s.size());
  for (const char c : s)
    if (!std::isspace(static_cast<unsigned char>(c)))
      t.push_back(c);
  return t;
}

/// The start tag and the body of the first element <@p name ...> at or after
/// @p from; false if there is none. A self-closing element has no body.
bool element(const std::string& xml, const std::string& name, std::size_t from,
             std::size_t to, std::string& tag, std::string& body, std::size_t& end)
{
  std::size_t a = from;
  while (true)
  {
    a = xml.find("<" + name, a);
    if (a == std::string::npos || a >= to)
      return false;
    const char next = a + name.size() + 1 < xml.size() ? xml[a + name.size() + 1] : '>';
    if (next == ' ' || next == '>' || next == '/' || next == '\n' || next == '\t')
      break;
    a += name.size() + 1;
  }
  const auto b = xml.find('>', a);
  if (b == std::string::npos)
    return false;
  tag = xml.substr(a, b - a + 1);
  if (tag.size() >= 2 && tag[tag.size() - 2] == '/')
  {
    body.clear();
    end = b + 1;
    return true;
  }
  const auto c = xml.find("</" + name + ">", b);
  if (c == std::string::npos)
    return false;
  body = xml.substr(b + 1, c - b - 1);
  end = c + name.size() + 3;
  return true;
}
} // namespace

VtuFile::VtuFile(const std::string& path) : where_("file '" + path + "'")
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(where_ + " cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  // a file cut short (a killed writer, a full disk) lacks its last line
  const auto last = text.find_last_not_of(" \t\r\n");
  if (last == std::string::npos || last < 9 ||
      text.compare(last - 9, 10, "</VTKFile>") != 0)
    throw InputError(where_ + " is truncated or not a VTK XML file (it does not end with "
                              "</VTKFile>)");
  // the appended data are raw bytes: search the XML before them only
  const auto data_tag = text.find("<AppendedData");
  if (data_tag != std::string::npos)
  {
    const auto close = text.find('>', data_tag);
    const auto underscore = text.find('_', close);
    if (close == std::string::npos || underscore == std::string::npos)
      throw InputError(where_ + ": a truncated <AppendedData> section");
    const std::string tag = text.substr(data_tag, close - data_tag + 1);
    const std::string encoding = attribute(tag, "encoding");
    if (encoding != "raw" && encoding != "base64")
      throw InputError(where_ + ": appended data of encoding '" + encoding +
                       "' are not read (raw or base64)");
    appended_base64_ = encoding == "base64";
    appended_ = text.substr(underscore + 1);
    xml_ = text.substr(0, data_tag);
  }
  else
    xml_ = std::move(text);

  const auto root = xml_.find("<VTKFile");
  if (root == std::string::npos ||
      attribute(xml_.substr(root, xml_.find('>', root) - root), "type") !=
          "UnstructuredGrid")
    throw InputError(where_ + ": not a VTU (XML UnstructuredGrid) file");
  const std::string root_tag = xml_.substr(root, xml_.find('>', root) - root + 1);
  const std::string compressor = attribute(root_tag, "compressor");
  if (!compressor.empty() && compressor != "vtkZLibDataCompressor")
    throw InputError(where_ + ": data compressed by " + compressor +
                     " are not read; save the file uncompressed or with zlib (in "
                     "ParaView: File > Save Data, Compressor Type = ZLib or None)");
  compressed_ = !compressor.empty();
  header64_ = attribute(root_tag, "header_type") == "UInt64";
  if (attribute(root_tag, "byte_order") == "BigEndian")
    throw InputError(where_ + ": big-endian data are not read");
  std::size_t pieces = 0;
  for (auto a = xml_.find("<Piece"); a != std::string::npos;
       a = xml_.find("<Piece", a + 1))
    ++pieces;
  if (pieces != 1)
    throw InputError(where_ + ": " + std::to_string(pieces) +
                     " pieces; one is read (merge the blocks before saving, e.g. "
                     "ParaView's Merge Blocks filter)");

  std::string tag, body, atag, abody;
  std::size_t end = 0, aend = 0;
  if (!element(xml_, "Points", 0, xml_.size(), tag, body, end) ||
      !element(body, "DataArray", 0, body.size(), atag, abody, aend))
    throw InputError(where_ + ": no <Points> array");
  const auto p = decode(atag, abody);
  const std::string nc = attribute(atag, "NumberOfComponents");
  const unsigned int ncomp = nc.empty() ? 3 : unsigned(std::stoul(nc));
  if (ncomp < 2 || ncomp > 3)
    throw InputError(where_ + ": points of " + nc + " components");
  n_points_ = p.size() / ncomp;
  points_.assign(3 * n_points_, 0.0);
  for (std::size_t i = 0; i < n_points_; ++i)
    for (unsigned int d = 0; d < ncomp; ++d)
      points_[3 * i + d] = p[ncomp * i + d];

  std::vector<double> connectivity, offsets;
  if (named_array("Cells", "connectivity", 0, connectivity) &&
      named_array("Cells", "offsets", 0, offsets))
  {
    std::size_t start = 0;
    for (std::size_t c = 0; c < offsets.size(); ++c)
    {
      const std::size_t stop = std::size_t(offsets[c]);
      if (stop <= start || stop > connectivity.size())
        throw InputError(where_ + ": bad cell offsets");
      for (std::size_t k = start; k < stop; ++k)
        if (std::size_t(connectivity[k]) >= n_points_)
          throw InputError(where_ + ": cell " + std::to_string(c) +
                           " names a point that does not exist");
      start = stop;
    }
    connectivity_.assign(connectivity.begin(), connectivity.end());
    offsets_.assign(offsets.begin(), offsets.end());
  }
}

std::vector<std::size_t> VtuFile::cell_points(std::size_t c) const
{
  const std::size_t start = c == 0 ? 0 : offsets_[c - 1];
  return {connectivity_.begin() + std::ptrdiff_t(start),
          connectivity_.begin() + std::ptrdiff_t(offsets_[c])};
}

bool VtuFile::point_array(const std::string& name, std::vector<double>& values) const
{
  return named_array("PointData", name, n_points_, values);
}

bool VtuFile::cell_array(const std::string& name, std::vector<double>& values) const
{
  if (!named_array("CellData", name, 0, values))
    return false;
  if (values.size() != n_cells())
    throw InputError(where_ + ": cell array " + name + " has " +
                     std::to_string(values.size()) + " values for " +
                     std::to_string(n_cells()) + " cells");
  return true;
}

bool VtuFile::named_array(const std::string& block, const std::string& name,
                          std::size_t count, std::vector<double>& values) const
{
  std::string tag, body;
  std::size_t end = 0;
  if (!element(xml_, block, 0, xml_.size(), tag, body, end))
    return false;
  std::size_t from = 0;
  std::string atag, abody;
  std::size_t aend = 0;
  while (element(body, "DataArray", from, body.size(), atag, abody, aend))
  {
    if (attribute(atag, "Name") == name)
    {
      values = decode(atag, abody);
      if (count > 0 && values.size() != count)
        throw InputError(where_ + ": " + block + " array " + name + " has " +
                         std::to_string(values.size()) + " values for " +
                         std::to_string(count) + " points");
      return true;
    }
    from = aend;
  }
  return false;
}

std::vector<double> VtuFile::decode(const std::string& tag, const std::string& body) const
{
  const std::string type = attribute(tag, "type");
  const std::string format = attribute(tag, "format");
  std::vector<double> values;
  if (format == "ascii")
  {
    std::istringstream in(body);
    double x;
    while (in >> x)
      values.push_back(x);
    return values;
  }
  std::size_t size = 0;
  if (type == "Float64" || type == "Int64" || type == "UInt64")
    size = 8;
  else if (type == "Float32" || type == "Int32" || type == "UInt32")
    size = 4;
  else if (type == "UInt8" || type == "Int8")
    size = 1;
  else
    throw InputError(where_ + ": DataArray type '" + type + "' is not read");
  const std::size_t word = header64_ ? 8 : 4;
  auto read_word = [word](const unsigned char* p) -> std::uint64_t
  {
    std::uint64_t v = 0;
    std::memcpy(&v, p, word);
    return v;
  };
  const std::string truncated = where_ + ": truncated binary DataArray";

  // the bytes of the array: header words, then the (compressed) data
  std::vector<unsigned char> bytes;
  std::size_t header_end = 0; ///< where the data start in bytes
  if (format == "binary" || (format == "appended" && appended_base64_))
  {
    std::string text;
    if (format == "binary") // ParaView adds <InformationKey> elements after the data
      text = without_spaces(body.substr(0, body.find('<')));
    else
    {
      const std::size_t offset = std::stoul(attribute(tag, "offset"));
      if (offset > appended_.size())
        throw InputError(truncated);
      const auto stop = appended_.find_first_of("<", offset);
      text = without_spaces(appended_.substr(offset, stop - offset));
    }
    // VTK encodes a compressed array's header apart from its data
    const std::size_t first_chars = 4 * ((word + 2) / 3);
    if (compressed_)
    {
      const auto first = base64_decode(text.substr(0, first_chars));
      if (first.size() < word)
        throw InputError(truncated);
      const std::size_t header_bytes = word * (3 + read_word(first.data()));
      const std::size_t header_chars = 4 * ((header_bytes + 2) / 3);
      if (text.size() < header_chars)
        throw InputError(truncated);
      bytes = base64_decode(text.substr(0, header_chars));
      bytes.resize(header_bytes);
      header_end = header_bytes;
      const auto data = base64_decode(text.substr(header_chars));
      bytes.insert(bytes.end(), data.begin(), data.end());
    }
    else
    {
      // one stream, or the header encoded apart: a padded block, which the
      // decoder closes at its '='
      bytes = base64_decode(text);
      header_end = word;
      if (bytes.size() < word)
        throw InputError(truncated);
    }
  }
  else if (format == "appended")
  {
    const std::size_t offset = std::stoul(attribute(tag, "offset"));
    if (offset + word > appended_.size())
      throw InputError(truncated);
    const auto* p = reinterpret_cast<const unsigned char*>(appended_.data()) + offset;
    const std::size_t available = appended_.size() - offset;
    std::size_t need = word;
    if (compressed_)
    {
      const std::uint64_t n_blocks = read_word(p);
      header_end = word * (3 + n_blocks);
      if (header_end > available)
        throw InputError(truncated);
      need = header_end;
      for (std::uint64_t b = 0; b < n_blocks; ++b)
        need += read_word(p + (3 + b) * word);
    }
    else
    {
      header_end = word;
      need = word + read_word(p);
    }
    if (need > available)
      throw InputError(truncated);
    bytes.assign(p, p + need);
  }
  else
    throw InputError(where_ + ": DataArray format '" + format + "' is not read");

  std::vector<unsigned char> raw;
  if (compressed_)
  {
    if (bytes.size() < 3 * word)
      throw InputError(truncated);
    const std::uint64_t n_blocks = read_word(bytes.data());
    const std::uint64_t block = read_word(bytes.data() + word);
    const std::uint64_t last = read_word(bytes.data() + 2 * word);
    std::size_t pos = header_end;
    for (std::uint64_t b = 0; b < n_blocks; ++b)
    {
      const std::uint64_t csize = read_word(bytes.data() + (3 + b) * word);
      const std::uint64_t usize = (b + 1 == n_blocks && last != 0) ? last : block;
      if (pos + csize > bytes.size())
        throw InputError(where_ + ": truncated compressed DataArray");
      std::vector<unsigned char> out(usize);
      uLongf length = usize;
      if (uncompress(out.data(), &length, bytes.data() + pos, csize) != Z_OK ||
          length != usize)
        throw InputError(where_ + ": a compressed DataArray block does not inflate");
      raw.insert(raw.end(), out.begin(), out.end());
      pos += csize;
    }
  }
  else
  {
    const std::uint64_t n = read_word(bytes.data());
    if (bytes.size() < header_end + n)
      throw InputError(truncated);
    raw.assign(bytes.begin() + std::ptrdiff_t(header_end),
               bytes.begin() + std::ptrdiff_t(header_end + n));
  }
  const std::size_t count = raw.size() / size;
  values.resize(count);
  for (std::size_t i = 0; i < count; ++i)
  {
    const unsigned char* q = raw.data() + i * size;
    auto as = [q](auto v)
    {
      std::memcpy(&v, q, sizeof v);
      return double(v);
    };
    if (type == "Float64")
      values[i] = as(double());
    else if (type == "Float32")
      values[i] = as(float());
    else if (type == "Int64")
      values[i] = as(std::int64_t());
    else if (type == "UInt64")
      values[i] = as(std::uint64_t());
    else if (type == "Int32")
      values[i] = as(std::int32_t());
    else if (type == "UInt32")
      values[i] = as(std::uint32_t());
    else if (type == "Int8")
      values[i] = as(std::int8_t());
    else
      values[i] = as(std::uint8_t());
  }
  return values;
}
} // namespace cosserat
