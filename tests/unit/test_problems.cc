// The boundary-value problems of seed sections 6.3-6.5: periodic shear of an
// elastic layer against the closed-form solution of docs/theory.md, simple
// shear under a rigid plate, and the initial void-ratio field.
#include "apps/fe_command_line.h"
#include "common/input_error.h"
#include "postprocess/field_queries.h"
#include "problems/initial_state_file.h"
#include "solver/cosserat_solver.h"

#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace cosserat;
using namespace dealii;

namespace
{
/// The application read from @p text (a parameter file written to a
/// temporary folder) with @p overrides.
apps::Application read(const std::string& text, const std::vector<std::string>& overrides,
                       ParameterHandler& prm)
{
  // one folder per process: ctest runs the tests of this file side by side
  const std::string dir =
      testing::TempDir() + "/cosserat_problems_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/input.prm";
  std::ofstream(file) << text;
  apps::declare_application_parameters(prm);
  return apps::read_application(prm, file, overrides);
}

const char* elastic_layer = R"(
set Problem = periodic shear
subsection Periodic shear
  set Height = 10
  set Mesh size = 0.125
  set Shear strain = 0.01
  set Normal pressure = 100
end
subsection Linear solver
  set Type = direct
  set Direct solver = Amesos_Klu
end
subsection Newton
  set Force tolerance = 1e-12
  set Moment tolerance = 1e-12
end
subsection Material
  set Law = micropolar elastic
  set Internal length = 1
  subsection Micropolar elastic
    set Lame lambda = 5000
    set Shear modulus = 10000
    set Cosserat shear modulus = 5000
  end
end
)";

/// Closed form of docs/theory.md ("Periodic shear of an elastic layer"):
/// omega(y) = -tau/(2 mu) [1 - cosh(k (y - H/2)) / cosh(k H/2)],
/// k^2 = 4 mu mu_c / (l^2 (mu + mu_c)^2),
/// tau = U mu (mu + mu_c) / [H (mu + mu_c) - (2 mu_c / k) tanh(k H / 2)].
struct ElasticLayer
{
  double mu = 10000, mu_c = 5000, l = 1, H = 10, U = 0.1;
  double k() const { return 2 * std::sqrt(mu * mu_c) / (l * (mu + mu_c)); }
  double tau() const
  {
    return U * mu * (mu + mu_c) /
           (H * (mu + mu_c) - 2 * mu_c / k() * std::tanh(0.5 * k() * H));
  }
  double omega(double y) const
  {
    return -tau() / (2 * mu) *
           (1 - std::cosh(k() * (y - 0.5 * H)) / std::cosh(0.5 * k() * H));
  }
  double u1(double y) const
  {
    // u1' = (tau - 2 mu_c omega) / (mu + mu_c), integrated from 0
    const double a = -tau() / (2 * mu);
    const double integral_omega =
        a * (y - (std::sinh(k() * (y - 0.5 * H)) + std::sinh(0.5 * k() * H)) /
                     (k() * std::cosh(0.5 * k() * H)));
    return (tau() * y - 2 * mu_c * integral_omega) / (mu + mu_c);
  }
};
} // namespace

TEST(PeriodicShear, ElasticLayerWithFixedRotationMatchesTheClosedForm)
{
  ParameterHandler prm;
  auto app = read(elastic_layer, {}, prm);
  solver::CosseratSolver fe(MPI_COMM_WORLD, app.settings, *app.problem);
  fe.setup();
  const auto out = fe.solve_step(0.0, 1.0);
  ASSERT_TRUE(out.converged) << out.reason;
  fe.commit();
  const ElasticLayer exact;
  const auto rows = postprocess::boundary_profile(fe, 0, 1);
  ASSERT_EQ(rows.size(), 81u);
  double omega_max = 0, error_omega = 0, error_u1 = 0;
  for (const auto& r : rows)
  {
    omega_max = std::max(omega_max, std::abs(exact.omega(r[0])));
    error_omega = std::max(error_omega, std::abs(r[3] - exact.omega(r[0])));
    error_u1 = std::max(error_u1, std::abs(r[1] - exact.u1(r[0])));
    EXPECT_NEAR(r[2], 0.0, 1e-12); // the normal pressure equals the initial stress
  }
  // a boundary layer: omega is zero at the walls and near -tau/(2 mu) inside
  EXPECT_NEAR(rows.front()[3], 0.0, 1e-14);
  EXPECT_NEAR(rows.back()[3], 0.0, 1e-14);
  EXPECT_GT(omega_max, 0.95 * exact.tau() / (2 * exact.mu));
  EXPECT_LT(error_omega, 2e-3 * omega_max);
  EXPECT_LT(error_u1, 1e-3 * exact.U);
  // shear stress: the horizontal top reaction per unit width
  // shear_strain, shear_stress, normal_stress, vertical_strain
  const auto response = app.problem->measure(fe.response(1));
  EXPECT_NEAR(response[1], exact.tau(), 1e-3 * exact.tau());
  EXPECT_NEAR(response[2], -100.0, 1e-9);
  // and not the classical value mu gamma, which the boundary layer stiffens
  EXPECT_GT(response[1], 1.05 * exact.mu * exact.U / exact.H);
}

