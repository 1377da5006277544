#pragma once
/**
 * @file
 * A reader of VTK XML unstructured grids (.vtu) as deal.II's DataOut and
 * ParaView write them: the points, the cells (connectivity and offsets) and
 * named point and cell arrays of the first piece, with ascii, inline binary
 * (base64) or appended (raw or base64) data, zlib-compressed or not, with
 * 32- or 64-bit headers, little-endian. Other compressors (LZ4, LZMA),
 * big-endian files and several pieces are refused with a message that says
 * how to save the file instead.
 *
 * Hand-written rather than VTK's vtkXMLUnstructuredGridReader: the programs
 * need a few arrays of one piece, and VTK would make every build and
 * installation of the finite-element program depend on VTK's libraries
 * (tests/unit/test_data_readers.cc reads files written by deal.II, and by
 * ParaView when pvpython is installed).
 */

#include <string>
#include <vector>

namespace cosserat
{
class VtuFile
{
public:
  /// Read the structure of @p path; throws InputError naming the file.
  explicit VtuFile(const std::string& path);

  std::size_t n_points() const { return n_points_; }
  std::size_t n_cells() const { return offsets_.size(); }
  /// x, y, z of point @p i.
  double coordinate(std::size_t i, unsigned int d) const { return points_[3 * i + d]; }
  /// The points of cell @p c.
  std::vector<std::size_t> cell_points(std::size_t c) const;

  /// The values of the point (or cell) array @p name, component after
  /// component; false if there is none of that name. Throws InputError if
  /// it cannot be decoded or has the wrong length.
  bool point_array(const std::string& name, std::vector<double>& values) const;
  bool cell_array(const std::string& name, std::vector<double>& values) const;

  /// "file 'PATH'".
  const std::string& where() const { return where_; }

private:
  bool named_array(const std::string& block, const std::string& name, std::size_t count,
                   std::vector<double>& values) const;
  std::vector<double> decode(const std::string& tag, const std::string& body) const;

  std::string where_;
  std::string xml_;      ///< the text up to the appended data
  std::string appended_; ///< the bytes after '_' of <AppendedData>
  bool appended_base64_ = false;
  bool compressed_ = false, header64_ = false;
  std::size_t n_points_ = 0;
  std::vector<double> points_; ///< 3 per point
  std::vector<std::size_t> connectivity_, offsets_;
};
} // namespace cosserat
