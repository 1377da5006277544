// cosserat-point: calibration and element tests of one material point.
#include "common/exit_status.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "common/parameter_file.h"
#include "common/run_directory.h"
#include "common/version.h"
#include "material/admissibility.h"
#include "material/calibration.h"
#include "point/strain_path_output.h"
#include "point/strain_path_parameters.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using namespace cosserat;

const std::string usage =
    "usage:\n"
    "  cosserat-point calibrate [--test triaxial|biaxial] --E E_over_sigma_c --phi DEG\n"
    "                           --psi DEG --nu NU [--csv]\n"
    "      C1..C4 of eq. 3.27 from a triaxial compression test (eq. 3.43, the default)\n"
    "      or a plane-strain biaxial test at constant lateral stress (sin psi =\n"
    "      eps_v_rate/|eps1_rate - eps2_rate|, nu in plane), and their admissibility\n"
    "  cosserat-point check --C1 C1 --C2 C2 --C3 C3 --C4 C4\n"
    "      what eq. 3.27 with these constants does in triaxial compression, triaxial\n"
    "      extension and plane-strain biaxial tests (stationary state, friction and\n"
    "      dilatancy angles, initial stiffness)\n"
    "  cosserat-point run FILE.prm [--set \"Subsection/Entry=value\"]... [--overwrite]\n"
    "                 [--quiet]\n"
    "      drive one material point along the path in FILE.prm; --overwrite replaces\n"
    "      an earlier run in Output/Directory, --quiet keeps progress and summary\n"
    "  cosserat-point --parameters   (or: cosserat-point parameters)\n"
    "      print all parameters of 'run' with their defaults and documentation\n"
    "  cosserat-point --version\n"
    "      print the version and the commit of the build\n" +
    exit_status_help();

double number_argument(const std::string& name, const std::string& text)
{
  try
  {
    std::size_t used = 0;
    const double x = std::stod(text, &used);
    if (used == text.size() && std::isfinite(x))
      return x;
  }
  catch (const std::exception&)
  {
  }
  throw InputError("argument " + name + " = '" + text + "' is not a finite number");
}

