// The biaxial test of seed §6.2 and Fig. 6.3: a 25 x 100 mm specimen with a
// zone of soft elements, isotropic stress 100 kPa, the top moved down at a
// constant rate, the sides under constant pressure.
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

class BiaxialTest : public Problem
{
public:
  void declare_parameters(ParameterHandler& prm) const override
  {
    prm.declare_entry("Width", "25", Patterns::Double(), "Specimen width [mm], > 0.");
    prm.declare_entry("Height", "100", Patterns::Double(), "Specimen height [mm], > 0.");
    prm.declare_entry(
        "Mesh size", "0.5", Patterns::Double(),
        "Edge length h of the square cells [mm], > 0; width, height and the "
        "soft zone must be multiples of it.");
    prm.declare_entry("Soft zone size", "12.5", Patterns::Double(),
                      "Edge of the square zone of soft elements [mm], >= 0 (0: none).");
    prm.declare_entry(
        "Soft zone x", "0", Patterns::Double(),
        "x of the lower-left corner of the soft zone [mm] (0: at the left edge).");
    prm.declare_entry("Soft zone y", "10", Patterns::Double(),
                      "y of the lower-left corner of the soft zone [mm].");
    prm.declare_entry("Confining pressure", "100", Patterns::Double(),
                      "Initial isotropic pressure and lateral pressure [kPa], > 0 "
                      "(compression positive here, as a pressure).");
    prm.declare_entry(
        "Axial strain", "-0.05", Patterns::Double(),
        "Target axial strain of the top displacement over the height [-], < 0 "
        "(compression negative).");
    prm.declare_entry(
        "Platens", "smooth", Patterns::Selection("smooth|rough"),
        "smooth: top and bottom free to slide (u1 free, the middle bottom node "
        "fixed); "
        "rough: u1 = 0 on top and bottom.");
  }

  void parse_parameters(ParameterHandler& prm) override
  {
    W = prm.get_double("Width");
    H = prm.get_double("Height");
    h = prm.get_double("Mesh size");
    soft_size = prm.get_double("Soft zone size");
    soft_x = prm.get_double("Soft zone x");
    soft_y = prm.get_double("Soft zone y");
    p = prm.get_double("Confining pressure");
    eps = prm.get_double("Axial strain");
    rough = prm.get("Platens") == "rough";
    const std::string s = "Biaxial test/";
    require_positive(s + "Width", W);
    require_positive(s + "Height", H);
    require_positive(s + "Mesh size", h);
    require_positive(s + "Confining pressure", p);
    require_finite(s + "Axial strain", eps);
    if (!(eps < 0))
      throw_bad_entry(s + "Axial strain", prm.get("Axial strain"),
                      "negative (compression is negative)");
    if (eps <= -0.5)
      throw_bad_entry(s + "Axial strain", prm.get("Axial strain"), "> -0.5");
    auto multiple = [&](const std::string& name, double x)
    {
      require_multiple_of_mesh_size(s + name, prm.get(name), x, h, prm.get("Mesh size"),
                                    0);
    };
    multiple("Width", W);
    multiple("Height", H);
    require_finite(s + "Soft zone size", soft_size);
    if (soft_size < 0)
      throw_bad_entry(s + "Soft zone size", prm.get("Soft zone size"), ">= 0");
    if (soft_size > 0) // Soft zone size = 0: no soft zone, its place is not used
    {
      multiple("Soft zone size", soft_size);
      multiple("Soft zone x", soft_x);
      multiple("Soft zone y", soft_y);
    }
    if (soft_size > 0 && (soft_x < 0 || soft_y < 0 || soft_x + soft_size > W + 1e-12 ||
                          soft_y + soft_size > H + 1e-12))
      throw_bad_entry(s + "Soft zone x", prm.get("Soft zone x"),
                      "such that the soft zone lies inside the specimen");
  }

  /// The bottom node whose u1 is fixed with smooth platens: the middle one,
  /// or the one left of the middle when width/h is odd.
  double fixed_node_x() const { return std::floor(0.5 * std::round(W / h)) * h; }

  std::array<unsigned int, 3> layout() const { return coarse_layout(W, H, h); }

