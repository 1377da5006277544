#include "problems/void_ratio_field.h"

#include "common/input_error.h"

#include <deal.II/base/patterns.h>

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace cosserat::problems
{
using dealii::ParameterHandler;
using dealii::Point;
namespace Patterns = dealii::Patterns;

namespace
{
const std::string section = "Void ratio field";

std::string trim(const std::string& s)
{
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos)
    return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& s, char sep)
{
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep))
    out.push_back(trim(item));
  return out;
}

bool parse_number(const std::string& text, double& x)
{
  const std::string t = trim(text);
  if (t.empty())
    return false;
  char* end = nullptr;
  x = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(x);
}

// --- CSV ---------------------------------------------------------------------

std::vector<VoidRatioSample> read_csv(const std::string& path)
{
  std::ifstream in(path);
  std::string line;
  unsigned int number = 0;
  int ix = -1, iy = -1, ie = -1;
  std::vector<VoidRatioSample> samples;
  const std::string where = "file '" + path + "'";
  while (std::getline(in, line))
  {
    ++number;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#')
      continue;
    const auto fields = split(t, ',');
    if (ix < 0)
    {
      for (std::size_t k = 0; k < fields.size(); ++k)
      {
        if (fields[k] == "x")
          ix = int(k);
        else if (fields[k] == "y")
          iy = int(k);
        else if (fields[k] == "e" || fields[k] == "void_ratio")
          ie = int(k);
      }
      if (ix < 0 || iy < 0 || ie < 0)
        throw InputError(where + ", line " + std::to_string(number) +
                         ": the header must name the columns x, y and e (or void_ratio), "
                         "separated by commas; found '" +
                         t.substr(0, 80) + "'");
      continue;
    }
    const std::size_t needed = std::max({ix, iy, ie}) + 1;
    VoidRatioSample s;
    double x = 0, y = 0;
    if (fields.size() < needed || !parse_number(fields[ix], x) ||
        !parse_number(fields[iy], y) || !parse_number(fields[ie], s.value))
      throw InputError(where + ", line " + std::to_string(number) +
                       ": expected finite numbers in columns x, y and e, found '" +
                       t.substr(0, 80) + "'");
    s.location = Point<2>(x, y);
    s.origin = where + ", line " + std::to_string(number);
    samples.push_back(s);
  }
  if (ix < 0)
    throw InputError(where + ": empty (expected a header x,y,e and one line per point)");
  if (samples.empty())
    throw InputError(where + ": a header but no data lines");
  return samples;
}

