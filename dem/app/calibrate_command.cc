#include "dem/app/calibrate_command.h"

#include "common/input_error.h"
#include "common/run_directory.h"
#include "dem/app/calibration_link.h"

#include <filesystem>
#include <iostream>
#include <vector>

namespace cosserat::dem
{
namespace fs = std::filesystem;

int run_calibrate_command(int argc, char** argv, const std::string& usage)
{
  if (argc < 3)
  {
    std::cerr << usage;
    return 2;
  }
  // RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial], in any order after RESULT.csv
  std::string csv, out_dir;
  LinkOptions options;
  bool overwrite = false;
  for (int i = 2; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--overwrite")
    {
      if (overwrite)
      {
        std::cerr << "cosserat-dem calibrate: option --overwrite is given twice\n";
        return 2;
      }
      overwrite = true;
    }
    else if (a == "--test")
    {
      const std::string t = i + 1 < argc ? argv[++i] : "";
      if (t != "biaxial" && t != "triaxial")
      {
        std::cerr << "cosserat-dem calibrate: argument --test = '" << t
                  << "' is not allowed: it must be biaxial (plane strain, the "
                     "default for the DEM biaxial tests) or triaxial (eq. 3.43)\n";
        return 2;
      }
      options.test = t == "biaxial" ? LinkTest::biaxial : LinkTest::triaxial;
    }
    else if (a.rfind("--", 0) == 0)
    {
      std::cerr << "cosserat-dem calibrate: unknown argument '" << a
                << "'; allowed: RESULT.csv [OUTPUT_DIR] [--test biaxial|triaxial] "
                   "[--overwrite]\n";
      return 2;
    }
    else if (csv.empty())
      csv = a;
    else if (out_dir.empty())
      out_dir = a;
    else
    {
      std::cerr << "cosserat-dem calibrate: unexpected argument '" << a << "'\n" << usage;
      return 2;
    }
  }
  if (csv.empty())
  {
    std::cerr << usage;
    return 2;
  }
  std::vector<CurvePoint> curve;
  try
  {
    curve = read_biaxial_curve(csv);
  }
  catch (const std::exception& e)
  {
    std::cerr << "cosserat-dem calibrate: " << e.what() << "\n";
    return 2;
  }
  const std::string dir =
      !out_dir.empty() ? out_dir : (fs::path(csv).parent_path() / "calibration").string();
  const fs::path target = dir.empty() ? "." : dir;
  const bool existed = fs::exists(target);
  // the output policy of the runs: an empty or new folder, or an earlier
  // run replaced with --overwrite
  try
  {
    prepare_output_directory(target.string(), "OUTPUT_DIR", overwrite,
                             "cosserat-dem calibrate",
                             std::vector<std::string>(argv, argv + argc));
  }
  catch (const InputError& e)
  {
    std::cerr << "cosserat-dem calibrate: " << e.what() << "\n";
    return 2;
  }
  std::vector<std::string> warnings;
  auto print_warnings = [&]()
  {
    for (const auto& w : warnings)
      std::cerr << "cosserat-dem calibrate: warning: " << w << "\n";
  };
  // A refused calibration leaves nothing behind, not even the directory.
  auto refuse = [&](const std::exception& e)
  {
    print_warnings();
    std::cerr << "cosserat-dem calibrate: " << csv << ": " << e.what() << "\n";
    std::error_code ec;
    if (!existed)
      fs::remove_all(target, ec);
    else
      fs::remove(target / run_info_file, ec);
    return 2;
  };
  try
  {
    std::cout << run_calibration_link(curve, options, target.string(), &warnings);
    print_warnings();
  }
  catch (const std::invalid_argument& e)
  {
    return refuse(e);
  }
  catch (const std::runtime_error& e)
  {
    return refuse(e);
  }
  return 0;
}
} // namespace cosserat::dem
