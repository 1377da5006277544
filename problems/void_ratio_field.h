#pragma once
/**
 * @file
 * The initial void-ratio field e0(x) of a problem (seed section 6.3,
 * Figs. 6.9-6.12): the material sections' constants, one constant, geometric
 * regions (rectangles and inclined layers, each with its own e0), or a file
 * (a CSV table x,y,e or a VTU file with a point or cell field void_ratio).
 * Subsection "Void ratio field" of the cosserat parameter file.
 *
 * Interpolation of file data:
 *  - a CSV whose points form a complete rectilinear grid (every combination
 *    of its distinct x and y values present once): bilinear, and outside the
 *    grid the value at the nearest grid point (the coordinates are clamped);
 *  - otherwise (scattered CSV points, VTU points or VTU cell centres):
 *    `nearest` sample, or `inverse distance` weighting (power 2) over the
 *    `Neighbours` nearest samples; a sample closer than 1e-12 mm is taken as is.
 *    A VTU point field that is constant on every cell (how deal.II's DataOut
 *    writes cell data) is taken as one sample per cell centre.
 *
 * The void ratio then evolves by eq. 4.32 in every law.
 */

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cosserat::problems
{
/// One value of the field as read, with the place it came from (for messages).
struct VoidRatioSample
{
  dealii::Point<2> location;
  double value;
  std::string origin; ///< e.g. "file 'map.csv', line 12"
};

class VoidRatioField
{
public:
  enum class Kind
  {
    material, ///< each material section's 'Initial void ratio'
    constant,
    regions,
    file
  };

  static void declare_parameters(dealii::ParameterHandler& prm);
  /// Reads subsection "Void ratio field"; a relative file name is taken
  /// relative to @p base_directory (the parameter file's folder). Throws
  /// InputError naming the entry, the file and the line.
  static std::shared_ptr<const VoidRatioField> parse(dealii::ParameterHandler& prm,
                                                     const std::string& base_directory);

  /// A field from samples (for tests and tools): a complete rectilinear grid
  /// is interpolated bilinearly, anything else as scattered data.
  static std::shared_ptr<const VoidRatioField>
  from_samples(std::vector<VoidRatioSample> samples, bool inverse_distance = true,
               unsigned int neighbours = 8);
  /// Reads a CSV (x,y,e) or VTU (void_ratio) file; throws InputError.
  static std::vector<VoidRatioSample> read_file(const std::string& path);

  Kind kind() const { return type; }
  /// Whether a field replaces the material sections' constants.
  bool overrides_materials() const { return type != Kind::material; }
  double value(const dealii::Point<2>& x) const;
  /// The values that define the field, each with its origin: checking them
  /// checks the field, since every interpolant here is a convex combination.
  const std::vector<VoidRatioSample>& defining_values() const { return samples; }
  /// Upper margin: e0 may reach e_c (1 + margin).
  double margin() const { return upper_margin; }
  /// Whether the file data form a rectilinear grid (bilinear interpolation).
  bool is_grid() const { return !grid_x.empty(); }

  /// Refuse defining values outside (limits(x).first, limits(x).second *
  /// (1 + margin)), naming the value, the point and its origin.
  void
  check(const std::function<std::pair<double, double>(const dealii::Point<2>&)>& limits,
        const std::function<std::string(const dealii::Point<2>&)>& material_name) const;

private:
  struct Region
  {
    bool layer = false;
    double a[4] = {0, 0, 0, 0}; ///< rectangle x0 y0 x1 y1, or layer points x1 y1 x2 y2
    double thickness = 0;
    double value = 0;
    bool contains(const dealii::Point<2>& x) const;
  };
  void build_interpolation();
  double scattered(const dealii::Point<2>& x) const;

  Kind type = Kind::material;
  double background = 0.6;
  double upper_margin = 0.1;
  std::vector<Region> regions;
  std::vector<VoidRatioSample> samples;
  bool inverse_distance = true;
  unsigned int neighbours = 8;
  // rectilinear grid
  std::vector<double> grid_x, grid_y, grid_values; ///< values[iy * nx + ix]
  // buckets of the scattered samples
  double bucket_size = 1, x_min = 0, y_min = 0;
  unsigned int nbx = 0, nby = 0;
  std::vector<std::vector<unsigned int>> buckets;
};
} // namespace cosserat::problems