// --- VTU ---------------------------------------------------------------------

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
  static int table[256];
  static bool ready = false;
  if (!ready)
  {
    std::fill(table, table + 256, -1);
    const char* chars =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i)
      table[static_cast<unsigned char>(chars[i])] = i;
    ready = true;
  }
  std::vector<unsigned char> out;
  unsigned int buffer = 0;
  int bits = 0;
  for (const char c : text)
  {
    const int v = table[static_cast<unsigned char>(c)];
    if (v < 0)
      continue; // padding and white space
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

/// Values of one DataArray (ascii, or inline binary, zlib-compressed or not).
std::vector<double> decode_array(const std::string& tag, const std::string& body,
                                 bool compressed, bool header64, const std::string& where)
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
  if (format != "binary")
    throw InputError(where + ": DataArray format '" + format +
                     "' is not read (ascii or inline binary)");
  std::size_t size = 0;
  if (type == "Float64" || type == "Int64" || type == "UInt64")
    size = 8;
  else if (type == "Float32" || type == "Int32" || type == "UInt32")
    size = 4;
  else if (type == "UInt8" || type == "Int8")
    size = 1;
  else
    throw InputError(where + ": DataArray type '" + type + "' is not read");
  const std::size_t word = header64 ? 8 : 4;
  auto read_word = [word](const unsigned char* p) -> std::uint64_t
  {
    std::uint64_t v = 0;
    std::memcpy(&v, p, word);
    return v;
  };
  std::string text;
  for (const char c : body)
    if (!std::isspace(static_cast<unsigned char>(c)))
      text.push_back(c);
  std::vector<unsigned char> raw;
  if (compressed)
  {
    // the header (n_blocks, block size, last size, compressed sizes) is
    // encoded on its own, then the compressed blocks
    const auto first = base64_decode(text.substr(0, 4 * ((word + 2) / 3) + 8));
    if (first.size() < word)
      throw InputError(where + ": truncated binary DataArray");
    const std::uint64_t n_blocks = read_word(first.data());
    const std::size_t header_bytes = word * (3 + n_blocks);
    const std::size_t header_chars = 4 * ((header_bytes + 2) / 3);
    if (text.size() < header_chars)
      throw InputError(where + ": truncated binary DataArray");
    const auto header = base64_decode(text.substr(0, header_chars));
    const auto data = base64_decode(text.substr(header_chars));
    if (header.size() < header_bytes)
      throw InputError(where + ": truncated binary DataArray");
    const std::uint64_t block = read_word(header.data() + word);
    const std::uint64_t last = read_word(header.data() + 2 * word);
    std::size_t pos = 0;
    for (std::uint64_t b = 0; b < n_blocks; ++b)
    {
      const std::uint64_t csize = read_word(header.data() + (3 + b) * word);
      const std::uint64_t usize = (b + 1 == n_blocks && last != 0) ? last : block;
      if (pos + csize > data.size())
        throw InputError(where + ": truncated compressed DataArray");
      std::vector<unsigned char> out(usize);
      uLongf length = usize;
      if (uncompress(out.data(), &length, data.data() + pos, csize) != Z_OK ||
          length != usize)
        throw InputError(where + ": a compressed DataArray block does not inflate");
      raw.insert(raw.end(), out.begin(), out.end());
      pos += csize;
    }
  }
  else
  {
    const auto all = base64_decode(text);
    if (all.size() < word)
      throw InputError(where + ": truncated binary DataArray");
    const std::uint64_t n = read_word(all.data());
    if (all.size() < word + n)
      throw InputError(where + ": truncated binary DataArray");
    raw.assign(all.begin() + word, all.begin() + word + n);
  }
  const std::size_t count = raw.size() / size;
  values.resize(count);
  for (std::size_t i = 0; i < count; ++i)
  {
    const unsigned char* p = raw.data() + i * size;
    if (type == "Float64")
    {
      double v;
      std::memcpy(&v, p, 8);
      values[i] = v;
    }
    else if (type == "Float32")
    {
      float v;
      std::memcpy(&v, p, 4);
      values[i] = v;
    }
    else if (type == "Int64")
    {
      std::int64_t v;
      std::memcpy(&v, p, 8);
      values[i] = double(v);
    }
    else if (type == "UInt64")
    {
      std::uint64_t v;
      std::memcpy(&v, p, 8);
      values[i] = double(v);
    }
    else if (type == "Int32")
    {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      values[i] = v;
    }
    else if (type == "UInt32")
    {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      values[i] = v;
    }
    else if (type == "Int8")
      values[i] = double(static_cast<std::int8_t>(*p));
    else
      values[i] = *p;
  }
  return values;
}

/// The first DataArray inside <@p block> ... </@p block> whose Name is
/// @p name (any name if empty): its start tag and body.
bool find_array(const std::string& xml, const std::string& block, const std::string& name,
                std::string& tag, std::string& body)
{
  std::size_t from = 0;
  std::size_t end_block = xml.size();
  if (!block.empty())
  {
    from = xml.find("<" + block);
    if (from == std::string::npos)
      return false;
    end_block = xml.find("</" + block + ">", from);
    if (end_block == std::string::npos)
      end_block = xml.size();
  }
  while (true)
  {
    const auto a = xml.find("<DataArray", from);
    if (a == std::string::npos || a > end_block)
      return false;
    const auto b = xml.find('>', a);
    const auto c = xml.find("</DataArray>", b);
    if (b == std::string::npos || c == std::string::npos)
      return false;
    tag = xml.substr(a, b - a + 1);
    if (name.empty() || attribute(tag, "Name") == name)
    {
      body = xml.substr(b + 1, c - b - 1);
      return true;
    }
    from = c;
  }
}

