#pragma once
/**
 * @file
 * A VTK XML unstructured-grid (.vtu) writer for point clouds and line
 * networks, in the binary format deal.II writes: every DataArray is
 * zlib-compressed in one block and base64-encoded after a base64 header
 * (UInt64: blocks, block size, last block size, compressed size), with
 * compressor="vtkZLibDataCompressor". ParaView and VTK read it; the files are
 * about a quarter of the ASCII ones and write several times faster. The
 * bytes are those of this machine (byte_order="LittleEndian": x86-64).
 * Header-only (zlib), so that the DEM engine needs no library for it.
 */

#include <zlib.h>

#include <cstdint>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cosserat
{
namespace vtu
{
/// Standard base64 of @p n bytes.
inline std::string base64(const unsigned char* p, std::size_t n)
{
  static const char* t =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  s.reserve(4 * ((n + 2) / 3));
  std::size_t i = 0;
  for (; i + 2 < n; i += 3)
  {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    s += t[v >> 18], s += t[(v >> 12) & 63], s += t[(v >> 6) & 63], s += t[v & 63];
  }
  if (i + 1 == n)
  {
    const unsigned v = p[i] << 16;
    s += t[v >> 18], s += t[(v >> 12) & 63], s += "==";
  }
  else if (i + 2 == n)
  {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8);
    s += t[v >> 18], s += t[(v >> 12) & 63], s += t[(v >> 6) & 63], s += '=';
  }
  return s;
}

/// The body of a binary DataArray: base64 header and base64 zlib data.
inline std::string compressed_array(const void* data, std::size_t bytes)
{
  std::uint64_t header[4] = {bytes ? 1u : 0u, bytes, bytes, 0};
  std::vector<unsigned char> z;
  if (bytes)
  {
    uLongf size = compressBound(static_cast<uLong>(bytes));
    z.resize(size);
    if (compress2(z.data(), &size, static_cast<const Bytef*>(data),
                  static_cast<uLong>(bytes), Z_BEST_SPEED) != Z_OK)
      throw std::runtime_error("zlib could not compress a VTU array");
    z.resize(size);
    header[3] = size;
  }
  return base64(reinterpret_cast<const unsigned char*>(header), sizeof header) +
         base64(z.data(), z.size());
}

template <typename T>
const char* type_name()
{
  if constexpr (std::is_same_v<T, double>)
    return "Float64";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "Int64";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "Int32";
  else
  {
    static_assert(std::is_same_v<T, std::uint8_t>);
    return "UInt8";
  }
}
} // namespace vtu

/**
 * Collects the points, cells and named arrays of one piece, then writes
 * them: points(3 doubles each), cells(connectivity, offsets, VTK types),
 * point and cell arrays of 1, 3 or 9 components.
 */
class VtuWriter
{
public:
  /// Points: x, y, z of each.
  void points(std::vector<double> xyz) { point_xyz = std::move(xyz); }
  /// Cells: the point indices of all cells, the end offset of each, their
  /// VTK cell types (1 vertex, 3 line).
  void cells(const std::vector<std::int64_t>& connectivity,
             const std::vector<std::int64_t>& offsets,
             const std::vector<std::uint8_t>& types)
  {
    n_cells = offsets.size();
    cell_arrays_xml = array("connectivity", connectivity, 1) +
                      array("offsets", offsets, 1) + array("types", types, 1);
  }
  template <typename T>
  void point_data(const std::string& name, const std::vector<T>& v, int components = 1)
  {
    point_data_xml += array(name, v, components);
  }
  template <typename T>
  void cell_data(const std::string& name, const std::vector<T>& v, int components = 1)
  {
    cell_data_xml += array(name, v, components);
  }
  void write(std::ostream& out) const
  {
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
           "byte_order=\"LittleEndian\" header_type=\"UInt64\" "
           "compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n<Piece "
           "NumberOfPoints=\""
        << point_xyz.size() / 3 << "\" NumberOfCells=\"" << n_cells << "\">\n<Points>\n"
        << array("points", point_xyz, 3) << "</Points>\n<Cells>\n"
        << cell_arrays_xml << "</Cells>\n<PointData>\n"
        << point_data_xml << "</PointData>\n<CellData>\n"
        << cell_data_xml << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  }

private:
  template <typename T>
  static std::string array(const std::string& name, const std::vector<T>& v,
                           int components)
  {
    return "<DataArray type=\"" + std::string(vtu::type_name<T>()) + "\" Name=\"" + name +
           "\" NumberOfComponents=\"" + std::to_string(components) +
           "\" format=\"binary\">\n" +
           vtu::compressed_array(v.data(), v.size() * sizeof(T)) + "\n</DataArray>\n";
  }

  std::vector<double> point_xyz;
  std::size_t n_cells = 0;
  std::string cell_arrays_xml, point_data_xml, cell_data_xml;
};
} // namespace cosserat
