#include "dem/app/lammps_command.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/run_directory.h"
#include "dem/app/calibration_link.h"
#include "dem/app/lammps_export.h"
#include "dem/app/test_output.h"
#include "dem/engine/averaging.h"
#include "dem/engine/field_maps.h"
#include "dem/engine/lammps_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

namespace cosserat::dem
{
namespace fs = std::filesystem;

namespace
{
/// walls.txt: the rows of `fix print` with the columns of its title line.
struct WallTable
{
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const
  {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end())
      throw std::runtime_error("walls.txt has no column '" + name + "'");
    return static_cast<std::size_t>(it - columns.begin());
  }
};

WallTable read_walls(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open " + path +
                             " (the 'fix print' output of the exported script: has "
                             "LAMMPS run in this directory?)");
  WallTable t;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line))
  {
    ++line_no;
    if (line.empty())
      continue;
    std::istringstream s(line[0] == '#' ? line.substr(1) : line);
    if (line[0] == '#')
    {
      t.columns.clear();
      for (std::string c; s >> c;)
        t.columns.push_back(c);
      continue;
    }
    std::vector<double> row;
    for (double v; s >> v;)
      row.push_back(v);
    if (row.size() != t.columns.size())
      throw std::runtime_error(path + ", line " + std::to_string(line_no) + ": " +
                               std::to_string(row.size()) + " values, expected " +
                               std::to_string(t.columns.size()));
    t.rows.push_back(row);
  }
  if (t.rows.empty())
    throw std::runtime_error(path + " holds no rows");
  return t;
}

/// The dump files dump.<kind>.<step> of @p dir, by step.
std::map<std::uint64_t, std::string> dump_files(const std::string& dir,
                                                const std::string& kind)
{
  std::map<std::uint64_t, std::string> m;
  const std::string prefix = "dump." + kind + ".";
  for (const auto& e : fs::directory_iterator(dir))
  {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0)
      m[std::stoull(name.substr(prefix.size()))] = e.path().string();
  }
  return m;
}

double get(const std::map<std::string, std::string>& info, const std::string& key)
{
  const auto it = info.find(key);
  if (it == info.end())
    throw std::runtime_error("cosserat_export.txt has no entry '" + key + "'");
  return std::stod(it->second);
}