std::vector<VoidRatioSample> read_vtu(const std::string& path)
{
  const std::string where = "file '" + path + "'";
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string xml = buffer.str();
  const auto root = xml.find("<VTKFile");
  if (root == std::string::npos || xml.find("UnstructuredGrid") == std::string::npos)
    throw InputError(where + ": not a VTU (XML UnstructuredGrid) file");
  const std::string root_tag = xml.substr(root, xml.find('>', root) - root + 1);
  if (xml.find("<AppendedData") != std::string::npos)
    throw InputError(where + ": appended binary data is not read; write the VTU with "
                             "inline (ascii or binary) DataArrays");
  const bool compressed = !attribute(root_tag, "compressor").empty();
  const bool header64 = attribute(root_tag, "header_type") == "UInt64";
  if (attribute(root_tag, "byte_order") == "BigEndian")
    throw InputError(where + ": big-endian data is not read");

  std::string tag, body;
  if (!find_array(xml, "Points", "", tag, body))
    throw InputError(where + ": no <Points> array");
  const auto points = decode_array(tag, body, compressed, header64, where);
  const unsigned int ncomp =
      attribute(tag, "NumberOfComponents").empty()
          ? 3
          : unsigned(std::stoul(attribute(tag, "NumberOfComponents")));
  const std::size_t n_points = points.size() / ncomp;

  // cells: centres and point lists
  std::vector<Point<2>> centres;
  std::vector<std::vector<std::size_t>> cell_points;
  {
    std::string ctag, cbody, otag, obody;
    if (find_array(xml, "Cells", "connectivity", ctag, cbody) &&
        find_array(xml, "Cells", "offsets", otag, obody))
    {
      const auto connectivity = decode_array(ctag, cbody, compressed, header64, where);
      const auto offsets = decode_array(otag, obody, compressed, header64, where);
      std::size_t start = 0;
      for (std::size_t c = 0; c < offsets.size(); ++c)
      {
        const std::size_t stop = std::size_t(offsets[c]);
        if (stop <= start || stop > connectivity.size())
          throw InputError(where + ": bad cell offsets");
        Point<2> centre;
        std::vector<std::size_t> ids;
        for (std::size_t k = start; k < stop; ++k)
        {
          const std::size_t v = std::size_t(connectivity[k]);
          if (v >= n_points)
            throw InputError(where + ": cell " + std::to_string(c) +
                             " names a point that does not exist");
          centre += Point<2>(points[ncomp * v], points[ncomp * v + 1]);
          ids.push_back(v);
        }
        centres.push_back(centre / double(stop - start));
        cell_points.push_back(ids);
        start = stop;
      }
    }
  }

  std::vector<VoidRatioSample> samples;
  if (find_array(xml, "PointData", "void_ratio", tag, body))
  {
    const auto e = decode_array(tag, body, compressed, header64, where);
    if (e.size() != n_points)
      throw InputError(where + ": point field void_ratio has " +
                       std::to_string(e.size()) + " values for " +
                       std::to_string(n_points) + " points");
    // a point field constant on every cell is a cell field written per point
    // (deal.II's DataOut writes cell data so): one sample per cell centre
    bool per_cell = !cell_points.empty();
    for (const auto& ids : cell_points)
      for (const std::size_t v : ids)
        per_cell = per_cell && std::abs(e[v] - e[ids.front()]) <=
                                   1e-12 * std::max(1.0, std::abs(e[ids.front()]));
    if (per_cell)
      for (std::size_t c = 0; c < centres.size(); ++c)
        samples.push_back({centres[c], e[cell_points[c].front()],
                           where + ", cell " + std::to_string(c)});
    else
      for (std::size_t i = 0; i < n_points; ++i)
        samples.push_back({Point<2>(points[ncomp * i], points[ncomp * i + 1]), e[i],
                           where + ", point " + std::to_string(i)});
  }
  else if (find_array(xml, "CellData", "void_ratio", tag, body))
  {
    const auto e = decode_array(tag, body, compressed, header64, where);
    if (centres.empty())
      throw InputError(where + ": a cell field but no cell connectivity and offsets");
    if (e.size() != centres.size())
      throw InputError(where + ": cell field void_ratio has " + std::to_string(e.size()) +
                       " values for " + std::to_string(centres.size()) + " cells");
    for (std::size_t c = 0; c < centres.size(); ++c)
      samples.push_back({centres[c], e[c], where + ", cell " + std::to_string(c)});
  }
  else
    throw InputError(where + ": no point or cell field named void_ratio");
  for (const auto& s : samples)
    if (!std::isfinite(s.value))
      throw InputError(s.origin + ": the void ratio is not a finite number");
  if (samples.empty())
    throw InputError(where + ": no values");
  return samples;
}