TEST(PeriodicShear, ElasticLayerWithFreeRotationIsHomogeneous)
{
  ParameterHandler prm;
  auto app = read(elastic_layer, {"Periodic shear/Boundary rotation=free"}, prm);
  solver::CosseratSolver fe(MPI_COMM_WORLD, app.settings, *app.problem);
  fe.setup();
  ASSERT_TRUE(fe.solve_step(0.0, 1.0).converged);
  fe.commit();
  const double gamma = 0.01;
  for (const auto& r : postprocess::boundary_profile(fe, 0, 1))
  {
    EXPECT_NEAR(r[1], gamma * r[0], 1e-8); // u1 linear
    EXPECT_NEAR(r[3], -0.5 * gamma, 1e-8); // omega = the continuum rotation
  }
  for (const auto& s : postprocess::local_states(fe))
  {
    EXPECT_NEAR(s.stress[3], 10000 * gamma, 1e-8);
    EXPECT_NEAR(s.couple_stress[1], 0.0, 1e-8);
  }
}

TEST(PeriodicShear, BadEntriesAreRefused)
{
  // the override and the entry the message must name
  for (const auto& [o, entry] :
       {std::pair<std::string, std::string>{"Periodic shear/Mesh size=0.3",
                                            "Periodic shear/Height"},
        {"Periodic shear/Shear strain=0", "Periodic shear/Shear strain"},
        {"Periodic shear/Normal pressure=-1", "Periodic shear/Normal pressure"}})
  {
    ParameterHandler prm;
    try
    {
      read(elastic_layer, {o}, prm);
      ADD_FAILURE() << o << " was accepted";
    }
    catch (const InputError& e)
    {
      EXPECT_NE(std::string(e.what()).find(entry), std::string::npos) << e.what();
    }
  }
}

namespace
{
const char* plate = R"(
set Problem = simple shear
subsection Simple shear
  set Length = 16
  set Height = 8
  set Mesh size = 1
  set Shear strain = 0.02
end
subsection Linear solver
  set Type = direct
  set Direct solver = Amesos_Klu
end
subsection Newton
  set Force tolerance = 1e-12
  set Moment tolerance = 1e-12
end
subsection Material
  set Law = micropolar hypoplastic
  set Internal length = 1
end
)";
} // namespace

TEST(SimpleShear, TheTopStaysFlatUnderAConstantNormalForce)
{
  ParameterHandler prm;
  auto app = read(plate, {}, prm);
  solver::CosseratSolver fe(MPI_COMM_WORLD, app.settings, *app.problem);
  fe.setup();
  double lambda = 0;
  std::vector<double> vertical;
  for (unsigned int step = 1; step <= 5; ++step)
  {
    const auto out = fe.solve_step(lambda, lambda + 0.2);
    ASSERT_TRUE(out.converged) << out.reason;
    fe.commit();
    lambda += 0.2;
    const auto top = postprocess::boundary_values(fe, 3, 1);
    ASSERT_FALSE(top.empty());
    const auto [lo, hi] = std::minmax_element(top.begin(), top.end());
    EXPECT_LT(*hi - *lo, 1e-14) << "step " << step; // one vertical displacement
    const auto row = app.problem->measure(fe.response(step));
    // shear_strain, shear_force, shear_stress, normal_stress, vertical_strain
    EXPECT_NEAR(row[3], -100.0, 1e-8) << "step " << step;
    EXPECT_NEAR(row[0], 0.02 * lambda, 1e-14);
    EXPECT_NEAR(row[2], row[1] / 16.0, 1e-12);
    EXPECT_GT(row[1], 0.0); // the plate resists the shear
    vertical.push_back(row[4]);
    EXPECT_NEAR(row[4], *lo / 8.0, 1e-14);
  }
  // psi = 10 deg by default: the sample first contracts
  EXPECT_LT(vertical.front(), 0.0);
  // the sides turn as rigid lines: u1 = U y / H
  const auto side = postprocess::boundary_profile(fe, 0, 1);
  for (const auto& r : side)
    EXPECT_NEAR(r[1], 0.02 * 8 * r[0] / 8.0, 1e-14);
}