  void
  make_coarse_grid(dealii::parallel::distributed::Triangulation<2>& tria) const override
  {
    const auto layout = this->layout();
    dealii::GridGenerator::subdivided_hyper_rectangle(tria, {layout[0], layout[1]},
                                                      dealii::Point<2>(0, 0),
                                                      dealii::Point<2>(W, H), true);
  }

  double estimated_cells() const override { return (W / h) * (H / h); }
  std::string mesh_size_entry() const override { return "Biaxial test/Mesh size"; }
  unsigned int n_global_refinements() const override { return layout()[2]; }

  unsigned int material_id(const dealii::Point<2>& c) const override
  {
    const bool soft = soft_size > 0 && c[0] > soft_x && c[0] < soft_x + soft_size &&
                      c[1] > soft_y && c[1] < soft_y + soft_size;
    return soft ? 1 : 0;
  }

  std::vector<std::string> material_sections() const override
  {
    return {"Material normal", "Material soft"};
  }

  material::State initial_state(const dealii::Point<2>&, unsigned int) const override
  {
    material::State s;
    s.stress = {{-p, -p, -p, 0.0, 0.0}};
    return s;
  }

  std::vector<DirichletCondition> dirichlet_conditions() const override
  {
    std::vector<DirichletCondition> d;
    auto zero = [](const dealii::Point<2>&, double) { return 0.0; };
    d.push_back({false, bottom, {}, u2, zero});
    const double target = eps * H;
    d.push_back({false, top, {}, u2, [target](const dealii::Point<2>&, double lambda) {
                   return lambda * target;
                 }});
    if (rough)
    {
      d.push_back({false, bottom, {}, u1, zero});
      d.push_back({false, top, {}, u1, zero});
    }
    else
      d.push_back({true, 0, dealii::Point<2>(fixed_node_x(), 0.0), u1, zero});
    return d;
  }

  std::vector<PressureCondition> pressure_conditions() const override
  {
    const double pressure = p;
    auto constant = [pressure](double) { return pressure; };
    return {{left, constant}, {right, constant}};
  }

  std::vector<Measure> measures() const override
  {
    return {{"eps_axial", "-", "axial strain, top displacement over the height"},
            {"sigma_1", "kPa", "axial stress, top reaction over the current mean width"},
            {"sigma_3", "kPa", "lateral stress, minus the confining pressure"},
            {"eps_vol", "-", "volumetric strain from the current area"},
            {"force_top", "kPa*mm", "top reaction (N per m of thickness)"},
            {"stress_ratio", "-", "sigma_1 / sigma_3"},
            {"lambda", "-", "load factor"}};
  }

  std::vector<double> measure(const ResponseData& r) const override
  {
    const double eps_axial = r.lambda * eps;
    const double force = r.reactions.count({top, u2}) ? r.reactions.at({top, u2}) : 0.0;
    const double current_height = H * (1.0 + eps_axial);
    const double mean_width = r.area / current_height;
    const double sigma_1 = force / mean_width;
    const double sigma_3 = -p;
    const double eps_vol = (r.area - r.initial_area) / r.initial_area;
    return {eps_axial, sigma_1, sigma_3, eps_vol, force, sigma_1 / sigma_3, r.lambda};
  }

  std::string progress_text(double lambda) const override
  {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(5);
    s << "eps1 = " << lambda * eps;
    return s.str();
  }

  plot::Figure response_figure() const override
  {
    plot::Figure f;
    f.title = "biaxial test";
    f.panels = {{"axial strain -eps_1 [%]",
                 "stress ratio sigma_1/sigma_3 [-]",
                 {{"(-100*$2)", "7"}}},
                {"axial strain -eps_1 [%]",
                 "volumetric strain eps_v [%] (dilation positive)",
                 {{"(-100*$2)", "(100*$5)", "#c0392b"}}}};
    return f;
  }

private:
  double W = 25, H = 100, h = 0.5, soft_size = 12.5, soft_x = 0, soft_y = 10, p = 100;
  double eps = -0.05;
  bool rough = false;
};
} // namespace
} // namespace cosserat::problems

COSSERAT_REGISTER_PROBLEM(biaxial,
                          {"biaxial", "Biaxial test of seed section 6.2 (Fig. 6.3)",
                           "Biaxial test", [] {
                             return std::make_unique<cosserat::problems::BiaxialTest>();
                           }})