std::vector<double> distinct(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  const double span = v.empty() ? 0 : v.back() - v.front();
  for (const double x : v)
    if (out.empty() || x - out.back() > 1e-9 * (1.0 + span))
      out.push_back(x);
  return out;
}

std::size_t index_of(const std::vector<double>& axis, double x)
{
  const auto it =
      std::lower_bound(axis.begin(), axis.end(), x - 1e-9 * (1.0 + std::abs(x)));
  return std::size_t(it - axis.begin());
}
} // namespace

void VoidRatioField::declare_parameters(ParameterHandler& prm)
{
  prm.enter_subsection(section);
  prm.declare_entry(
      "Type", "material", Patterns::Selection("material|constant|regions|file"),
      "Initial void ratio e0: 'material' takes each material section's 'Initial void "
      "ratio'; 'constant' the Value below everywhere; 'regions' the Value below with "
      "the Regions on top; 'file' a CSV (x,y,e) or VTU (void_ratio) file.");
  prm.declare_entry("Value", "0.6", Patterns::Double(),
                    "Void ratio e0 [-], > 0: everywhere ('constant') or outside the "
                    "regions ('regions').");
  prm.declare_entry(
      "Regions", "", Patterns::Anything(),
      "Regions with their own e0, separated by ';', later ones on top of earlier "
      "ones: 'rectangle x0 y0 x1 y1 e' (corners [mm]) or 'layer x1 y1 x2 y2 t e' (the "
      "points within t/2 of the straight line through (x1, y1) and (x2, y2) [mm]). "
      "Example: 'layer 0 60 39.5 80 6 0.72'.");
  prm.declare_entry("File", "", Patterns::Anything(),
                    "CSV with a header naming x, y [mm] and e (or void_ratio), one "
                    "point per line, or a .vtu with a point or cell field void_ratio. "
                    "Relative to the parameter file's folder.");
  prm.declare_entry("Scattered interpolation", "inverse distance",
                    Patterns::Selection("inverse distance|nearest"),
                    "For file data that are not a complete rectilinear grid: inverse "
                    "distance weighting (power 2) of the nearest samples, or the "
                    "nearest sample. A grid is always interpolated bilinearly.");
  prm.declare_entry("Neighbours", "8", Patterns::Integer(1, 64),
                    "Samples used by inverse distance weighting [-].");
  prm.declare_entry("Margin", "0.1", Patterns::Double(),
                    "Relative margin above the critical void ratio: e0 must lie in "
                    "(e_min, e_c (1 + Margin)) of the law at each point [-], >= 0.");
  prm.leave_subsection();
}