// --- the void-ratio field -----------------------------------------------------

namespace
{
std::string write(const std::string& name, const std::string& text)
{
  const std::string dir = testing::TempDir() + "/cosserat_void_ratio";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

double linear(double x, double y)
{
  return 0.6 + 0.002 * x - 0.001 * y;
}

/// The biaxial problem with the void-ratio law (b) in both materials.
const char* biaxial_with_law_b = R"(
set Problem = biaxial
subsection Material normal
  set Law = micropolar hypoplastic void ratio
end
subsection Material soft
  set Law = micropolar hypoplastic void ratio
end
)";
} // namespace

TEST(InitialState, BilinearInterpolationOfAGridReproducesALinearField)
{
  std::ostringstream csv;
  csv << "# a linear field on an uneven rectilinear grid\nx,y,e\n";
  const std::vector<double> xs = {0, 5, 7.5, 25}, ys = {0, 10, 40, 100};
  for (const double y : ys)
    for (const double x : xs)
      csv << x << "," << y << "," << linear(x, y) << "\n";
  const auto samples = problems::read_void_ratio_file(write("grid.csv", csv.str()));
  const problems::SampledVoidRatio field(samples);
  EXPECT_TRUE(field.is_grid());
  for (double x = 0.3; x < 25; x += 1.7)
    for (double y = 0.2; y < 100; y += 6.1)
      EXPECT_NEAR(field.value(Point<2>(x, y)), linear(x, y), 1e-14);
  // outside the grid: the nearest grid value
  EXPECT_NEAR(field.value(Point<2>(30, -5)), linear(25, 0), 1e-14);
  // at the grid points: the values as read
  EXPECT_DOUBLE_EQ(field.value(Point<2>(7.5, 40)), linear(7.5, 40));
}

TEST(InitialState, ScatteredDataUseNearestOrInverseDistance)
{
  std::vector<problems::InitialValueSample> s = {{Point<2>(0, 0), 0.6, "a"},
                                                 {Point<2>(10, 0), 0.8, "b"},
                                                 {Point<2>(0, 7), 0.7, "c"}};
  const problems::SampledVoidRatio nearest(s, false);
  EXPECT_FALSE(nearest.is_grid());
  EXPECT_DOUBLE_EQ(nearest.value(Point<2>(6, 0.5)), 0.8);
  EXPECT_DOUBLE_EQ(nearest.value(Point<2>(0.5, 5)), 0.7);
  const problems::SampledVoidRatio idw(s, true, 2);
  // midway between a and b, c farther: the two nearest equally weighted
  EXPECT_NEAR(idw.value(Point<2>(5, 0)), 0.7, 1e-14);
  EXPECT_DOUBLE_EQ(idw.value(Point<2>(0, 7)), 0.7); // at a sample
}

TEST(InitialState, ReadsAPointFieldFromAVtu)
{
  // an ascii VTU: two quads, point field void_ratio linear in x and y
  std::ostringstream vtu;
  vtu << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"6\" "
         "NumberOfCells=\"2\">\n<Points>\n<DataArray type=\"Float64\" "
         "NumberOfComponents=\"3\" format=\"ascii\">\n";
  const double px[6] = {0, 1, 2, 0, 1, 2}, py[6] = {0, 0, 0, 1, 1, 1};
  for (int i = 0; i < 6; ++i)
    vtu << px[i] << " " << py[i] << " 0\n";
  vtu << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int32\" "
         "Name=\"connectivity\" format=\"ascii\">0 1 4 3 1 2 5 4</DataArray>\n"
         "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">4 8</DataArray>\n"
         "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">9 9</DataArray>\n"
         "</Cells>\n<PointData>\n<DataArray type=\"Float64\" Name=\"void_ratio\" "
         "format=\"ascii\">\n";
  for (int i = 0; i < 6; ++i)
    vtu << linear(px[i], py[i]) << "\n";
  vtu << "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  const auto samples = problems::read_void_ratio_file(write("field.vtu", vtu.str()));
  ASSERT_EQ(samples.size(), 6u);
  EXPECT_DOUBLE_EQ(samples[5].value, linear(2, 1));
  EXPECT_NE(samples[5].origin.find("point 5"), std::string::npos);
}

