#include "dem/app/calibration_link.h"

#include "common/atomic_file.h"
#include "common/plot.h"
#include "dem/engine/particle_io.h"

#ifdef COSSERAT_DEM_WITH_MATERIAL
#include "material/admissibility.h"
#include "material/calibration.h"
#include "material/hypoplastic_law.h"
#include "material/material_parameters.h"
#include "point/strain_path_driver.h"
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

namespace cosserat::dem
{
namespace
{
std::vector<std::string> split_csv(const std::string& line)
{
  return split_csv_line(line);
}

/// Least-squares slope of y over x through (x0, y0).
double slope_through(const std::vector<double>& x, const std::vector<double>& y,
                     double x0, double y0)
{
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < x.size(); ++k)
  {
    sxy += (x[k] - x0) * (y[k] - y0);
    sxx += (x[k] - x0) * (x[k] - x0);
  }
  return sxx > 0 ? sxy / sxx : 0.0;
}

/// Least-squares slope with intercept.
double slope(const std::vector<double>& x, const std::vector<double>& y)
{
  double xm = 0, ym = 0;
  for (std::size_t k = 0; k < x.size(); ++k)
  {
    xm += x[k];
    ym += y[k];
  }
  xm /= x.size();
  ym /= y.size();
  return slope_through(x, y, xm, ym);
}

constexpr double deg = 180.0 / M_PI;
} // namespace

bool calibration_available()
{
#ifdef COSSERAT_DEM_WITH_MATERIAL
  return true;
#else
  return false;
#endif
}

bool run_gnuplot(const std::string& directory, const std::string& script)
{
  // as a program in the directory, never through a shell (common/plot.h)
  return cosserat::plot::run_gnuplot(script, directory).empty();
}

std::vector<CurvePoint> read_biaxial_curve(const std::string& path)
{
  if (std::filesystem::is_directory(path))
  {
    std::string hint;
    for (const char* name : {"dem_biaxial.csv", "curve_for_calibration.csv"})
      if (std::filesystem::is_regular_file(std::filesystem::path(path) / name))
      {
        hint = "; did you mean " + (std::filesystem::path(path) / name).string() + "?";
        break;
      }
    throw std::runtime_error(path +
                             " is a directory; give the dem_biaxial.csv of a "
                             "biaxial run (or a CSV with its columns)" +
                             hint);
  }
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot open " + path);
  std::string line;
  std::map<std::string, std::size_t> col;
  std::vector<CurvePoint> curve;
  std::size_t line_no = 0;
  const char* needed[] = {"eps_axial", "eps_lateral", "eps_vol", "sigma_axial_kPa",
                          "sigma_lateral_kPa"};
  while (std::getline(in, line))
  {
    ++line_no;
    if (line.empty() || line[0] == '#')
      continue;
    const auto cells = split_csv(line);
    if (col.empty())
    {
      for (std::size_t k = 0; k < cells.size(); ++k)
        col[cells[k]] = k;
      for (const char* n : needed)
        if (!col.count(n))
          throw std::runtime_error(path + ": the header has no column '" + n +
                                   "' (expected a cosserat-dem biaxial result)");
      continue;
    }
    auto get = [&](const char* name)
    {
      const std::size_t k = col.at(name);
      if (k >= cells.size())
        throw std::runtime_error(path + ", line " + std::to_string(line_no) +
                                 ": missing column " + name);
      try
      {
        return std::stod(cells[k]);
      }
      catch (...)
      {
        throw std::runtime_error(path + ", line " + std::to_string(line_no) + ": '" +
                                 cells[k] + "' in column " + name + " is not a number");
      }
    };
    CurvePoint p{get("eps_axial"), get("eps_lateral"), get("eps_vol"),
                 get("sigma_axial_kPa"), get("sigma_lateral_kPa")};
    if (col.count("pore_ratio"))
      p.pore_ratio = get("pore_ratio");
    curve.push_back(p);
  }
  if (curve.size() < 5)
    throw std::runtime_error(path + ": fewer than 5 data rows");
  return curve;
}