std::shared_ptr<const VoidRatioField> VoidRatioField::parse(ParameterHandler& prm,
                                                            const std::string& base)
{
  prm.enter_subsection(section);
  auto field = std::make_shared<VoidRatioField>();
  try
  {
    const std::string s = section + "/";
    const std::string type = prm.get("Type");
    field->type = type == "constant"  ? Kind::constant
                  : type == "regions" ? Kind::regions
                  : type == "file"    ? Kind::file
                                      : Kind::material;
    field->background = prm.get_double("Value");
    field->upper_margin = prm.get_double("Margin");
    field->inverse_distance = prm.get("Scattered interpolation") == "inverse distance";
    field->neighbours = unsigned(prm.get_integer("Neighbours"));
    require_finite(s + "Margin", field->upper_margin);
    if (field->upper_margin < 0)
      throw_bad_entry(s + "Margin", prm.get("Margin"), ">= 0");
    if (field->type == Kind::constant || field->type == Kind::regions)
    {
      require_positive(s + "Value", field->background);
      field->samples.push_back({Point<2>(), field->background, "entry '" + s + "Value'"});
    }
    if (field->type == Kind::regions)
    {
      const auto items = split(prm.get("Regions"), ';');
      unsigned int k = 0;
      for (const auto& item : items)
      {
        if (item.empty())
          continue;
        ++k;
        std::istringstream in(item);
        std::string word;
        in >> word;
        std::vector<double> numbers;
        std::string token;
        bool ok = true;
        while (in >> token)
        {
          double x;
          ok = ok && parse_number(token, x);
          numbers.push_back(x);
        }
        Region r;
        const std::string origin =
            "entry '" + s + "Regions', region " + std::to_string(k) + " '" + item + "'";
        if (word == "rectangle" && ok && numbers.size() == 5)
        {
          std::copy(numbers.begin(), numbers.begin() + 4, r.a);
          r.value = numbers[4];
          if (!(r.a[2] > r.a[0] && r.a[3] > r.a[1]))
            throw InputError(origin + ": the corners must satisfy x1 > x0 and y1 > y0");
        }
        else if (word == "layer" && ok && numbers.size() == 6)
        {
          r.layer = true;
          std::copy(numbers.begin(), numbers.begin() + 4, r.a);
          r.thickness = numbers[4];
          r.value = numbers[5];
          if (std::hypot(r.a[2] - r.a[0], r.a[3] - r.a[1]) <= 0 || !(r.thickness > 0))
            throw InputError(origin +
                             ": a layer needs two distinct points and a thickness > 0");
        }
        else
          throw InputError(origin + ": expected 'rectangle x0 y0 x1 y1 e' or 'layer x1 "
                                    "y1 x2 y2 thickness e' with finite numbers");
        if (!(r.value > 0))
          throw InputError(origin + ": the void ratio must be > 0");
        const Point<2> centre =
            r.layer ? Point<2>(0.5 * (r.a[0] + r.a[2]), 0.5 * (r.a[1] + r.a[3]))
                    : Point<2>(0.5 * (r.a[0] + r.a[2]), 0.5 * (r.a[1] + r.a[3]));
        field->samples.push_back({centre, r.value, origin});
        field->regions.push_back(r);
      }
      if (field->regions.empty())
        throw_bad_entry(
            s + "Regions", prm.get("Regions"),
            "at least one 'rectangle ...' or 'layer ...' when Type = regions");
    }
    if (field->type == Kind::file)
    {
      std::string file = trim(prm.get("File"));
      if (file.empty())
        throw_bad_entry(s + "File", "", "a CSV or VTU file name when Type = file");
      namespace fs = std::filesystem;
      if (fs::path(file).is_relative() && !base.empty())
        file = (fs::path(base) / file).string();
      field->samples = read_file(file);
      field->build_interpolation();
    }
  }
  catch (...)
  {
    prm.leave_subsection();
    throw;
  }
  prm.leave_subsection();
  return field;
}

