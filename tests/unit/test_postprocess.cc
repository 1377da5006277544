// The per-step postprocessors on synthetic fields: the localization monitor
// on a resolved band, an under-resolved band and a one-cell column, and the
// set's checkpoint round trip.
#include "material/elastic_law.h"
#include "postprocess/postprocessor.h"

#include <deal.II/base/function.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/numerics/vector_tools.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

namespace
{
using namespace cosserat;
using namespace dealii;

/// A rectangle with nothing but a name for its material.
class Block : public problems::Problem
{
public:
  void declare_parameters(ParameterHandler&) const override {}
  void parse_parameters(ParameterHandler&) override {}
  void make_coarse_grid(parallel::distributed::Triangulation<2>&) const override {}
  std::vector<std::string> material_sections() const override { return {"Material"}; }
  material::State initial_state(const Point<2>&, unsigned int) const override
  {
    return {};
  }
  std::vector<problems::DirichletCondition> dirichlet_conditions() const override
  {
    return {};
  }
  std::vector<problems::PressureCondition> pressure_conditions() const override
  {
    return {};
  }
  std::vector<problems::Measure> measures() const override { return {}; }
  std::vector<double> measure(const problems::ResponseData&) const override { return {}; }
  std::string progress_text(double) const override { return ""; }
  plot::Figure response_figure() const override { return {}; }
  std::string mesh_size_entry() const override { return "Block/Mesh size"; }
};

/// A view of a 20 x 20 mm block of h = 0.5 mm cells whose last increment is
/// a vertical slip u2(x): a synthetic shear band.
class SyntheticView : public postprocess::SimulationView
{
public:
  explicit SyntheticView(const std::string& dir)
      : directory(dir), tria(MPI_COMM_WORLD), fe(FE_Q<2>(1), 2, FE_Q<2>(1), 1),
        dofs(tria), gauss(2), elastic(material::ElasticConstants{5000, 10000, 5000}, 1.0)
  {
    GridGenerator::subdivided_hyper_rectangle(tria, {40, 40}, Point<2>(0, 0),
                                              Point<2>(20, 20));
    dofs.distribute_dofs(fe);
    IndexSet relevant;
    DoFTools::extract_locally_relevant_dofs(dofs, relevant);
    u.reinit(dofs.locally_owned_dofs(), relevant, MPI_COMM_WORLD);
    du.reinit(dofs.locally_owned_dofs(), MPI_COMM_WORLD);
  }

  /// Set the increment to u2 = f(x), u1 = omega = 0.
  void set_slip(const std::function<double(double)>& f)
  {
    class Slip : public Function<2>
    {
    public:
      explicit Slip(std::function<double(double)> f) : Function<2>(3), f(std::move(f)) {}
      double value(const Point<2>& p, unsigned int c) const override
      {
        return c == 1 ? f(p[0]) : 0.0;
      }
      std::function<double(double)> f;
    };
    VectorTools::interpolate(dofs, Slip(f), du);
    ++stats.step;
  }

  MPI_Comm mpi_communicator() const override { return MPI_COMM_WORLD; }
  const problems::Problem& problem() const override { return block; }
  const std::string& output_directory() const override { return directory; }
  bool plots_wanted() const override { return false; }
  const parallel::distributed::Triangulation<2>& triangulation() const override
  {
    return tria;
  }
  const DoFHandler<2>& dof_handler() const override { return dofs; }
  const Quadrature<2>& quadrature() const override { return gauss; }
  const TrilinosWrappers::MPI::Vector& solution() const override { return u; }
  const TrilinosWrappers::MPI::Vector& last_increment() const override { return du; }
  std::vector<std::shared_ptr<const element::PointHistory>>
  point_history(const Triangulation<2>::cell_iterator&) const override
  {
    return {};
  }
  unsigned int n_materials() const override { return 1; }
  const material::MaterialLaw& law(unsigned int) const override { return elastic; }
  bool bbar() const override { return true; }
  const postprocess::StepStatistics& statistics() const override { return stats; }
  const problems::ResponseData& response() const override { return data; }

private:
  std::string directory;
  parallel::distributed::Triangulation<2> tria;
  FESystem<2> fe;
  DoFHandler<2> dofs;
  QGauss<2> gauss;
  material::MicropolarElasticLaw elastic;
  TrilinosWrappers::MPI::Vector u, du;
  Block block;
  postprocess::StepStatistics stats;
  problems::ResponseData data;
};

/// The monitor's last row of localization.csv, by column name.
std::map<std::string, double> last_row(const std::string& dir)
{
  std::ifstream in(dir + "/localization.csv");
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line))
    last = line;
  std::map<std::string, double> row;
  std::stringstream h(header), v(last);
  std::string name, value;
  while (std::getline(h, name, ',') && std::getline(v, value, ','))
    row[name] = std::stod(value);
  return row;
}

struct Monitor : ::testing::Test
{
  std::string dir = (std::filesystem::temp_directory_path() /
                     ("cosserat_monitor_" + std::to_string(::getpid())))
                        .string();
  void SetUp() override { std::filesystem::create_directories(dir); }
  void TearDown() override { std::filesystem::remove_all(dir); }
};