ExtractedQuantities extract_quantities(const std::vector<CurvePoint>& c,
                                       double initial_fraction, double window,
                                       double initial_strain_range)
{
  if (c.size() < 5)
    throw std::runtime_error("the curve has fewer than 5 points");
  ExtractedQuantities q{};
  q.confining_stress = c.front().sigma_lateral;
  q.initial_pore_ratio = c.front().pore_ratio;
  if (!(q.confining_stress < 0))
    throw std::runtime_error(
        "the curve starts without lateral compression (sigma_lateral_kPa >= 0)");
  // Compression-positive magnitudes for the fits.
  std::size_t peak = 0;
  double best = 0, q_peak = 0;
  for (std::size_t k = 0; k < c.size(); ++k)
  {
    if (!(c[k].sigma_lateral < 0))
      continue;
    const double ratio = c[k].sigma_axial / c[k].sigma_lateral;
    if (ratio > best)
    {
      best = ratio;
      peak = k;
    }
    q_peak = std::max(q_peak, c[k].sigma_lateral - c[k].sigma_axial);
  }
  if (peak == 0 || best <= 1.0)
    throw std::runtime_error("the curve has no peak of the stress ratio above 1");
  q.peak_stress_ratio = best;
  q.peak_axial_strain = c[peak].eps_axial;
  q.friction_angle = std::asin((best - 1) / (best + 1)) * deg; // eq. 3.36
  // Initial part: deviator below the fraction of its peak.
  std::vector<double> e1, dev, el;
  const double q0 = c.front().sigma_lateral - c.front().sigma_axial;
  for (std::size_t k = 0; k <= peak; ++k)
  {
    const double d = c[k].sigma_lateral - c[k].sigma_axial;
    if (initial_strain_range > 0)
    {
      if (k > 0 && c.front().eps_axial - c[k].eps_axial > initial_strain_range + 1e-12)
        break;
    }
    else if (k > 0 && d - q0 > initial_fraction * (q_peak - q0))
      break;
    e1.push_back(-c[k].eps_axial);
    dev.push_back(d);
    el.push_back(-c[k].eps_lateral);
  }
  if (e1.size() < 2)
  {
    // The first interval already exceeds the fraction: use the first two points.
    e1 = {-c[0].eps_axial, -c[1].eps_axial};
    dev = {c[0].sigma_lateral - c[0].sigma_axial, c[1].sigma_lateral - c[1].sigma_axial};
    el = {-c[0].eps_lateral, -c[1].eps_lateral};
  }
  q.n_initial_points = e1.size();
  q.initial_modulus = slope_through(e1, dev, e1.front(), dev.front()); // eq. 3.34
  // Standard error of the slope through the first point: s^2 / sum (x - x0)^2,
  // s^2 the residual variance with n - 1 degrees of freedom.
  {
    double sxx = 0, ss = 0;
    for (std::size_t k = 0; k < e1.size(); ++k)
    {
      const double dx = e1[k] - e1.front();
      const double res = dev[k] - dev.front() - q.initial_modulus * dx;
      sxx += dx * dx;
      ss += res * res;
    }
    q.initial_modulus_error =
        e1.size() > 2 && sxx > 0 ? std::sqrt(ss / (e1.size() - 2) / sxx) : 0.0;
  }
  q.fit_strain_begin = e1.front();
  q.fit_strain_end = e1.back();
  q.fit_deviator_begin = dev.front();
  q.stiffness_ratio = q.initial_modulus / std::abs(q.confining_stress);
  // nu_i = -eps3_rate/eps1_rate (eq. 3.35 with compression positive magnitudes).
  q.poisson_ratio = -slope_through(e1, el, e1.front(), el.front());
  // the triaxial range; run_calibration_link() widens it to the in-plane
  // range [0, 1) of the plane-strain calibration
  q.poisson_ratio_unclamped = q.poisson_ratio;
  q.poisson_ratio = std::clamp(q.poisson_ratio, 0.0, 0.49);
  // Dilation rate at the peak.
  std::vector<double> xw, yw;
  for (const auto& p : c)
    if (std::abs(p.eps_axial - q.peak_axial_strain) <= window + 1e-12)
    {
      xw.push_back(p.eps_axial);
      yw.push_back(p.eps_vol);
    }
  if (xw.size() < 2)
  {
    const std::size_t a = peak > 0 ? peak - 1 : 0, b = std::min(peak + 1, c.size() - 1);
    xw = {c[a].eps_axial, c[b].eps_axial};
    yw = {c[a].eps_vol, c[b].eps_vol};
  }
  q.n_window_points = xw.size();
  q.dilation_rate = -slope(xw, yw);
  q.dilatancy_angle = std::atan(q.dilation_rate) * deg;
  // eps_v = eps1 + eps2 in plane strain: eps2_rate = -(1 + d) eps1_rate
  q.plane_strain_dilatancy_angle =
      std::asin(
          std::clamp(q.dilation_rate / std::abs(2.0 + q.dilation_rate), -1.0, 1.0)) *
      deg;
  return q;
}