int calibrate_command(const std::vector<std::string>& args)
{
  material::TriaxialQuantities q;
  bool csv = false;
  std::string test = "triaxial";
  bool test_given = false;
  bool seen[4] = {false, false, false, false};
  for (std::size_t i = 0; i < args.size(); ++i)
  {
    const std::string& a = args[i];
    if (a == "--csv")
    {
      if (csv)
        throw InputError("argument --csv is given twice: give it once");
      csv = true;
      continue;
    }
    if (a == "--test")
    {
      if (test_given)
        throw InputError("argument --test is given twice: give it once");
      test_given = true;
      if (i + 1 >= args.size())
        throw InputError("argument --test needs a value: triaxial or biaxial");
      test = args[++i];
      if (test != "triaxial" && test != "biaxial")
        throw InputError("argument --test = '" + test +
                         "' is not allowed: it must be triaxial or biaxial");
      continue;
    }
    const std::vector<std::string> names = {"--E", "--phi", "--psi", "--nu"};
    const auto it = std::find(names.begin(), names.end(), a);
    if (it == names.end())
      throw InputError("unknown argument '" + a +
                       "'; allowed: --test --E --phi --psi --nu --csv");
    if (i + 1 >= args.size())
      throw InputError("argument " + a + " needs a value");
    const double x = number_argument(a, args[++i]);
    const auto k = it - names.begin();
    if (seen[k])
      throw InputError("argument " + a + " is given twice: give it once");
    seen[k] = true;
    (k == 0   ? q.stiffness_ratio
     : k == 1 ? q.friction_angle
     : k == 2 ? q.dilatancy_angle
              : q.poisson_ratio) = x;
  }
  const char* names[4] = {"--E", "--phi", "--psi", "--nu"};
  for (int k = 0; k < 4; ++k)
    if (!seen[k])
      throw InputError(std::string("argument ") + names[k] + " is missing");
  const bool biaxial = test == "biaxial";
  const material::BiaxialQuantities bq{q.stiffness_ratio, q.friction_angle,
                                       q.dilatancy_angle, q.poisson_ratio};
  std::string problem = biaxial ? material::check_biaxial_quantities(bq)
                                : material::check_triaxial_quantities(q);
  if (!problem.empty())
  {
    // name the command-line argument that holds the bad value
    const char* arg = problem.rfind("stiffness", 0) == 0   ? "--E"
                      : problem.rfind("friction", 0) == 0  ? "--phi"
                      : problem.rfind("dilatancy", 0) == 0 ? "--psi"
                                                           : "--nu";
    throw InputError(std::string("argument ") + arg + ": " + problem);
  }
  // legal but doubtful, as in a material section (material/material_parameters.cc)
  if (q.dilatancy_angle > q.friction_angle)
    std::cerr << "cosserat-point: warning: --psi " << q.dilatancy_angle
              << " exceeds the friction angle --phi " << q.friction_angle
              << " deg: legal, but no sand dilates that much\n";
  material::HypoplasticConstants c;
  double out_of_plane_ratio = 1.0;
  if (biaxial)
  {
    try
    {
      const auto s = material::calibrate_biaxial_unique(bq);
      c = s.constants;
      out_of_plane_ratio = s.out_of_plane_ratio;
    }
    catch (const std::invalid_argument& e)
    {
      throw InputError(std::string("calibrate --test biaxial: ") + e.what());
    }
  }
  else
    c = material::calibrate(q);
  // the admissibility of the constants made, as wherever constants are used
  bool warning = false;
  const std::string summary = material::admissibility_summary(
      c, warning,
      biaxial ? material::CalibrationTest::biaxial : material::CalibrationTest::triaxial,
      q.friction_angle);
  if (warning)
    std::cerr << "cosserat-point: warning: " << summary << "\n";
  if (csv)
  {
    std::cout << "C1,C2,C3,C4\n"
              << std::setprecision(10) << c.C1 << ',' << c.C2 << ',' << c.C3 << ','
              << c.C4 << '\n';
    // stdout stays machine-readable; the extra unknown goes beside it
    if (biaxial)
      std::cerr << "cosserat-point: sigma33/sigma2 at failure = " << std::setprecision(8)
                << out_of_plane_ratio << "\n";
    return 0;
  }
  const double Rf = material::failure_stress_ratio(q.friction_angle);
  if (biaxial)
    std::cout << "Calibration from a plane-strain biaxial test: E_i/|sigma_c| = "
              << q.stiffness_ratio << ", phi = " << q.friction_angle
              << " deg, psi = " << q.dilatancy_angle
              << " deg (sin psi = eps_v_rate/|eps1_rate - eps2_rate|), nu_i = "
              << q.poisson_ratio << " (in plane)\n"
              << "  R_f = sigma_1/sigma_2 at failure = " << Rf << "\n"
              << "  sigma33/sigma2 at failure (out of plane) = " << std::setprecision(6)
              << out_of_plane_ratio << "\n";
  else
    std::cout << "Calibration from E_i/|sigma_c| = " << q.stiffness_ratio
              << ", phi = " << q.friction_angle << " deg, psi = " << q.dilatancy_angle
              << " deg, nu_i = " << q.poisson_ratio << "\n"
              << "  R_f = sigma_1/sigma_3 at failure = " << Rf << "\n";
  std::cout << std::fixed << std::setprecision(4) << "  C1 = " << c.C1
            << "\n  C2 = " << c.C2 << "\n  C3 = " << c.C3 << "\n  C4 = " << c.C4 << "\n"
            << std::defaultfloat << "\n"
            << material::format_admissibility_report(material::check_admissibility(c));
  std::cout << "Summary: " << summary << "\n";
  return 0;
}

int check_command(const std::vector<std::string>& args)
{
  const std::vector<std::string> names = {"--C1", "--C2", "--C3", "--C4"};
  double v[4] = {0, 0, 0, 0};
  bool seen[4] = {false, false, false, false};
  for (std::size_t i = 0; i < args.size(); ++i)
  {
    const auto it = std::find(names.begin(), names.end(), args[i]);
    if (it == names.end())
      throw InputError("unknown argument '" + args[i] +
                       "'; allowed: --C1 --C2 --C3 --C4");
    if (i + 1 >= args.size())
      throw InputError("argument " + args[i] + " needs a value");
    const auto k = it - names.begin();
    if (seen[k])
      throw InputError("argument " + args[i] + " is given twice: give it once");
    v[k] = number_argument(args[i], args[i + 1]);
    seen[k] = true;
    ++i;
  }
  for (int k = 0; k < 4; ++k)
    if (!seen[k])
      throw InputError("argument " + names[k] + " is missing");
  if (!(v[0] < 0))
    throw InputError("argument --C1 = " + std::to_string(v[0]) +
                     " is not allowed: C1 must be negative (C1 tr T is the stiffness; "
                     "compression is negative)");
  const material::HypoplasticConstants c{v[0], v[1], v[2], v[3]};
  std::cout << material::format_admissibility_report(material::check_admissibility(c));
  bool warning = false;
  const std::string summary = material::admissibility_summary(c, warning);
  std::cout << "Summary: " << summary << "\n";
  if (warning)
    std::cerr << "cosserat-point: warning: " << summary << "\n";
  return 0;
}

