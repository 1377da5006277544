#pragma once
/**
 * @file
 * The cosserat-dem command line:
 *
 *   cosserat-dem FILE.prm [--set "Subsection/Entry=value"]... [--overwrite]
 *                [--restart DIR] [--force] [--quiet]
 *                                         run the test the file describes
 *   cosserat-dem calibrate RESULT.csv [OUTPUT_DIR]
 *                                         DEM -> continuum link on a biaxial CSV
 *   cosserat-dem --parameters             all entries with defaults and help
 *   cosserat-dem --version                version and commit of the build
 *
 * Exit codes: 0 done, 1 internal error, 2 bad input (parameters, particle
 * file, a job too big for the memory, an output directory that may not be
 * used, a restart without a checkpoint), 3 stopped (a non-finite value or an
 * energy jump), 130 / 143 interrupted by SIGINT / SIGTERM (after writing the
 * rows so far and a checkpoint). See docs/dem.md.
 */

#include <string>
#include <vector>

namespace cosserat::dem
{
/// What the command line asks of a run of a parameter file.
struct RunOptions
{
  std::string file;                      ///< the parameter file
  std::vector<std::string> overrides;    ///< "Subsection/Entry=value"
  bool overwrite = false;                ///< --overwrite: replace an earlier run
  bool force = false;                    ///< --force: run even above the available memory
  bool quiet = false;                    ///< --quiet: progress lines and the summary only
  std::string restart;                   ///< --restart DIR: continue the run in DIR
  std::vector<std::string> command_line; ///< for run_info.txt
};

/// Run the command line; messages go to stdout/stderr.
int cosserat_dem_main(int argc, char** argv);

/// Run the parameter file @p file with the overrides "Subsection/Entry=value"
/// (throws on errors).
void run_parameter_file(const std::string& file,
                        const std::vector<std::string>& overrides = {});

/// Run as @p options ask (throws on errors; an interruption throws
/// Interrupted, caught by cosserat_dem_main).
void run_parameter_file(const RunOptions& options);
} // namespace cosserat::dem