template <int dim>
std::string post_process(const std::string& dir, const std::string& out,
                         const std::map<std::string, std::string>& info,
                         const WallTable& walls, std::vector<CurvePoint>& curve,
                         double& worst_difference)
{
  constexpr int a = dim - 1;
  const double h0 = get(info, "h0"), w0 = get(info, "w0"), depth = get(info, "depth");
  const double solid = get(info, "solid_volume");
  const double target = get(info, "confining_stress_Pa");
  const std::size_t c_step = walls.column("step"), c_time = walls.column("time"),
                    c_xlo = walls.column("xlo"), c_xhi = walls.column("xhi"),
                    c_bot = walls.column("bottom"), c_top = walls.column("top"),
                    c_sxlo = walls.column("sigma_xlo"),
                    c_sxhi = walls.column("sigma_xhi"), c_ftop = walls.column("f_top"),
                    c_fbot = walls.column("f_bottom"), c_fylo = walls.column("f_ylo"),
                    c_fyhi = walls.column("f_yhi"), c_ek = walls.column("kinetic_energy");
  // The curve, with the formulas of the engine's biaxial rows.
  std::ostringstream csv;
  write_biaxial_header(csv, dim, "biaxial (LAMMPS run of an export)");
  csv << std::setprecision(9);
  for (const auto& w : walls.rows)
  {
    TestRow r;
    r.stage = "axial";
    r.step = static_cast<unsigned long long>(w[c_step]);
    r.time = w[c_time];
    const double hh = w[c_top] - w[c_bot], ww = w[c_xhi] - w[c_xlo];
    r.eps_axial = (hh - h0) / h0;
    r.eps_lateral = (ww - w0) / w0;
    r.eps_vol = r.eps_axial + r.eps_lateral;
    const double area_axial = ww * depth;
    r.sigma_axial = -0.5 * (w[c_fbot] - w[c_ftop]) / area_axial;
    r.sigma_lateral = -0.5 * (w[c_sxlo] + w[c_sxhi]);
    if constexpr (dim == 3)
      r.sigma_plane = -0.5 * (w[c_fylo] - w[c_fyhi]) / (ww * hh);
    r.servo_error = -r.sigma_lateral / target - 1.0;
    r.pore_ratio = ww * hh * depth / solid - 1.0;
    r.kinetic_energy = w[c_ek];
    write_biaxial_row(csv, r);
    curve.push_back({r.eps_axial, r.eps_lateral, r.eps_vol, 1e-3 * r.sigma_axial,
                     1e-3 * r.sigma_lateral, r.pore_ratio});
  }
  {
    AtomicFile f(out + "/lammps_biaxial.csv");
    f << csv.str();
    f.commit();
  }
  // The dumps: the averaged stress (eq. 2.16) of each against LAMMPS's
  // stress/atom sums of the same step, and the fields of the first and last.
  const auto atoms = dump_files(dir, "atoms"), pairs = dump_files(dir, "pairs");
  if (atoms.empty())
    throw std::runtime_error(dir + " holds no dump.atoms.* files");
  std::map<std::uint64_t, const std::vector<double>*> row_at;
  for (const auto& w : walls.rows)
    row_at[static_cast<std::uint64_t>(w[c_step])] = &w;
  const char* names[6] = {"stress_xx", "stress_yy", "stress_zz",
                          "stress_xy", "stress_xz", "stress_yz"};
  const int ii[6] = {0, 1, 2, 0, 0, 1}, jj[6] = {0, 1, 2, 1, 2, 2};
  std::ostringstream check;
  check << std::setprecision(17)
        << "# the sum over the particle-particle contacts of the dumps, sum l (x) f "
           "(eq. 2.16 times the volume), against LAMMPS's compute stress/atom NULL "
           "pair summed over the atoms [Pa m^3 (2D: Pa m^2)]\n"
        << "step,contacts";
  for (const char* n : names)
    check << ",ours_" << n << ",lammps_" << n;
  check << ",largest_relative_difference\n";
  worst_difference = 0;
  std::vector<ParticleSnapshot<dim>> snaps;
  for (const auto& [step, file] : atoms)
  {
    const auto frames = lammps::read_dump(file);
    const auto p = pairs.find(step);
    std::vector<lammps::DumpFrame> pf;
    if (p != pairs.end())
      pf = lammps::read_dump(p->second);
    const auto w = row_at.find(step);
    std::vector<lammps::DumpWall> dw;
    if (w != row_at.end())
    {
      const auto& r = *w->second;
      dw.push_back(
          {0, r[c_xlo], 1, "f_w_xlo[1]", "f_w_xlo[2]", "f_w_xlo[3]", "f_w_xlo[4]"});
      dw.push_back(
          {0, r[c_xhi], -1, "f_w_xhi[1]", "f_w_xhi[2]", "f_w_xhi[3]", "f_w_xhi[4]"});
      dw.push_back(
          {a, r[c_bot], 1, "f_w_bot[1]", "f_w_bot[2]", "f_w_bot[3]", "f_w_bot[4]"});
      dw.push_back(
          {a, r[c_top], -1, "f_w_top[1]", "f_w_top[2]", "f_w_top[3]", "f_w_top[4]"});
      if constexpr (dim == 3)
      {
        dw.push_back({1, get(info, "plane_lo"), 1, "f_w_ylo[1]", "f_w_ylo[2]",
                      "f_w_ylo[3]", "f_w_ylo[4]"});
        dw.push_back({1, get(info, "plane_hi"), -1, "f_w_yhi[1]", "f_w_yhi[2]",
                      "f_w_yhi[3]", "f_w_yhi[4]"});
      }
    }
    auto snap =
        lammps::snapshot_from_dumps<dim>(frames.at(0), pf.empty() ? nullptr : &pf[0], dw);
    if (w != row_at.end())
    {
      double sum[3][3] = {};
      std::size_t n_pairs = 0;
      for (const auto& c : snap.contacts())
      {
        if (c.j < 0)
          continue;
        const Vec<dim> l = -1.0 * c.separation;
        for (int i = 0; i < dim; ++i)
          for (int j = 0; j < dim; ++j)
            sum[i][j] += l[i] * c.force[j];
        ++n_pairs;
      }
      const auto& r = *w->second;
      double scale = 0, diff = 0;
      check << step << ',' << n_pairs;
      for (int k = 0; k < 6; ++k)
      {
        const double lammps = r[walls.column(names[k])];
        const double ours = ii[k] < dim && jj[k] < dim ? sum[ii[k]][jj[k]] : 0.0;
        check << ',' << ours << ',' << lammps;
        scale = std::max(scale, std::abs(lammps));
        diff = std::max(diff, std::abs(ours - lammps));
      }
      const double rel = scale > 0 ? diff / scale : 0.0;
      worst_difference = std::max(worst_difference, rel);
      check << ',' << rel << '\n';
    }
    snaps.push_back(std::move(snap));
  }
  {
    AtomicFile f(out + "/lammps_stress_check.csv");
    f << check.str();
    f.commit();
  }
  // The rotations since the first dump: the trapezoidal sum of the dumped
  // spins (coarse: the dumps are a tenth of the run apart).
  const double dt = get(info, "time_step");
  for (std::size_t k = 1; k < snaps.size(); ++k)
  {
    const double h = (snaps[k].step - snaps[k - 1].step) * dt;
    for (std::size_t i = 0; i < snaps[k].n_particles() && i < snaps[k - 1].n_particles();
         ++i)
      snaps[k].rotation[i] =
          snaps[k - 1].rotation[i] + 0.5 * h * (snaps[k].w[i] + snaps[k - 1].w[i]);
  }
  const auto& last = snaps.back();
  double d_mean = 0;
  for (double r : last.radii())
    d_mean += 2 * r;
  d_mean /= std::max<std::size_t>(1, last.n_particles());
  write_plane_grid_csv(out + "/pore_ratio_map.csv",
                       pore_ratio_map<dim>(snaps.front(), 2 * d_mean, 4 * d_mean), "e");
  write_plane_grid_csv(out + "/rotation_map_last.csv",
                       rotation_map<dim>(last, 2 * d_mean, 4 * d_mean), "rotation");
  {
    Vec<dim> lo, hi;
    for (int d = 0; d < dim; ++d)
    {
      lo[d] = 1e300;
      hi[d] = -1e300;
    }
    for (std::size_t i = 0; i < last.n_particles(); ++i)
      for (int d = 0; d < dim; ++d)
      {
        lo[d] = std::min(lo[d], last.x[i][d] - last.r[i] + 2 * d_mean);
        hi[d] = std::max(hi[d], last.x[i][d] + last.r[i] - 2 * d_mean);
      }
    if constexpr (dim == 3)
      lo[1] = hi[1] = 0.5 * (lo[1] + hi[1]);
    const auto g = map_to_grid<dim>(last, lo, hi, 4 * d_mean, 4 * d_mean);
    write_grid_csv<dim>(out + "/grid_averages.csv", g);
    write_grid_vtu<dim>(out + "/grid_averages.vtu", g);
  }
  std::ostringstream report;
  report << "LAMMPS run " << dir << ": " << walls.rows.size() << " rows, " << snaps.size()
         << " dumps, " << last.n_particles() << " particles\n"
         << "wrote lammps_biaxial.csv, lammps_stress_check.csv (largest relative "
            "difference of the averaged stress to LAMMPS's stress/atom: "
         << worst_difference
         << "), pore_ratio_map.csv, rotation_map_last.csv, "
            "grid_averages.csv/.vtu\n";
  return report.str();
}
} // namespace