void declare(dealii::ParameterHandler& prm)
{
  point::StrainPathParameters::declare_parameters(prm);
}

/// Whether `run` has started writing results (for the exit status of a
/// failure: 2 before, 3 after).
bool running = false;

int run_command(const std::vector<std::string>& args)
{
  std::string file;
  std::vector<std::string> overrides;
  bool overwrite = false, quiet = false;
  for (std::size_t i = 0; i < args.size(); ++i)
  {
    if (take_override(args, i, overrides))
      continue;
    if (args[i] == "--overwrite" || args[i] == "--quiet")
    {
      bool& flag = args[i] == "--overwrite" ? overwrite : quiet;
      if (flag)
        throw InputError("option " + args[i] + " is given twice");
      flag = true;
    }
    else if (args[i].rfind("--", 0) == 0)
      throw InputError("unknown option '" + args[i] + "'\n" + usage);
    else if (file.empty())
      file = args[i];
    else
      throw InputError("unexpected argument '" + args[i] + "'");
  }
  if (file.empty())
    throw InputError("run needs a parameter file");

  dealii::ParameterHandler prm;
  declare(prm);
  parse_parameter_file(prm, file);
  apply_overrides(prm, overrides);
  point::StrainPathParameters par;
  par.input_directory = std::filesystem::path(file).parent_path().string();
  try
  {
    par.parse_parameters(prm);
  }
  catch (const InputError& e)
  {
    // name the origin of each value: the file and line, a --set, the default
    throw InputError(name_entry_origins(e.what(), prm, file, overrides));
  }
  const auto programme = par.programme();
  par.output_directory = expand_placeholders(par.output_directory, "Output/Directory",
                                             [&](const std::string& path)
                                             { return parameter_value(prm, path); });
  for (const auto& w : par.material.warnings)
    std::cerr << "cosserat-point: warning: " << w << "\n";
  for (const auto& w : par.warnings)
    std::cerr << "cosserat-point: warning: " << w << "\n";
  // what the constants do, as at the start of a finite-element run; the
  // plane-strain warning matters to plane-strain paths only
  if (!par.material.summary.text.empty())
  {
    const bool warning = par.material.summary.warning &&
                         (par.mixed || par.test_type == point::TestType::biaxial);
    if (warning || !quiet)
      (warning ? std::cerr : std::cout)
          << (warning ? "cosserat-point: warning: Material: "
                      : "cosserat-point: Material: ")
          << par.material.summary.text << "\n";
  }

  namespace fs = std::filesystem;
  const fs::path dir(par.output_directory);
  std::vector<std::string> command_line = {"cosserat-point", "run"};
  command_line.insert(command_line.end(), args.begin(), args.end());
  prepare_output_directory(dir.string(), "Output/Directory", overwrite || par.overwrite,
                           "cosserat-point", command_line, false);
  running = true;
  install_interrupt_handlers();
  {
    std::ostringstream used;
    used << "# " << version_text("cosserat-point") << "; see run_info.txt\n";
    prm.print_parameters(used, dealii::ParameterHandler::PRM);
    write_file_atomically((dir / "used_parameters.prm").string(), used.str());
  }

  if (!quiet)
    std::cout << "cosserat-point: " << par.test_type_name << " with law '"
              << par.material.law_name << "', l = " << par.material.internal_length
              << " mm, sigma_c = " << par.confining_stress << " kPa\n";
  unsigned int total = 0;
  for (const auto& s : programme.stages)
    total += std::max(1u, s.n_increments);
  if (!quiet)
    std::cout << "  " << programme.stages.size() << " stage(s), " << total
              << " increments\n";

  const auto t0 = std::chrono::steady_clock::now();
  unsigned int next_report = 0;
  auto progress = [&](unsigned int done, unsigned int n)
  {
    if (done * 10 >= next_report * n && n >= 100)
    {
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = done > 0 ? s * (n - done) / done : 0.0;
      std::cout << "  " << std::setw(3) << (100 * done) / n << "%  increment " << done
                << "/" << n << "  elapsed " << std::fixed << std::setprecision(2) << s
                << " s  remaining ~" << eta << " s\n"
                << std::defaultfloat << std::flush;
      ++next_report;
    }
  };
  // SIGINT/SIGTERM end the run after the current increment; a run takes
  // seconds, so there is no checkpoint: the output holds the rows done
  const auto result = point::follow_strain_path(*par.material.law, programme, progress,
                                                [] { return interrupt_signal() != 0; });
  const auto& rows = result.rows;
  const std::string csv = (dir / "response.csv").string();
  std::vector<std::string> internal_names;
  for (const auto& v : par.material.law->internal_variables())
    internal_names.push_back(v.name);
  point::write_csv(rows, csv, internal_names);
  const auto last = point::derived_quantities(rows.back());
  double peak = 0;
  for (const auto& r : rows)
    peak = std::max(peak, point::derived_quantities(r).stress_ratio);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream summary;
  const int signal = interrupt_signal();
  if (result.interrupted)
    summary << "cosserat-point: interrupted by " << interrupt_name(signal) << ": "
            << result.stop_reason
            << "; response.csv holds the increments done (run again to complete it)\n";
  else if (!result.stop_reason.empty())
    summary << "cosserat-point: run stopped: " << result.stop_reason
            << "; response.csv holds the increments done\n";
  else
    summary << std::setprecision(6) << "cosserat-point: done: " << rows.size() - 1
            << " increments in " << seconds << " s\n";
  summary << std::setprecision(6) << "  final: eps_axial = " << last.eps_axial
          << ", eps_vol = " << last.eps_vol << ", sigma_1 = " << last.sigma_1
          << " kPa, sigma_3 = " << last.sigma_3
          << " kPa, sigma_1/sigma_3 = " << last.stress_ratio << " (peak " << peak << ")\n"
          << "  results in " << dir.string()
          << "/: response.csv, response.png, summary.txt, used_parameters.prm, "
             "run_info.txt\n";
  write_file_atomically((dir / "summary.txt").string(), summary.str());
  if (!result.stop_reason.empty())
    std::cerr << summary.str().substr(0, summary.str().find('\n') + 1);
  std::cout << summary.str();
  if (par.plot)
  {
    const std::string png = (dir / "response.png").string();
    if (point::plot_stress_ratio_and_volume(
            csv, png, par.test_type_name,
            !par.mixed && par.test_type == point::TestType::simple_shear))
    {
      if (!quiet)
        std::cout << "  wrote " << png << "\n";
    }
    else
      std::cout << "  gnuplot not found: wrote the script "
                << (dir / "response.gp").string() << " but no PNG\n";
  }
  release_run_directory();
  if (result.interrupted)
    return interrupt_exit_status(signal);
  return result.stop_reason.empty() ? exit_done : exit_run_stopped;
}
} // namespace

