#include "point/strain_path_output.h"

#include "common/run_directory.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace cosserat::point
{
std::string csv_header()
{
  return "step,stage,eps11,eps22,eps33,gamma12,rot12,kappa1,kappa2,"
         "T11,T22,T33,T12,T21,M31,M32,void_ratio,"
         "eps_axial,eps_vol,sigma_1,sigma_3,p,q,stress_ratio,substeps,iterations";
}

void write_csv(const std::vector<ResponseRow>& rows, const std::string& path)
{
  std::ostringstream out;
  out << csv_header() << '\n' << std::setprecision(10);
  for (const auto& r : rows)
  {
    const auto d = derived_quantities(r);
    out << r.step << ',' << r.stage;
    for (double x : r.strain)
      out << ',' << x;
    for (double x : r.state.stress)
      out << ',' << x;
    for (double x : r.state.couple_stress)
      out << ',' << x;
    out << ',' << r.state.void_ratio << ',' << d.eps_axial << ',' << d.eps_vol << ','
        << d.sigma_1 << ',' << d.sigma_3 << ',' << d.p << ',' << d.q << ','
        << d.stress_ratio << ',' << r.substeps << ',' << r.iterations << '\n';
  }
  write_file_atomically(path, out.str());
}

bool plot_stress_ratio_and_volume(const std::string& csv_path,
                                  const std::string& png_path, const std::string& title,
                                  bool shear_test)
{
  const std::string script = png_path.substr(0, png_path.rfind('.')) + ".gp";
  {
    std::ofstream gp(script);
    // columns: 6 gamma12, 18 eps_axial, 19 eps_vol, 24 stress_ratio
    const std::string x = shear_test ? "(100*$6)" : "(-100*$18)";
    const std::string xlabel = shear_test ? "shear strain gamma_12 [%]"
                                          : "axial strain -eps_1 [%] (compression)";
    gp << "set datafile separator ','\n"
       << "set terminal pngcairo size 900,900 font ',11'\n"
       << "set output '" << png_path << "'\n"
       << "set multiplot layout 2,1 title '" << title << "'\n"
       << "set grid\nset key off\n"
       << "set xlabel '" << xlabel << "'\n"
       << "set ylabel 'stress ratio sigma_1/sigma_3 [-]'\n"
       << "plot '" << csv_path << "' every ::1 using " << x << ":24 with lines lw 2\n"
       << "set ylabel 'volumetric strain eps_v [%] (dilation positive)'\n"
       << "plot '" << csv_path << "' every ::1 using " << x
       << ":(100*$19) with lines lw 2 lc rgb '#c0392b'\n"
       << "unset multiplot\n";
  }
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    return false;
  const std::string cmd = "gnuplot '" + script + "' 2>/dev/null";
  return std::system(cmd.c_str()) == 0;
}
} // namespace cosserat::point