std::vector<std::string> quantity_warnings(const ExtractedQuantities& q,
                                           bool plane_strain)
{
  std::vector<std::string> w;
  std::ostringstream s;
  s << std::setprecision(4);
  const double psi = plane_strain ? q.plane_strain_dilatancy_angle : q.dilatancy_angle;
  if (std::abs(psi) > 45.0)
  {
    s << "the dilatancy angle psi = " << psi
      << " deg is outside the range of granular materials (-45 to 45 deg): a curve from "
         "too few particles (the walls carry the sample) or from a test that did not "
         "reach its peak; constants calibrated from it describe no soil";
    w.push_back(s.str());
    s.str("");
  }
  if (q.friction_angle < 10.0 || q.friction_angle > 65.0)
  {
    s << "the friction angle phi = " << q.friction_angle
      << " deg is outside the range of granular materials (10 to 65 deg)";
    w.push_back(s.str());
  }
  return w;
}

std::string run_calibration_link(const std::vector<CurvePoint>& curve,
                                 const LinkOptions& o, const std::string& dir,
                                 std::vector<std::string>* warnings_out)
{
  const auto q =
      extract_quantities(curve, o.initial_fraction, o.window, o.initial_strain_range);
  std::vector<std::string> warnings = quantity_warnings(q, o.test != LinkTest::triaxial);
  // Known before the calibration, which may refuse the curve.
  if (warnings_out)
    warnings_out->insert(warnings_out->end(), warnings.begin(), warnings.end());
  std::ostringstream report;
  report << std::setprecision(5);
  report
      << "Table 3.1 quantities from the DEM biaxial curve\n"
      << "  confining stress sigma_c = " << q.confining_stress << " kPa\n"
      << "  E_i = " << q.initial_modulus << " +- " << q.initial_modulus_error
      << " kPa (standard error): least squares of the deviator through the first point "
         "over -eps_axial in ["
      << q.fit_strain_begin << ", " << q.fit_strain_end << "], " << q.n_initial_points
      << " points ("
      << (o.initial_strain_range > 0 ? "the stated initial strain range"
                                     : "deviator up to the initial fraction of its peak")
      << "); E_i/|sigma_c| = " << q.stiffness_ratio << " +- "
      << q.initial_modulus_error / std::abs(q.confining_stress) << "\n"
      << "  nu_i = " << q.poisson_ratio << "\n"
      << "  peak stress ratio R_f = " << q.peak_stress_ratio
      << " at eps_axial = " << q.peak_axial_strain << "; phi = " << q.friction_angle
      << " deg\n"
      << "  dilation rate d = -d eps_vol/d eps_axial at the peak = " << q.dilation_rate
      << " (" << q.n_window_points << " points)\n"
      << "  dilatancy angle, seed's convention (eq. 3.37, nu_f = (1 + tan psi)/2, tan "
         "psi "
         "= d): psi = "
      << q.dilatancy_angle << " deg\n"
      << "  dilatancy angle, plane-strain convention (sin psi = eps_v_rate/|eps1_rate - "
         "eps2_rate| = d/|2 + d|): psi = "
      << q.plane_strain_dilatancy_angle << " deg\n";
#ifdef COSSERAT_DEM_WITH_MATERIAL
  // The cosserat-dem biaxial tests (2D disks, 3D between the plane-strain
  // walls) are plane-strain tests: calibrate with the plane-strain conditions
  // unless the triaxial ones are asked for.
  const bool biaxial = o.test != LinkTest::triaxial;
  material::TriaxialQuantities tq;
  tq.stiffness_ratio = q.stiffness_ratio;
  tq.friction_angle = q.friction_angle;
  tq.dilatancy_angle = biaxial ? q.plane_strain_dilatancy_angle : q.dilatancy_angle;
  tq.poisson_ratio =
      biaxial ? std::clamp(q.poisson_ratio_unclamped, 0.0, 0.99) : q.poisson_ratio;
  material::HypoplasticConstants C;
  double out_of_plane_ratio = 1.0;
  if (biaxial)
  {
    // throws std::invalid_argument saying there is no or more than one solution
    const auto s = material::calibrate_biaxial_unique(
        {tq.stiffness_ratio, tq.friction_angle, tq.dilatancy_angle, tq.poisson_ratio});
    C = s.constants;
    out_of_plane_ratio = s.out_of_plane_ratio;
    report << "Plane-strain biaxial calibration (sin psi = eps_v_rate/|eps1_rate - "
              "eps2_rate| = "
           << std::sin(tq.dilatancy_angle / deg) << ", psi = " << tq.dilatancy_angle
           << " deg; in-plane nu_i = " << tq.poisson_ratio << ")\n"
           << "  sigma33/sigma2 at failure = " << out_of_plane_ratio << "\n";
  }
  else
  {
    C = material::calibrate(tq); // throws std::invalid_argument naming the quantity
    report
        << "Triaxial calibration (eq. 3.43) of a plane-strain curve, as the seed does\n";
  }
  report << "Table 3.2 constants\n"
         << "  C1 = " << C.C1 << "\n  C2 = " << C.C2 << "\n  C3 = " << C.C3
         << "\n  C4 = " << C.C4 << "\n";
  const auto admissibility = material::check_admissibility(C);
  bool warning = false;
  const std::string summary = material::admissibility_summary(
      C, warning,
      biaxial ? material::CalibrationTest::biaxial : material::CalibrationTest::triaxial,
      tq.friction_angle);
  report << material::format_admissibility_report(admissibility) << "Summary: " << summary
         << "\n";
  if (warning)
  {
    std::ostringstream w;
    w << "the calibrated constants C1..C4 = " << C.C1 << ", " << C.C2 << ", " << C.C3
      << ", " << C.C4 << " fail the admissibility report: " << summary;
    warnings.push_back(w.str());
    if (warnings_out)
      warnings_out->push_back(w.str());
  }
  for (const auto& w : warnings)
    report << "WARNING: " << w << "\n";
  {
    AtomicFile m(dir + "/calibrated_material.prm");
    m << "# Material section calibrated from a DEM biaxial test by cosserat-dem ("
      << (biaxial ? "plane-strain" : "triaxial") << " calibration).\n"
      << "# Admissibility: " << summary << "\n";
    for (const auto& w : warnings)
      m << "# WARNING: " << w << "\n";
    m << "# Include it in an FE parameter file or copy it there.\n"
      << material::hypoplastic_material_section("Material", C,
                                                biaxial
                                                    ? material::CalibrationTest::biaxial
                                                    : material::CalibrationTest::triaxial,
                                                tq, o.internal_length);
    m.commit();
  }
  // Material-point predictions (Fig. 3.2): the plane-strain biaxial test of
  // the DEM at the same lateral stress (the same test and stress path), and
  // triaxial compression from the same constants.
  const double e0 = o.void_ratio >= 0
                        ? o.void_ratio
                        : (q.initial_pore_ratio > 0 ? q.initial_pore_ratio : 0.6);
  const double final_strain = curve.back().eps_axial;
  material::MicropolarHypoplasticLaw law(C, o.internal_length);
  for (const auto& [type, name] :
       {std::pair{point::TestType::biaxial, std::string("biaxial")},
        std::pair{point::TestType::triaxial_compression, std::string("triaxial")}})
  {
    const auto programme = point::standard_programme(
        type, q.confining_stress, e0, {final_strain}, std::abs(final_strain) / 400);
    std::vector<point::ResponseRow> rows;
    std::string failure;
    try
    {
      rows = point::run_strain_path(law, programme);
    }
    catch (const std::exception& e)
    {
      failure = e.what();
    }
    const std::string file = "material_point_" + name + ".csv";
    AtomicFile out(dir + "/" + file);
    out << "# material-point " << name
        << " test with the calibrated constants; compression negative, kPa; "
        << "eps_lateral = eps22, eps_vol = eps11 + eps22 + eps33\n"
        << "eps_axial,eps_lateral,eps_vol,sigma_axial_kPa,sigma_lateral_kPa,stress_"
           "ratio\n"
        << std::setprecision(8);
    double peak = 0;
    for (const auto& r : rows)
    {
      const double sa = r.state.stress[0], sl = r.state.stress[1];
      const double ratio = sl != 0 ? sa / sl : 0;
      peak = std::max(peak, ratio);
      out << r.strain[0] << ',' << r.strain[1] << ','
          << r.strain[0] + r.strain[1] + r.strain[2] << ',' << sa << ',' << sl << ','
          << ratio << '\n';
    }
    if (!failure.empty())
      report << "material-point " << name << " test stopped early: " << failure << "\n";
    else
      report << "material-point " << name << " test: " << rows.size()
             << " rows to eps_axial = " << final_strain
             << ", largest sigma_axial/sigma_lateral " << peak
             << " (DEM: " << q.peak_stress_ratio << "), initial void ratio " << e0
             << "\n";
    out.commit();
  }
  report << "wrote calibrated_material.prm, material_point_biaxial.csv and "
            "material_point_triaxial.csv\n";
#else
  report << "the calibration of C1..C4 needs the material library (cosserat_material); "
            "this build has the extraction only\n";
  for (const auto& w : warnings)
    report << "WARNING: " << w << "\n";
#endif
  {
    AtomicFile out(dir + "/calibration.txt");
    out << report.str();
    out.commit();
  }
  if (o.plots)
  {
    AtomicFile gp(dir + "/dem_vs_hypoplastic.gp");
    gp << "set terminal pngcairo size 1200,500 noenhanced\n"
       << "set output 'dem_vs_hypoplastic.png'\n"
       << "set datafile separator ','\nset datafile commentschars '#'\nset key autotitle "
          "columnhead\n"
       << "set multiplot layout 1,2 title 'DEM biaxial test and calibrated hypoplastic "
          "material point (Fig. 3.2)'\n"
       << "set xlabel 'axial strain -eps_1'\nset ylabel 'stress ratio "
          "sigma_axial/sigma_lateral'\nset grid\n"
       << "set yrange [0:" << 2.0 * q.peak_stress_ratio + 1.0 << "]\n"
       << "plot 'curve_for_calibration.csv' using (-$1):($4/$5) with lines lw 2 title "
          "'DEM'";
    if (calibration_available())
      gp << ", 'material_point_biaxial.csv' using (-$1):6 with lines lw 2 dt 2 title "
            "'material point, plane strain (same test)', "
            "'material_point_triaxial.csv' using (-$1):6 with lines lw 1 dt 3 title "
            "'material point, triaxial compression'";
    // The E_i fit: deviator q0 + E_i (e - e0) over the fit range, as the
    // stress ratio (sigma_lateral stays at sigma_c).
    gp << ", [" << q.fit_strain_begin << ":"
       << std::max(q.fit_strain_end, 2 * q.fit_strain_end) << "] ("
       << std::abs(q.confining_stress) << " + " << q.fit_deviator_begin << " + "
       << q.initial_modulus << " * (x - " << q.fit_strain_begin << ")) / "
       << std::abs(q.confining_stress)
       << " with lines lw 2 lc rgb 'black' title 'E_i fit to -eps_1 = "
       << q.fit_strain_end << ": E_i/|sigma_c| = " << q.stiffness_ratio << "'";
    gp << "\nset autoscale y\nset ylabel 'volumetric strain eps_v (dilation positive)'\n"
       << "plot 'curve_for_calibration.csv' using (-$1):3 with lines lw 2 title 'DEM'";
    if (calibration_available())
      gp << ", 'material_point_biaxial.csv' using (-$1):3 with lines lw 2 dt 2 title "
            "'material point, plane strain (same test)', "
            "'material_point_triaxial.csv' using (-$1):3 with lines lw 1 dt 3 title "
            "'material point, triaxial compression'";
    gp << "\nunset multiplot\n";
    AtomicFile cc(dir + "/curve_for_calibration.csv");
    cc << "eps_axial,eps_lateral,eps_vol,sigma_axial_kPa,sigma_lateral_kPa\n"
       << std::setprecision(8);
    for (const auto& p : curve)
      cc << p.eps_axial << ',' << p.eps_lateral << ',' << p.eps_vol << ','
         << p.sigma_axial << ',' << p.sigma_lateral << '\n';
    cc.close();
    gp.close();
    if (run_gnuplot(dir, "dem_vs_hypoplastic.gp"))
      report << "wrote dem_vs_hypoplastic.png\n";
    else
      report << "gnuplot not available: dem_vs_hypoplastic.gp written, no PNG\n";
  }
  return report.str();
}
} // namespace cosserat::dem
