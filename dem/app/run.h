#pragma once
/**
 * @file
 * The cosserat-dem command line:
 *
 *   cosserat-dem FILE.prm                 run the test the file describes
 *   cosserat-dem calibrate RESULT.csv [OUTPUT_DIR]
 *                                         DEM -> continuum link on a biaxial CSV
 *   cosserat-dem --print-parameters       all entries with defaults and help
 *
 * Exit codes: 0 success, 1 usage or I/O error, 2 bad input, 3 unstable run.
 */

#include <string>

namespace cosserat::dem
{
/// Run the command line; messages go to stdout/stderr.
int cosserat_dem_main(int argc, char** argv);

/// Run the parameter file @p file (throws on errors).
void run_parameter_file(const std::string& file);
} // namespace cosserat::dem
