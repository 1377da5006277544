// Simple shear under a rigid plate, seed section 6.5 (Figs. 6.17-6.20): the
// bottom is fixed, the top moves horizontally by U = lambda * gamma * H, the
// two sides turn as rigid lines (u1 = U y / H), and the top nodes share one
// vertical displacement under a constant normal force. Zero couple traction
// on every boundary.
#include "common/input_error.h"
#include "problems/problem.h"
#include "problems/rectangle.h"

#include <deal.II/base/patterns.h>
#include <deal.II/grid/grid_generator.h>

#include <array>
#include <cmath>
#include <sstream>

namespace cosserat::problems
{
namespace
{
using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

class SimpleShear : public Problem
{
public:
  void declare_parameters(ParameterHandler& prm) const override
  {
    prm.declare_entry("Length", "80", Patterns::Double(), "Sample length L [mm], > 0.");
    prm.declare_entry("Height", "40", Patterns::Double(), "Sample height H [mm], > 0.");
    prm.declare_entry("Mesh size", "1", Patterns::Double(),
                      "Edge length h of the square cells [mm], > 0; length and height "
                      "must be multiples of it.");
    prm.declare_entry("Shear strain", "0.1", Patterns::Double(),
                      "Target of U/H [-], U the horizontal displacement of the top; "
                      "its sign is the direction, != 0.");
    prm.declare_entry("Initial pressure", "100", Patterns::Double(),
                      "Initial isotropic pressure [kPa], > 0 (compression positive).");
    prm.declare_entry("Normal pressure", "100", Patterns::Double(),
                      "Pressure of the rigid top plate, held constant [kPa], > 0: the "
                      "normal force is this times the length.");
  }

  void parse_parameters(ParameterHandler& prm) override
  {
    const std::string s = "Simple shear/";
    L = prm.get_double("Length");
    H = prm.get_double("Height");
    h = prm.get_double("Mesh size");
    gamma = prm.get_double("Shear strain");
    p0 = prm.get_double("Initial pressure");
    p = prm.get_double("Normal pressure");
    require_positive(s + "Length", L);
    require_positive(s + "Height", H);
    require_positive(s + "Mesh size", h);
    require_positive(s + "Initial pressure", p0);
    require_positive(s + "Normal pressure", p);
    require_finite(s + "Shear strain", gamma);
    if (gamma == 0)
      throw_bad_entry(s + "Shear strain", prm.get("Shear strain"), "non-zero");
    if (std::abs(gamma) > 1)
      throw_bad_entry(s + "Shear strain", prm.get("Shear strain"), "in [-1, 1]");
    for (auto [name, x] : {std::pair{"Length", L}, {"Height", H}})
      require_multiple_of_mesh_size(s + name, prm.get(name), x, h, prm.get("Mesh size"));
  }

  std::array<unsigned int, 3> layout() const { return coarse_layout(L, H, h); }

  void
  make_coarse_grid(dealii::parallel::distributed::Triangulation<2>& tria) const override
  {
    const auto layout = this->layout();
    dealii::GridGenerator::subdivided_hyper_rectangle(tria, {layout[0], layout[1]},
                                                      dealii::Point<2>(0, 0),
                                                      dealii::Point<2>(L, H), true);
  }
  double estimated_cells() const override { return (L / h) * (H / h); }
  std::string mesh_size_entry() const override { return "Simple shear/Mesh size"; }
  unsigned int n_global_refinements() const override { return layout()[2]; }

  std::vector<std::string> material_sections() const override { return {"Material"}; }

  material::State initial_state(const dealii::Point<2>&, unsigned int) const override
  {
    material::State s;
    s.stress = {{-p0, -p0, -p0, 0.0, 0.0}};
    return s;
  }

  std::vector<DirichletCondition> dirichlet_conditions() const override
  {
    auto zero = [](const dealii::Point<2>&, double) { return 0.0; };
    const double U = gamma * H, height = H;
    auto rigid_line = [U, height](const dealii::Point<2>& x, double l)
    { return l * U * x[1] / height; };
    return {{false, bottom, {}, u1, zero},
            {false, bottom, {}, u2, zero},
            {false, top, {}, u1, rigid_line},
            {false, left, {}, u1, rigid_line},
            {false, right, {}, u1, rigid_line}};
  }

  std::vector<PressureCondition> pressure_conditions() const override
  {
    const double pressure = p;
    return {{top, [pressure](double) { return pressure; }}};
  }

  std::vector<TieCondition> tie_conditions() const override { return {{top, u2}}; }

  std::vector<Measure> measures() const override
  {
    return {{"shear_strain", "-", "U/H, the plate's prescribed displacement over H"},
            {"shear_force", "kPa*mm", "horizontal plate reaction (N per m)"},
            {"shear_stress", "kPa", "shear force over the plate length"},
            {"normal_stress", "kPa", "vertical plate reaction over the plate length"},
            {"vertical_strain", "-", "plate displacement over H"}};
  }

  std::vector<double> measure(const ResponseData& r) const override
  {
    auto get = [&r](const auto& map, unsigned int c) {
      return map.count({top, c}) ? map.at({top, c}) : 0.0;
    };
    const double force = get(r.reactions, u1);
    return {r.lambda * gamma, force, force / L, get(r.reactions, u2) / L,
            get(r.mean_values, u2) / H};
  }

  std::string progress_text(double lambda) const override
  {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(5);
    s << "gamma = " << lambda * gamma;
    return s.str();
  }

  plot::Figure response_figure() const override
  {
    plot::Figure f;
    f.title = "simple shear under a rigid plate";
    f.height = 1200;
    f.panels = {
        {"shear strain U/H [%]", "shear force on the plate [N/m]", {{"(100*$2)", "3"}}},
        {"shear strain U/H [%]", "shear stress [kPa]", {{"(100*$2)", "4", "#27ae60"}}},
        {"shear strain U/H [%]",
         "vertical strain [%] (dilation positive)",
         {{"(100*$2)", "(100*$6)", "#c0392b"}}}};
    return f;
  }

private:
  double L = 80, H = 40, h = 1, gamma = 0.1, p0 = 100, p = 100;
};
} // namespace
} // namespace cosserat::problems

COSSERAT_REGISTER_PROBLEM(simple_shear,
                          {"simple shear",
                           "Simple shear under a rigid plate, seed section 6.5 (Figs. "
                           "6.17-6.20)",
                           "Simple shear", [] {
                             return std::make_unique<cosserat::problems::SimpleShear>();
                           }})
