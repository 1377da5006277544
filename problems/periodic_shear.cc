// Periodic shear of seed section 6.4 (Figs. 6.13-6.15): an infinitely long
// layer, represented by one column of cells whose left and right sides are
// periodic in u1, u2 and omega. The bottom is fixed, the top moves
// horizontally by U = lambda * gamma * H and is free to move vertically
// under a constant normal pressure.
#include "common/input_error.h"
#include "problems/problem.h"
#include "problems/rectangle.h"

#include <deal.II/base/patterns.h>
#include <deal.II/grid/grid_generator.h>

#include <cmath>
#include <sstream>

namespace cosserat::problems
{
namespace
{
using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

class PeriodicShear : public Problem
{
public:
  void declare_parameters(ParameterHandler& prm) const override
  {
    prm.declare_entry("Height", "20", Patterns::Double(), "Layer height H [mm], > 0.");
    prm.declare_entry("Width", "0", Patterns::Double(),
                      "Width of the periodic cell [mm], >= 0; 0: one cell (the mesh "
                      "size), enough because every column repeats the first.");
    prm.declare_entry("Mesh size", "0.1", Patterns::Double(),
                      "Edge length h of the square cells [mm], > 0; height and width "
                      "must be multiples of it.");
    prm.declare_entry("Shear strain", "0.2", Patterns::Double(),
                      "Target of U/H [-], U the horizontal displacement of the top "
                      "relative to the bottom; its sign is the direction, != 0.");
    prm.declare_entry("Normal pressure", "100", Patterns::Double(),
                      "Normal pressure on the top, held constant, and the initial "
                      "isotropic pressure [kPa], > 0 (compression positive).");
    prm.declare_entry("Boundary rotation", "fixed", Patterns::Selection("fixed|free"),
                      "fixed: omega = 0 on top and bottom; free: zero couple traction "
                      "there.");
  }

  void parse_parameters(ParameterHandler& prm) override
  {
    const std::string s = "Periodic shear/";
    H = prm.get_double("Height");
    h = prm.get_double("Mesh size");
    W = prm.get_double("Width");
    gamma = prm.get_double("Shear strain");
    p = prm.get_double("Normal pressure");
    fixed_rotation = prm.get("Boundary rotation") == "fixed";
    require_positive(s + "Height", H);
    require_positive(s + "Mesh size", h);
    require_positive(s + "Normal pressure", p);
    require_finite(s + "Width", W);
    require_finite(s + "Shear strain", gamma);
    if (W < 0)
      throw_bad_entry(s + "Width", prm.get("Width"), ">= 0 (0: one cell)");
    if (W == 0)
      W = h;
    if (gamma == 0)
      throw_bad_entry(s + "Shear strain", prm.get("Shear strain"), "non-zero");
    if (std::abs(gamma) > 2)
      throw_bad_entry(s + "Shear strain", prm.get("Shear strain"), "in [-2, 2]");
    for (auto [name, x] : {std::pair{"Height", H}, {"Width", W}})
      require_multiple_of_mesh_size(s + name, prm.get(name), x, h, prm.get("Mesh size"));
  }

  void
  make_coarse_grid(dealii::parallel::distributed::Triangulation<2>& tria) const override
  {
    const auto nx = static_cast<unsigned int>(std::lround(W / h));
    const auto ny = static_cast<unsigned int>(std::lround(H / h));
    dealii::GridGenerator::subdivided_hyper_rectangle(
        tria, {nx, ny}, dealii::Point<2>(0, 0), dealii::Point<2>(W, H), true);
  }

  double estimated_cells() const override
  {
    return std::round(W / h) * std::round(H / h);
  }
  std::string mesh_size_entry() const override { return "Periodic shear/Mesh size"; }
  std::vector<std::string> material_sections() const override { return {"Material"}; }

  material::State initial_state(const dealii::Point<2>&, unsigned int) const override
  {
    material::State s;
    s.stress = {{-p, -p, -p, 0.0, 0.0}};
    return s;
  }

  std::vector<DirichletCondition> dirichlet_conditions() const override
  {
    auto zero = [](const dealii::Point<2>&, double) { return 0.0; };
    const double U = gamma * H;
    std::vector<DirichletCondition> d = {
        {false, bottom, {}, u1, zero},
        {false, bottom, {}, u2, zero},
        {false, top, {}, u1, [U](const dealii::Point<2>&, double l) { return l * U; }}};
    if (fixed_rotation)
    {
      d.push_back({false, bottom, {}, omega, zero});
      d.push_back({false, top, {}, omega, zero});
    }
    return d;
  }

  std::vector<PressureCondition> pressure_conditions() const override
  {
    const double pressure = p;
    return {{top, [pressure](double) { return pressure; }}};
  }

  std::vector<PeriodicCondition> periodic_conditions() const override
  {
    return {{left, right, 0, nullptr}};
  }

  ProfileRequest profile() const override { return {true, left, 1}; }

  std::vector<Measure> measures() const override
  {
    return {{"shear_strain", "-", "U/H, the prescribed shear"},
            {"shear_stress", "kPa", "horizontal top reaction per unit width"},
            {"normal_stress", "kPa", "vertical top reaction per unit width"},
            {"vertical_strain", "-", "mean vertical top displacement over H"}};
  }

  std::vector<double> measure(const ResponseData& r) const override
  {
    auto get = [&r](const auto& map, unsigned int c) {
      return map.count({top, c}) ? map.at({top, c}) : 0.0;
    };
    return {r.lambda * gamma, get(r.reactions, u1) / W, get(r.reactions, u2) / W,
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
    f.title = "periodic shear";
    f.panels = {{"shear strain U/H [%]",
                 "shear stress / normal stress [-]",
                 {{"(100*$2)", "(-$3/$4)"}}},
                {"shear strain U/H [%]",
                 "vertical strain [%] (dilation positive)",
                 {{"(100*$2)", "(100*$5)", "#c0392b"}}}};
    return f;
  }

  plot::Figure profile_figure() const override
  {
    plot::Figure f;
    f.title = "periodic shear: profile along the layer height";
    f.width = 1000;
    f.height = 700;
    f.side_by_side = true;
    f.panels = {
        {"Cosserat rotation omega [rad]", "y [mm]", {{"4", "1", "", false}}},
        {"horizontal displacement u1 [mm]", "y [mm]", {{"2", "1", "#c0392b", false}}}};
    return f;
  }

private:
  double H = 20, W = 0.1, h = 0.1, gamma = 0.2, p = 100;
  bool fixed_rotation = true;
};
} // namespace
} // namespace cosserat::problems

COSSERAT_REGISTER_PROBLEM(periodic_shear,
                          {"periodic shear",
                           "Periodic shear of an infinite layer, seed section 6.4 "
                           "(Figs. 6.13-6.15)",
                           "Periodic shear", [] {
                             return std::make_unique<cosserat::problems::PeriodicShear>();
                           }})