TEST_F(Monitor, ABandOfEightCellsIsResolvedAndMeasured)
{
  SyntheticView view(dir);
  postprocess::PostprocessorSet set;
  set.select({"localization monitor"});
  set.initialize(view);
  // gamma = u2,1 = sech^2((x - 10)/w) / 2w: FWHM = 1.763 w
  const double w = 4.0 / 1.763; // FWHM 4 mm = 8 cells
  view.set_slip([w](double x) { return 1e-3 * 0.5 * (1 + std::tanh((x - 10) / w)); });
  postprocess::Messages m;
  set.execute(view, m);
  const auto row = last_row(dir);
  EXPECT_EQ(row.at("resolved"), 1);
  EXPECT_TRUE(m.warnings.empty());
  // the half-maximum zone of the cell averages: 8 cells, vertical
  EXPECT_NEAR(row.at("band_width"), 4.0, 0.5);
  EXPECT_NEAR(row.at("band_angle"), 90.0, 1e-6);
  EXPECT_NEAR(row.at("band_x"), 10.0, 1e-6);
  EXPECT_LT(row.at("max_contrast"), 1.5);
  // the cell fields for the field output
  ASSERT_EQ(m.cell_fields.size(), 3u);
  EXPECT_EQ(m.cell_fields[0].first, "strain_increment");
}

TEST_F(Monitor, ABandOfTwoCellsIsReportedWithTheEntriesThatResolveIt)
{
  SyntheticView view(dir);
  postprocess::PostprocessorSet set;
  set.select({"localization monitor"});
  set.initialize(view);
  const double w = 1.0 / 1.763; // FWHM 1 mm = 2 cells
  view.set_slip([w](double x) { return 1e-3 * 0.5 * (1 + std::tanh((x - 10) / w)); });
  postprocess::Messages m;
  set.execute(view, m);
  const auto row = last_row(dir);
  EXPECT_EQ(row.at("resolved"), 0);
  EXPECT_LT(row.at("narrowest_cells_across"), 4.0);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("Block/Mesh size"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[0].find("Material/Internal length"), std::string::npos);
  EXPECT_NE(m.warnings[0].find("step 1"), std::string::npos);
  // the flagged cells lie in the band
  const auto& flagged = m.cell_fields[2].second;
  unsigned int in_band = 0, elsewhere = 0;
  for (const auto& cell : view.triangulation().active_cell_iterators())
    if (flagged[cell->active_cell_index()] > 0)
      (std::abs(cell->center()[0] - 10) < 1 ? in_band : elsewhere)++;
  EXPECT_GT(in_band, 40u);
  EXPECT_EQ(elsewhere, 0u);
  // the same state in the next step: no second warning (one per episode)
  view.set_slip([w](double x) { return 1e-3 * 0.5 * (1 + std::tanh((x - 10) / w)); });
  postprocess::Messages again;
  set.execute(view, again);
  EXPECT_TRUE(again.warnings.empty());
}

TEST_F(Monitor, AOneCellColumnIsCaughtByTheNeighbourContrast)
{
  SyntheticView view(dir);
  postprocess::PostprocessorSet set;
  set.select({"localization monitor"});
  set.initialize(view);
  // the slip of a smooth band of 8 cells plus a jump across one column
  const double w = 4.0 / 1.763;
  view.set_slip(
      [w](double x)
      {
        const double jump = std::min(std::max((x - 5.0) / 0.5, 0.0), 1.0);
        return 1e-3 * 0.5 * (1 + std::tanh((x - 10) / w)) + 2e-3 * jump;
      });
  postprocess::Messages m;
  set.execute(view, m);
  const auto row = last_row(dir);
  EXPECT_EQ(row.at("resolved"), 0);
  EXPECT_GT(row.at("max_contrast"), 5.0);
  EXPECT_NEAR(row.at("x_contrast"), 5.25, 1e-9);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("deforms"), std::string::npos) << m.warnings[0];
}

TEST_F(Monitor, TheSetRestoresItsStateFromACheckpoint)
{
  SyntheticView view(dir);
  postprocess::PostprocessorSet set;
  set.select({"localization monitor", "steps table"});
  set.initialize(view);
  const double w = 1.0 / 1.763;
  view.set_slip([w](double x) { return 1e-3 * 0.5 * (1 + std::tanh((x - 10) / w)); });
  postprocess::Messages m;
  set.execute(view, m);
  std::ostringstream saved;
  set.save(saved);
  postprocess::PostprocessorSet restored;
  restored.select({"steps table", "localization monitor"});
  std::istringstream in(saved.str());
  restored.load(in);
  EXPECT_EQ(restored.summary(), set.summary());
  // a checkpoint of another list is refused
  postprocess::PostprocessorSet other;
  other.select({"steps table"});
  std::istringstream again(saved.str());
  EXPECT_THROW(other.load(again), std::runtime_error);
}
} // namespace

int main(int argc, char** argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