TEST(InitialState, ReadsACompressedCellFieldWrittenByDealii)
{
  Triangulation<2> tria;
  GridGenerator::subdivided_hyper_rectangle(tria, {5, 8}, Point<2>(0, 0),
                                            Point<2>(25, 40));
  Vector<double> e(tria.n_active_cells());
  for (const auto& cell : tria.active_cell_iterators())
    e[cell->active_cell_index()] = linear(cell->center()[0], cell->center()[1]);
  DataOut<2> out;
  out.attach_triangulation(tria);
  out.add_data_vector(e, "void_ratio", DataOut<2>::type_cell_data);
  out.build_patches();
  const std::string path = testing::TempDir() + "/cosserat_void_ratio/cells.vtu";
  std::filesystem::create_directories(testing::TempDir() + "/cosserat_void_ratio");
  {
    std::ofstream file(path);
    out.write_vtu(file); // zlib-compressed inline binary, deal.II's default
  }
  const auto samples = problems::read_void_ratio_file(path);
  ASSERT_EQ(samples.size(), 40u);
  for (const auto& s : samples)
    EXPECT_NEAR(s.value, linear(s.location[0], s.location[1]), 1e-6); // Float32
  // the cell centres form a grid: bilinear, exact for a linear field
  const problems::SampledVoidRatio field(samples, false);
  EXPECT_TRUE(field.is_grid());
  EXPECT_NEAR(field.value(Point<2>(7.3, 12.1)), linear(7.3, 12.1), 1e-6);
}

TEST(InitialState, BadFilesAndValuesAreRefusedWithThePlace)
{
  auto message = [](const std::string& path)
  {
    try
    {
      problems::read_void_ratio_file(path);
    }
    catch (const InputError& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(write("bad_number.csv", "x,y,e\n0,0,0.6\n1,0,abc\n")).find("line 3"),
            std::string::npos);
  EXPECT_NE(message(write("no_header.csv", "0,0,0.6\n")).find("header"),
            std::string::npos);
  EXPECT_NE(message(write("nan.csv", "x,y,e\n0,0,nan\n")).find("line 2"),
            std::string::npos);
  EXPECT_NE(message("/nonexistent/map.csv").find("does not exist"), std::string::npos);
  EXPECT_NE(message(write("no_field.vtu", "<VTKFile type=\"UnstructuredGrid\">"
                                          "<Points><DataArray type=\"Float64\" "
                                          "format=\"ascii\">0 0 0</DataArray></Points>"
                                          "</VTKFile>"))
                .find("void_ratio"),
            std::string::npos);

  // a value above e_c (1 + margin) of law (b) in the parameter file
  const std::string map = write("loose.csv", "x,y,e\n0,0,0.6\n25,0,0.6\n0,100,0.6\n"
                                             "25,100,0.95\n");
  ParameterHandler prm;
  try
  {
    read(biaxial_with_law_b,
         {"Void ratio field/Type=file", "Void ratio field/File=" + map}, prm);
    ADD_FAILURE() << "e = 0.95 > e_c (1 + 0.1) = 0.88 was accepted";
  }
  catch (const InputError& e)
  {
    const std::string m = e.what();
    EXPECT_NE(m.find("line 5"), std::string::npos) << m;
    EXPECT_NE(m.find("0.95"), std::string::npos) << m;
    EXPECT_NE(m.find("Material normal"), std::string::npos) << m;
  }
}

TEST(InitialState, RegionsSetTheInitialStateOfTheSolver)
{
  ParameterHandler prm;
  auto app = read(R"(
set Problem = biaxial
subsection Biaxial test
  set Mesh size = 2.5
  set Soft zone size = 0
end
subsection Void ratio field
  set Type = regions
  set Value = 0.55
  set Regions = layer 0 40 25 60 5 0.75; rectangle 0 0 25 5 0.65
end
subsection Linear solver
  set Type = direct
end
)",
                  {}, prm);
  solver::CosseratSolver fe(MPI_COMM_WORLD, app.settings, *app.problem);
  fe.setup();
  // the layer of thickness 5 mm along y = 40 + 0.8 x, the bottom rectangle
  unsigned int in_layer = 0, at_bottom = 0, elsewhere = 0;
  const auto states = postprocess::local_states(fe);
  for (const auto& s : states)
  {
    if (std::abs(s.void_ratio - 0.75) < 1e-15)
      ++in_layer;
    else if (std::abs(s.void_ratio - 0.65) < 1e-15)
      ++at_bottom;
    else if (std::abs(s.void_ratio - 0.55) < 1e-15)
      ++elsewhere;
  }
  EXPECT_EQ(in_layer + at_bottom + elsewhere, states.size());
  // area fractions: layer 5 mm x 32 mm long of 2500 mm^2, bottom 125 mm^2
  const double n = states.size();
  EXPECT_NEAR(in_layer / n, 5.0 * std::hypot(25.0, 20.0) / 2500.0, 0.03);
  EXPECT_NEAR(at_bottom / n, 125.0 / 2500.0, 0.01);
}