std::vector<VoidRatioSample> VoidRatioField::read_file(const std::string& path)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError("entry '" + section + "/File': file '" + path + "' does not exist");
  if (fs::is_directory(path, ec))
    throw InputError("entry '" + section + "/File': '" + path +
                     "' is a directory, not a file");
  std::ifstream probe(path);
  if (!probe)
    throw InputError("entry '" + section + "/File': file '" + path + "' cannot be read");
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".vtu")
    return read_vtu(path);
  if (ext == ".csv" || ext == ".txt")
    return read_csv(path);
  throw InputError("entry '" + section + "/File': '" + path +
                   "' has neither the extension .csv nor .vtu");
}

std::shared_ptr<const VoidRatioField>
VoidRatioField::from_samples(std::vector<VoidRatioSample> samples, bool inverse_distance,
                             unsigned int neighbours)
{
  auto field = std::make_shared<VoidRatioField>();
  field->type = Kind::file;
  field->samples = std::move(samples);
  field->inverse_distance = inverse_distance;
  field->neighbours = neighbours;
  field->build_interpolation();
  return field;
}

void VoidRatioField::build_interpolation()
{
  std::vector<double> xs, ys;
  for (const auto& s : samples)
  {
    xs.push_back(s.location[0]);
    ys.push_back(s.location[1]);
  }
  const auto gx = distinct(xs), gy = distinct(ys);
  grid_x.clear();
  grid_y.clear();
  grid_values.clear();
  if (gx.size() >= 2 && gy.size() >= 2 && gx.size() * gy.size() == samples.size())
  {
    std::vector<double> values(samples.size(), std::numeric_limits<double>::quiet_NaN());
    bool complete = true;
    for (const auto& s : samples)
    {
      const std::size_t i = index_of(gx, s.location[0]), j = index_of(gy, s.location[1]);
      double& v = values[j * gx.size() + i];
      if (!std::isnan(v))
        complete = false;
      v = s.value;
    }
    for (const double v : values)
      complete = complete && !std::isnan(v);
    if (complete)
    {
      grid_x = gx;
      grid_y = gy;
      grid_values = values;
      return;
    }
  }
  // buckets of about two samples each
  x_min = *std::min_element(xs.begin(), xs.end());
  y_min = *std::min_element(ys.begin(), ys.end());
  const double wx = std::max(*std::max_element(xs.begin(), xs.end()) - x_min, 1e-9);
  const double wy = std::max(*std::max_element(ys.begin(), ys.end()) - y_min, 1e-9);
  bucket_size = std::max(std::sqrt(2.0 * wx * wy / samples.size()), 1e-9);
  nbx = unsigned(wx / bucket_size) + 1;
  nby = unsigned(wy / bucket_size) + 1;
  buckets.assign(std::size_t(nbx) * nby, {});
  for (unsigned int k = 0; k < samples.size(); ++k)
  {
    const unsigned int i = std::min(nbx - 1, unsigned((xs[k] - x_min) / bucket_size));
    const unsigned int j = std::min(nby - 1, unsigned((ys[k] - y_min) / bucket_size));
    buckets[std::size_t(j) * nbx + i].push_back(k);
  }
}

bool VoidRatioField::Region::contains(const Point<2>& x) const
{
  if (!layer)
    return x[0] >= a[0] && x[0] <= a[2] && x[1] >= a[1] && x[1] <= a[3];
  const double dx = a[2] - a[0], dy = a[3] - a[1];
  const double distance =
      std::abs(dy * (x[0] - a[0]) - dx * (x[1] - a[1])) / std::hypot(dx, dy);
  return distance <= 0.5 * thickness;
}

