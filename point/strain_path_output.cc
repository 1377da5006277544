#include "point/strain_path_output.h"

#include "common/plot.h"
#include "common/run_directory.h"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace cosserat::point
{
std::string csv_header(const std::vector<std::string>& internal_names)
{
  std::string internal;
  for (const auto& name : internal_names)
    internal += "," + name;
  std::string stresses;
  for (const char* name : material::stress_component_names())
    stresses += std::string(name) + ",";
  return "step,stage,eps11,eps22,eps33,gamma12,rot12,kappa1,kappa2," + stresses +
         "void_ratio,eps_axial,eps_vol,sigma_1,sigma_3,p,q,stress_ratio,substeps,"
         "iterations" +
         internal;
}

void write_csv(const std::vector<ResponseRow>& rows, const std::string& path,
               const std::vector<std::string>& internal_names)
{
  std::ostringstream out;
  out << csv_header(internal_names) << '\n' << std::setprecision(10);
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
        << d.stress_ratio << ',' << r.substeps << ',' << r.iterations;
    for (std::size_t k = 0; k < internal_names.size(); ++k)
      out << ',' << (k < r.state.internal.size() ? r.state.internal[k] : 0.0);
    out << '\n';
  }
  write_file_atomically(path, out.str());
}

bool plot_stress_ratio_and_volume(const std::string& csv_path,
                                  const std::string& png_path, const std::string& title,
                                  bool shear_test)
{
  // columns: 6 gamma12, 18 eps_axial, 19 eps_vol, 24 stress_ratio
  const std::string x = shear_test ? "(100*$6)" : "(-100*$18)";
  const std::string x_label =
      shear_test ? "shear strain gamma_12 [%]" : "axial strain -eps_1 [%] (compression)";
  plot::Figure f;
  f.title = title;
  f.panels = {{x_label, "stress ratio sigma_1/sigma_3 [-]", {{x, "24", "", false}}},
              {x_label,
               "volumetric strain eps_v [%] (dilation positive)",
               {{x, "(100*$19)", "#c0392b", false}}}};
  const std::string script = png_path.substr(0, png_path.rfind('.')) + ".gp";
  return plot::draw(f, csv_path, png_path, script).empty();
}
} // namespace cosserat::point
