#pragma once
/**
 * @file
 * Initial-state source 'file' (problems/initial_state.h): void ratios read
 * from a CSV table (x, y, e or void_ratio; common/csv_table.h) or a VTU file
 * (a point or cell array void_ratio; common/vtu_reader.h), interpolated:
 *  - samples on a complete rectilinear grid (every combination of their
 *    distinct x and y once): bilinear, by deal.II's
 *    Functions::InterpolatedTensorProductGridData, which takes the nearest
 *    grid value outside the grid;
 *  - otherwise (scattered CSV points, VTU points or VTU cell centres): the
 *    nearest sample, or inverse distance weighting (power 2) of the
 *    `Neighbours` nearest samples; a sample closer than 1e-12 mm is taken as
 *    is. A VTU point array that is constant on every cell (how DataOut
 *    writes cell data) is taken as one sample per cell centre.
 */

#include "problems/initial_state.h"

#include <deal.II/base/function_lib.h>

#include <memory>
#include <string>
#include <vector>

namespace cosserat::problems
{
/// Void ratios from samples.
class SampledVoidRatio : public InitialStateSource
{
public:
  /// A complete rectilinear grid is interpolated bilinearly, anything else
  /// as scattered data (@p inverse_distance with @p neighbours samples, or
  /// the nearest one).
  SampledVoidRatio(std::vector<InitialValueSample> samples, bool inverse_distance = true,
                   unsigned int neighbours = 8);

  InitialValues initial_state(const dealii::Point<2>& x, unsigned int) const override
  {
    return {value(x)};
  }
  std::vector<InitialValueSample> defining_values() const override { return samples; }
  bool sets_void_ratio_everywhere() const override { return true; }

  double value(const dealii::Point<2>& x) const;
  /// Whether the samples form a rectilinear grid (bilinear interpolation).
  bool is_grid() const { return grid != nullptr; }

private:
  double scattered(const dealii::Point<2>& x) const;

  std::vector<InitialValueSample> samples;
  bool inverse_distance;
  unsigned int neighbours;
  std::unique_ptr<dealii::Functions::InterpolatedTensorProductGridData<2>> grid;
  // buckets of the scattered samples
  double bucket_size = 1, x_min = 0, y_min = 0;
  unsigned int nbx = 0, nby = 0;
  std::vector<std::vector<unsigned int>> buckets;
};

/// The samples of a CSV (x,y,e) or VTU (void_ratio) file; throws InputError
/// naming the file, the line or the cell.
std::vector<InitialValueSample> read_void_ratio_file(const std::string& path);
} // namespace cosserat::problems
