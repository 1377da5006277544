#pragma once
/**
 * @file
 * What the rectangular problems share: the boundary ids of a colorized
 * GridGenerator::subdivided_hyper_rectangle, the check that a length is a
 * whole number of cells, and a coarse mesh with few p4est trees.
 */

#include "common/input_error.h"

#include <deal.II/base/types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace cosserat::problems
{
/// Boundary ids of a colorized subdivided_hyper_rectangle.
enum RectangleBoundary : dealii::types::boundary_id
{
  left = 0,
  right = 1,
  bottom = 2,
  top = 3
};

/// Throw InputError for @p entry unless @p x is a whole multiple (at least
/// @p minimum_cells) of the mesh size @p h; the texts are the entries as read.
inline void require_multiple_of_mesh_size(const std::string& entry,
                                          const std::string& x_text, double x, double h,
                                          const std::string& h_text,
                                          unsigned int minimum_cells = 1)
{
  const double n = x / h;
  if (std::abs(n - std::round(n)) > 1e-8 * std::max(1.0, n) ||
      std::round(n) < double(minimum_cells))
    throw_bad_entry(entry, x_text,
                    "a multiple of the mesh size '" +
                        entry.substr(0, entry.rfind('/') + 1) + "Mesh size' = " + h_text);
}

/// Cells per direction of the coarse mesh of a width x height rectangle of
/// square cells h, and the number of global refinements: halving while
/// both counts are even keeps the number of p4est trees small.
inline std::array<unsigned int, 3> coarse_layout(double width, double height, double h)
{
  unsigned int nx = static_cast<unsigned int>(std::lround(width / h));
  unsigned int ny = static_cast<unsigned int>(std::lround(height / h));
  unsigned int refinements = 0;
  while (refinements < 4 && nx % 2 == 0 && ny % 2 == 0)
  {
    nx /= 2;
    ny /= 2;
    ++refinements;
  }
  return {{nx, ny, refinements}};
}
} // namespace cosserat::problems