int main(int argc, char** argv)
{
  // a file-size limit fails a write (reported) instead of killing the run
  ignore_file_size_signal();
  std::vector<std::string> args(argv + 1, argv + argc);
  try
  {
    if (args.empty() || args[0] == "--help" || args[0] == "-h")
    {
      std::cout << usage;
      return args.empty() ? 2 : 0;
    }
    const std::string command = args[0];
    args.erase(args.begin());
    if (command == "calibrate")
      return calibrate_command(args);
    if (command == "check")
      return check_command(args);
    if (command == "run")
      return run_command(args);
    if (command == "--version")
    {
      if (!args.empty())
        throw InputError("--version takes no other argument (found '" + args[0] + "')");
      std::cout << version_text("cosserat-point") << "\n";
      return 0;
    }
    if (command == "parameters" || command == "--parameters")
    {
      if (!args.empty())
        throw InputError("'" + command +
                         "' prints every entry and takes no other "
                         "argument (found '" +
                         args[0] + "')\n" + usage);
      dealii::ParameterHandler prm;
      declare(prm);
      prm.print_parameters(std::cout, dealii::ParameterHandler::PRM);
      return 0;
    }
    throw InputError("unknown command '" + command + "'\n" + usage);
  }
  catch (...)
  {
    std::string message;
    const int status = describe_current_exception("cosserat-point", running, message);
    std::cerr << message << "\n";
    return status;
  }
}
