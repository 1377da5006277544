#pragma once
/**
 * @file
 * CSV and PNG output of element tests.
 */

#include "point/strain_path_driver.h"

#include <string>
#include <vector>

namespace cosserat::point
{
/// Header line of the element-test CSV; the law's internal variables
/// (@p internal_names, MaterialLaw::internal_variables()) come last.
std::string csv_header(const std::vector<std::string>& internal_names = {});

/// Write all rows as CSV (strains as fractions, stresses in kPa,
/// couple stresses in kPa*mm, compression negative), with one column per
/// name of @p internal_names at the end.
void write_csv(const std::vector<ResponseRow>& rows, const std::string& path,
               const std::vector<std::string>& internal_names = {});

/**
 * Write a gnuplot script next to @p png_path and run it, giving the stress
 * ratio sigma_1/sigma_3 and the volumetric strain against the axial strain
 * (like the seed's Figs. 3.3/3.4). Returns false (and leaves the script)
 * when gnuplot is not available.
 */
bool plot_stress_ratio_and_volume(const std::string& csv_path,
                                  const std::string& png_path, const std::string& title,
                                  bool shear_test);
} // namespace cosserat::point