int run_lammps_command(int argc, char** argv, const std::string& usage)
{
  std::string dir, out_dir;
  bool calibrate = true, overwrite = false;
  for (int i = 2; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "--no-calibration")
      calibrate = false;
    else if (arg == "--overwrite")
      overwrite = true;
    else if (arg.rfind("--", 0) == 0)
    {
      std::cerr << "cosserat-dem lammps: unknown argument '" << arg << "'\n" << usage;
      return 2;
    }
    else if (dir.empty())
      dir = arg;
    else if (out_dir.empty())
      out_dir = arg;
    else
    {
      std::cerr << "cosserat-dem lammps: unexpected argument '" << arg << "'\n" << usage;
      return 2;
    }
  }
  if (dir.empty())
  {
    std::cerr << usage;
    return 2;
  }
  if (out_dir.empty())
    out_dir = (fs::path(dir) / "cosserat").string();
  std::map<std::string, std::string> info;
  WallTable walls;
  try
  {
    if (!fs::is_directory(dir))
      throw std::runtime_error(dir + " is not a directory: give the directory of the "
                                     "LAMMPS run (where in.biaxial ran)");
    info = read_export_info(dir);
    walls = read_walls(dir + "/walls.txt");
    prepare_output_directory(out_dir, "OUTPUT_DIR", overwrite, "cosserat-dem lammps",
                             std::vector<std::string>(argv, argv + argc));
  }
  catch (const std::exception& e)
  {
    std::cerr << "cosserat-dem lammps: " << e.what() << "\n";
    return 2;
  }
  try
  {
    std::vector<CurvePoint> curve;
    double worst = 0;
    const int dim = static_cast<int>(get(info, "dimension"));
    std::cout << (dim == 2 ? post_process<2>(dir, out_dir, info, walls, curve, worst)
                           : post_process<3>(dir, out_dir, info, walls, curve, worst));
    if (calibrate)
    {
      std::vector<std::string> warnings;
      LinkOptions lo;
      std::cout << run_calibration_link(curve, lo, out_dir, &warnings);
      for (const auto& w : warnings)
        std::cerr << "cosserat-dem lammps: warning: " << w << "\n";
    }
  }
  catch (const std::exception& e)
  {
    std::cerr << "cosserat-dem lammps: " << dir << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}
} // namespace cosserat::dem
