#include "dem/app/test_output.h"

#include "dem/app/calibration_link.h"
#include "dem/app/run_log.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>

namespace cosserat::dem
{
std::string snapshot_name(const std::string& kind, unsigned int k)
{
  std::ostringstream s;
  s << kind << '_' << std::setw(4) << std::setfill('0') << k << ".vtu";
  return s.str();
}

void write_biaxial_header(std::ostream& out, int dim, const std::string& test)
{
  out << "# " << csv_origin() << ": " << test << " (" << dim
      << "D); compression negative; stresses in kPa "
      << "(2D: per unit thickness); strains as fractions (engineering, from the wall "
      << "positions); sigma_1/sigma_3 most/least compressive of the axial and lateral "
         "wall stresses; lateral_stress_error = (|sigma_lateral| - target)/target\n"
      << "stage,step,time_s,eps_axial,eps_lateral,eps_vol,sigma_axial_kPa,sigma_lateral_"
         "kPa,"
         "sigma_plane_kPa,sigma_1_kPa,sigma_3_kPa,stress_ratio,pore_ratio,coordination,"
         "kinetic_energy_J,unbalanced_ratio,lateral_stress_error\n";
}

void write_biaxial_row(std::ostream& out, const TestRow& r)
{
  const double sa = 1e-3 * r.sigma_axial, sl = 1e-3 * r.sigma_lateral;
  const double s1 = std::min(sa, sl), s3 = std::max(sa, sl);
  out << r.stage << ',' << r.step << ',' << r.time << ',' << r.eps_axial << ','
      << r.eps_lateral << ',' << r.eps_vol << ',' << sa << ',' << sl << ','
      << 1e-3 * r.sigma_plane << ',' << s1 << ',' << s3 << ',' << (s3 != 0 ? s1 / s3 : 0)
      << ',' << r.pore_ratio << ',' << r.coordination << ',' << r.kinetic_energy << ','
      << r.unbalanced_ratio << ',' << r.servo_error << '\n';
}

void write_shear_header(std::ostream& out, int dim, bool periodic)
{
  out << "# " << csv_origin() << ": " << (periodic ? "periodic shear" : "simple shear")
      << " (" << dim << "D); compression negative; stresses in kPa; "
      << (periodic ? "gamma = U/H of the top rough layer; tau and sigma_vertical on it; "
                     "eps_vertical = the dilation (H - H0)/H0\n"
                   : "gamma = tan(side wall angle); tau = shear stress on the top wall\n")
      << "stage,step,time_s,gamma,eps_vertical,eps_vol,tau_kPa,sigma_vertical_kPa,stress_"
         "ratio,"
         "pore_ratio,coordination,kinetic_energy_J,unbalanced_ratio,vertical_stress_"
         "error\n";
}

void write_shear_row(std::ostream& out, const TestRow& r)
{
  const double sv = 1e-3 * r.sigma_axial, t = 1e-3 * r.tau;
  out << r.stage << ',' << r.step << ',' << r.time << ',' << r.gamma << ',' << r.eps_axial
      << ',' << r.eps_vol << ',' << t << ',' << sv << ',' << (sv != 0 ? -t / sv : 0)
      << ',' << r.pore_ratio << ',' << r.coordination << ',' << r.kinetic_energy << ','
      << r.unbalanced_ratio << ',' << r.servo_error << '\n';
}

void plot_biaxial(const std::string& dir, const std::string& csv, bool shear)
{
  std::ofstream gp(dir + "/stress_strain.gp");
  gp << "set terminal pngcairo size 1200,500 noenhanced\nset output 'stress_strain.png'\n"
     << "set datafile separator ','\nset datafile commentschars '#'\nset grid\n"
     << "set multiplot layout 1,2 title '" << csv << "'\n";
  if (!shear)
    gp << "set xlabel 'axial strain -eps_1'\nset ylabel 'stress [kPa], compression "
          "positive'\n"
       << "plot '" << csv
       << "' every ::1 using (-$4):(-$10) with lines lw 2 title 'sigma_1', "
       << "'' every ::1 using (-$4):(-$11) with lines lw 2 title 'sigma_3'\n"
       << "set ylabel 'volumetric strain eps_v (dilation positive)'\n"
       << "plot '" << csv << "' every ::1 using (-$4):6 with lines lw 2 title 'eps_v'\n";
  else
    gp << "set xlabel 'shear strain gamma'\nset ylabel 'tau/sigma_v'\n"
       << "plot '" << csv << "' every ::1 using 4:9 with lines lw 2 title 'tau/sigma_v'\n"
       << "set ylabel 'volumetric strain eps_v (dilation positive)'\n"
       << "plot '" << csv << "' every ::1 using 4:6 with lines lw 2 title 'eps_v'\n";
  gp << "unset multiplot\n";
  gp.close();
  if (!run_gnuplot(dir, "stress_strain.gp"))
    run_log().info("gnuplot not available: stress_strain.gp written, no PNG");
}

void plot_profile(const std::string& dir)
{
  // Columns of profile.csv: y, u1, u2, omega, v1, v1_mean, solid_fraction, n, rough.
  std::ofstream gp(dir + "/profile.gp");
  gp << "set terminal pngcairo size 1200,500 noenhanced\nset output 'profile.png'\n"
     << "set datafile separator ','\nset datafile commentschars '#'\nset grid\n"
     << "set multiplot layout 1,2 title 'periodic shear: profiles across the layer "
        "(profile.csv)'\n"
     << "set ylabel 'y [mm]'\nset xlabel 'mean rotation omega [rad]'\n"
     << "plot 'profile.csv' every ::1 using 4:1 with linespoints lw 2 title 'omega'\n"
     << "set xlabel 'mean velocity along x [m/s]'\n"
     << "plot 'profile.csv' every ::1 using 6:1 with linespoints lw 2 title "
        "'v1 mean since the shear start', '' every ::1 using 5:1 with points title "
        "'v1 now'\n"
     << "unset multiplot\n";
  gp.close();
  if (!run_gnuplot(dir, "profile.gp"))
    run_log().info("gnuplot not available: profile.gp written, no PNG");
}

std::string curve_summary(const std::string& csv, bool shear,
                          const ExperimentSummary& summary)
{
  std::istringstream in(csv);
  std::string line;
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line))
  {
    if (line.empty() || line[0] == '#')
      continue;
    const auto cells = split_csv_line(line);
    if (col.empty())
    {
      for (std::size_t k = 0; k < cells.size(); ++k)
        col[cells[k]] = k;
      continue;
    }
    std::vector<double> v(cells.size(), 0.0);
    for (std::size_t k = 1; k < cells.size(); ++k)
      v[k] = std::strtod(cells[k].c_str(), nullptr);
    rows.push_back(v);
  }
  if (rows.empty())
    return "no rows\n";
  std::ostringstream s;
  s << std::setprecision(6);
  auto at = [&](const std::vector<double>& r, const char* name)
  {
    const auto it = col.find(name);
    return it == col.end() || it->second >= r.size() ? 0.0 : r[it->second];
  };
  const auto& last = rows.back();
  if (!shear)
  {
    std::size_t peak = 0;
    auto q = [&](const std::vector<double>& r)
    { return std::abs(at(r, "sigma_1_kPa") - at(r, "sigma_3_kPa")); };
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (q(rows[k]) > q(rows[peak]))
        peak = k;
    // The peak over every step of the loading, and the largest of the rows.
    s << "peak deviatoric stress |sigma_1 - sigma_3|: " << 1e-3 * summary.peak_stress
      << " kPa at eps_axial " << -summary.peak_strain << " (stress ratio "
      << summary.peak_ratio << "; over every step of the loading)\n"
      << "largest in the rows: " << q(rows[peak]) << " kPa at eps_axial "
      << at(rows[peak], "eps_axial") << " (stress ratio "
      << at(rows[peak], "stress_ratio") << ", eps_vol " << at(rows[peak], "eps_vol")
      << ")\n"
      << "at the end: eps_axial " << at(last, "eps_axial") << ", |sigma_1 - sigma_3| "
      << q(last) << " kPa, stress ratio " << at(last, "stress_ratio") << ", eps_vol "
      << at(last, "eps_vol") << "\n";
  }
  else
  {
    std::size_t peak = 0;
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (std::abs(at(rows[k], "tau_kPa")) > std::abs(at(rows[peak], "tau_kPa")))
        peak = k;
    s << "peak shear stress |tau|: " << 1e-3 * summary.peak_stress << " kPa at gamma "
      << summary.peak_strain << " (|tau/sigma_v| " << summary.peak_ratio
      << "; over every step of the loading)\n"
      << "largest in the rows: tau " << at(rows[peak], "tau_kPa") << " kPa at gamma "
      << at(rows[peak], "gamma") << " (tau/sigma_v " << at(rows[peak], "stress_ratio")
      << ")\n"
      << "at the end: gamma " << at(last, "gamma") << ", tau " << at(last, "tau_kPa")
      << " kPa, tau/sigma_v " << at(last, "stress_ratio") << ", eps_vol "
      << at(last, "eps_vol") << "\n";
  }
  s << "rows: " << rows.size() << "\n";
  return s.str();
}
} // namespace cosserat::dem
