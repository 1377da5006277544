#pragma once
/**
 * @file
 * `cosserat-dem calibrate RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial]
 * [--overwrite]`: the DEM -> continuum link (calibration_link.h) on the
 * curve of a finished biaxial run.
 */

#include <string>

namespace cosserat::dem
{
/// The calibrate command of argv[1] = "calibrate"; returns the exit status
/// (0 done, 2 bad input or no admissible calibration). @p usage is printed
/// with a wrong command line.
int run_calibrate_command(int argc, char** argv, const std::string& usage);
} // namespace cosserat::dem