double VoidRatioField::scattered(const Point<2>& x) const
{
  const unsigned int want =
      inverse_distance ? std::min<unsigned int>(neighbours, samples.size()) : 1u;
  const int ci =
      std::clamp(int(std::floor((x[0] - x_min) / bucket_size)), 0, int(nbx) - 1);
  const int cj =
      std::clamp(int(std::floor((x[1] - y_min) / bucket_size)), 0, int(nby) - 1);
  // rings of buckets until the want-th nearest is closer than the next ring
  std::vector<std::pair<double, unsigned int>> found;
  for (int ring = 0;; ++ring)
  {
    for (int j = cj - ring; j <= cj + ring; ++j)
      for (int i = ci - ring; i <= ci + ring; ++i)
      {
        if (std::max(std::abs(i - ci), std::abs(j - cj)) != ring || i < 0 || j < 0 ||
            i >= int(nbx) || j >= int(nby))
          continue;
        for (const unsigned int k : buckets[std::size_t(j) * nbx + i])
          found.emplace_back(x.distance(samples[k].location), k);
      }
    std::sort(found.begin(), found.end());
    // every sample outside the rings searched is farther than this
    const double reach = ring * bucket_size;
    const bool all = ring > int(std::max(nbx, nby));
    if (all || (found.size() >= want && found[want - 1].first <= reach))
      break;
  }
  if (found.front().first < 1e-12 || want == 1)
    return samples[found.front().second].value;
  double sw = 0, swv = 0;
  for (unsigned int k = 0; k < want && k < found.size(); ++k)
  {
    const double w = 1.0 / (found[k].first * found[k].first);
    sw += w;
    swv += w * samples[found[k].second].value;
  }
  return swv / sw;
}

double VoidRatioField::value(const Point<2>& x) const
{
  switch (type)
  {
  case Kind::material:
    return std::numeric_limits<double>::quiet_NaN();
  case Kind::constant:
    return background;
  case Kind::regions:
  {
    double e = background;
    for (const auto& r : regions)
      if (r.contains(x))
        e = r.value;
    return e;
  }
  case Kind::file:
    break;
  }
  if (!grid_x.empty())
  {
    const double px = std::clamp(x[0], grid_x.front(), grid_x.back());
    const double py = std::clamp(x[1], grid_y.front(), grid_y.back());
    auto cell = [](const std::vector<double>& axis, double p)
    {
      std::size_t i =
          std::size_t(std::upper_bound(axis.begin(), axis.end(), p) - axis.begin());
      return std::min(std::max<std::size_t>(i, 1), axis.size() - 1) - 1;
    };
    const std::size_t i = cell(grid_x, px), j = cell(grid_y, py);
    const double tx = (px - grid_x[i]) / (grid_x[i + 1] - grid_x[i]);
    const double ty = (py - grid_y[j]) / (grid_y[j + 1] - grid_y[j]);
    const std::size_t nx = grid_x.size();
    const double v00 = grid_values[j * nx + i], v10 = grid_values[j * nx + i + 1];
    const double v01 = grid_values[(j + 1) * nx + i],
                 v11 = grid_values[(j + 1) * nx + i + 1];
    return (1 - ty) * ((1 - tx) * v00 + tx * v10) + ty * ((1 - tx) * v01 + tx * v11);
  }
  return scattered(x);
}

void VoidRatioField::check(
    const std::function<std::pair<double, double>(const Point<2>&)>& limits,
    const std::function<std::string(const Point<2>&)>& material_name) const
{
  for (const auto& s : samples)
  {
    const auto [low, high] = limits(s.location);
    const double top = high * (1.0 + upper_margin);
    if (!(s.value > low) || !(s.value < top))
    {
      std::ostringstream m;
      m << s.origin << ": the void ratio " << s.value << " at (x, y) = (" << s.location[0]
        << ", " << s.location[1] << ") mm lies outside the range (" << low << ", " << top
        << ") allowed by '" << material_name(s.location) << "'";
      if (std::isfinite(high))
        m << " (above e_min and below e_c (1 + Margin), Margin = " << upper_margin << ")";
      else
        m << " (a void ratio must be > 0)";
      throw InputError(m.str());
    }
  }
}
} // namespace cosserat::problems