TEST(InitialState, TheMaterialsOwnVoidRatioIsCheckedLikeEveryOther)
{
  const std::string biaxial = biaxial_with_law_b;
  // e_min = 0.5, e_c (1 + 0.1) = 0.88 by default
  for (const std::string e : {"0.3", "0.95", "0.5"})
  {
    ParameterHandler prm;
    try
    {
      read(biaxial, {"Material normal/Initial void ratio=" + e}, prm);
      ADD_FAILURE() << "e0 = " << e << " was accepted";
    }
    catch (const InputError& error)
    {
      const std::string m = error.what();
      EXPECT_NE(m.find("entry 'Material normal/Initial void ratio'"), std::string::npos)
          << m;
      EXPECT_NE(m.find("(--set \"Material normal/Initial void ratio=" + e + "\")"),
                std::string::npos)
          << m;
      EXPECT_NE(m.find("outside the range (0.5, 0.88)"), std::string::npos) << m;
    }
  }
  ParameterHandler prm;
  EXPECT_NO_THROW(read(biaxial, {"Material normal/Initial void ratio=0.87"}, prm));
  // a field that sets every point replaces the constants: they are not used
  ParameterHandler field;
  EXPECT_NO_THROW(read(biaxial,
                       {"Material normal/Initial void ratio=0.3",
                        "Void ratio field/Type=constant", "Void ratio field/Value=0.7"},
                       field));
}

TEST(InitialState, OnePlaceMergesTheProblemsStressWithTheSourcesAndTheMaterialsVoidRatio)
{
  ParameterHandler prm;
  auto app =
      read("set Problem = biaxial\n", {"Material soft/Initial void ratio=0.7"}, prm);
  const auto& init = app.settings.initial_state;
  ASSERT_EQ(init.materials().size(), 2u);
  // the 'material' source sets nothing: each material's own constant
  EXPECT_FALSE(init.source()->sets_void_ratio_everywhere());
  const auto normal = init.at(*app.problem, Point<2>(20, 50), 0);
  const auto soft = init.at(*app.problem, Point<2>(5, 15), 1);
  EXPECT_DOUBLE_EQ(normal.void_ratio, 0.6);
  EXPECT_DOUBLE_EQ(soft.void_ratio, 0.7);
  // the problem's stress: the isotropic confining pressure
  EXPECT_DOUBLE_EQ(normal.stress[0], -100);
  EXPECT_DOUBLE_EQ(normal.stress[2], -100);
  EXPECT_DOUBLE_EQ(normal.stress[3], 0);
  // a constant source replaces both
  ParameterHandler prm2;
  auto app2 =
      read("set Problem = biaxial\n",
           {"Void ratio field/Type=constant", "Void ratio field/Value=0.65"}, prm2);
  EXPECT_DOUBLE_EQ(
      app2.settings.initial_state.at(*app2.problem, Point<2>(5, 15), 1).void_ratio, 0.65);
  EXPECT_DOUBLE_EQ(
      app2.settings.initial_state.at(*app2.problem, Point<2>(5, 15), 1).stress[1], -100);
}

int main(int argc, char** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  return RUN_ALL_TESTS();
}
