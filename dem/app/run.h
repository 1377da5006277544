#pragma once
/**
 * @file
 * The cosserat-dem command line:
 *
 *   cosserat-dem FILE.prm [--set "Subsection/Entry=value"]...
 *                                         run the test the file describes
 *   cosserat-dem calibrate RESULT.csv [OUTPUT_DIR]
 *                                         DEM -> continuum link on a biaxial CSV
 *   cosserat-dem --parameters             all entries with defaults and help
 *   cosserat-dem --version                version and commit of the build
 *
 * Exit codes: 0 success, 1 usage or I/O error, 2 bad input, 3 unstable run.
 */

#include <string>
#include <vector>

namespace cosserat::dem
{
/// Run the command line; messages go to stdout/stderr.
int cosserat_dem_main(int argc, char** argv);

/// Run the parameter file @p file with the overrides "Subsection/Entry=value"
/// (throws on errors).
void run_parameter_file(const std::string& file,
                        const std::vector<std::string>& overrides = {});
} // namespace cosserat::dem
