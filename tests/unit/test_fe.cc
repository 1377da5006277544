// Finite-element tests on small meshes: a single element against the
// material-point driver, the patch test with B-bar, a rigid rotation, and
// quadratic convergence of Newton.
#include "apps/fe_command_line.h"
#include "common/input_error.h"
#include "material/calibration.h"
#include "material/elastic_law.h"
#include "material/hypoplastic_law.h"
#include "point/strain_path_driver.h"
#include "postprocess/field_queries.h"
#include "problems/problem.h"
#include "solver/cosserat_solver.h"

#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

using namespace cosserat;
using namespace dealii;

namespace
{
const material::HypoplasticConstants normal =
    material::calibrate({200.0, 35.0, 10.0, 0.2});

/// Defaults shared by the small problems of these tests: no parameters,
/// one material, isotropic initial stress of 100 kPa, no response columns.
class TestProblem : public problems::Problem
{
public:
  void declare_parameters(ParameterHandler&) const override {}
  void parse_parameters(ParameterHandler&) override {}
  std::vector<std::string> material_sections() const override { return {"Material"}; }
  material::State initial_state(const Point<2>&, unsigned int) const override
  {
    material::State s;
    s.stress = {{-100, -100, -100, 0, 0}};
    return s;
  }
  std::vector<problems::PressureCondition> pressure_conditions() const override
  {
    return {};
  }
  std::vector<problems::Measure> measures() const override { return {}; }
  std::vector<double> measure(const problems::ResponseData&) const override { return {}; }
  std::string progress_text(double) const override { return ""; }
  plot::Figure response_figure() const override { return {}; }
};

/// A unit square, one element, loaded like a biaxial test: bottom u2 = 0,
/// left u1 = 0, top u2 follows a load-unload path, right side under
/// the confining pressure.
class SingleElement : public TestProblem
{
public:
  void make_coarse_grid(parallel::distributed::Triangulation<2>& tria) const override
  {
    GridGenerator::hyper_cube(tria, 0.0, 1.0, true);
  }
  /// top displacement: to -0.02 at lambda = 0.5, back to -0.015 at 1
  static double top(double lambda)
  {
    return lambda <= 0.5 ? -0.04 * lambda : -0.02 + 0.01 * (lambda - 0.5);
  }
  std::vector<problems::DirichletCondition> dirichlet_conditions() const override
  {
    auto zero = [](const Point<2>&, double) { return 0.0; };
    return {
        {false, 2, {}, problems::u2, zero},
        {false, 0, {}, problems::u1, zero}, // symmetry: left side u1 = 0
        {false, 3, {}, problems::u2, [](const Point<2>&, double l) { return top(l); }}};
  }
  std::vector<problems::PressureCondition> pressure_conditions() const override
  {
    return {{1, [](double) { return 100.0; }}};
  }
};

/// A distorted 4x4 mesh of the unit square with every boundary DoF
/// prescribed from the field u = lambda*(A x), omega = lambda*w0.
class PatchTest : public TestProblem
{
public:
  PatchTest(const Tensor<2, 2>& A, double w0) : A(A), w0(w0) {}
  void make_coarse_grid(parallel::distributed::Triangulation<2>& tria) const override
  {
    GridGenerator::subdivided_hyper_cube(tria, 4, 0.0, 1.0, true);
    // a smooth, non-affine distortion of the interior
    GridTools::transform(
        [](const Point<2>& p)
        {
          return Point<2>(p[0] + 0.08 * std::sin(numbers::PI * p[0]) *
                                     std::sin(2 * numbers::PI * p[1]),
                          p[1] + 0.06 * std::sin(2 * numbers::PI * p[0]) *
                                     std::sin(numbers::PI * p[1]));
        },
        tria);
  }
  std::vector<problems::DirichletCondition> dirichlet_conditions() const override
  {
    std::vector<problems::DirichletCondition> d;
    const Tensor<2, 2> a = A;
    const double w = w0;
    for (types::boundary_id b = 0; b < 4; ++b)
    {
      d.push_back({false, b, {}, problems::u1, [a](const Point<2>& x, double l) {
                     return l * (a[0][0] * x[0] + a[0][1] * x[1]);
                   }});
      d.push_back({false, b, {}, problems::u2, [a](const Point<2>& x, double l) {
                     return l * (a[1][0] * x[0] + a[1][1] * x[1]);
                   }});
      d.push_back({false, b, {}, problems::omega, [w](const Point<2>&, double l) {
                     return l * w;
                   }});
    }
    return d;
  }

private:
  Tensor<2, 2> A;
  double w0;
};

/// A 4x4 square of two elastic halves: the top under a pressure is tied to
/// one vertical displacement (a rigid plate) or left free.
class RigidPlate : public TestProblem
{
public:
  explicit RigidPlate(bool tied) : tied(tied) {}
  void make_coarse_grid(parallel::distributed::Triangulation<2>& tria) const override
  {
    GridGenerator::subdivided_hyper_cube(tria, 4, 0.0, 1.0, true);
  }
  unsigned int material_id(const Point<2>& c) const override
  {
    return c[0] < 0.5 ? 1 : 0;
  }
  std::vector<std::string> material_sections() const override
  {
    return {"stiff", "soft"};
  }
  std::vector<problems::DirichletCondition> dirichlet_conditions() const override
  {
    auto zero = [](const Point<2>&, double) { return 0.0; };
    return {{false, 2, {}, problems::u2, zero},
            {true, 0, Point<2>(0, 0), problems::u1, zero}};
  }
  std::vector<problems::PressureCondition> pressure_conditions() const override
  {
    return {{0, [](double) { return 100.0; }},
            {1, [](double) { return 100.0; }},
            {3, [](double l) { return 100.0 + 100.0 * l; }}}; // the plate's load grows
  }
  std::vector<problems::TieCondition> tie_conditions() const override
  {
    if (!tied)
      return {};
    return {{3, problems::u2}};
  }
  bool tied;
};

/// A 4x4 unit square periodic in x; either the bottom is fixed and the top
/// moved by gamma (shear through Dirichlet values), or it is also periodic
/// in y with the shear as the offset u1(top) = u1(bottom) + gamma.
class PeriodicShear : public TestProblem
{
public:
  PeriodicShear(double gamma, bool fully_periodic)
      : gamma(gamma), fully_periodic(fully_periodic)
  {
  }
  void make_coarse_grid(parallel::distributed::Triangulation<2>& tria) const override
  {
    GridGenerator::subdivided_hyper_cube(tria, 2, 0.0, 1.0, true);
  }
  unsigned int n_global_refinements() const override { return 1; }
  std::vector<problems::DirichletCondition> dirichlet_conditions() const override
  {
    auto zero = [](const Point<2>&, double) { return 0.0; };
    const double g = gamma;
    if (fully_periodic)
      return {{true, 0, Point<2>(0, 0), problems::u1, zero},
              {true, 0, Point<2>(0, 0), problems::u2, zero}};
    return {
        {false, 2, {}, problems::u1, zero},
        {false, 2, {}, problems::u2, zero},
        {false, 3, {}, problems::u1, [g](const Point<2>&, double l) { return l * g; }},
        {false, 3, {}, problems::u2, zero}};
  }
  std::vector<problems::PeriodicCondition> periodic_conditions() const override
  {
    std::vector<problems::PeriodicCondition> p = {{0, 1, 0, nullptr}};
    const double g = gamma;
    if (fully_periodic)
      p.push_back(
          {2, 3, 1, [g](double l, unsigned int c) { return c == 0 ? l * g : 0.0; }});
    return p;
  }
  double gamma;
  bool fully_periodic;
};

solver::SolverSettings settings(std::shared_ptr<const material::MaterialLaw> law)
{
  solver::SolverSettings s;
  s.laws = {law};
  s.initial_state =
      problems::InitialState({{"Material", 0.6, law->void_ratio_limits()}}, nullptr, 0.1);
  s.newton.force_tolerance = 1e-11;
  s.newton.moment_tolerance = 1e-11;
  s.newton.correction_tolerance = 1e-11;
  s.newton.max_iterations = 15;
  s.linear.direct_solver = "Amesos_Klu";
  return s;
}
} // namespace

TEST(FiniteElement, SingleElementEqualsTheMaterialPointDriver)
{
  auto law = std::make_shared<material::MicropolarHypoplasticLaw>(normal, 1.0);
  SingleElement problem;
  solver::CosseratSolver fe(MPI_COMM_WORLD, settings(law), problem);
  fe.setup();

  // the same path on one material point; FE direction 2 is the point's 1
  point::LoadingProgramme p;
  p.initial_state = problem.initial_state({}, 0);
  point::Stage load, unload;
  load.stress_controlled[1] = unload.stress_controlled[1] = true;
  load.target = {{-0.02, -100, 0, 0, 0, 0, 0}};
  unload.target = {{-0.015, -100, 0, 0, 0, 0, 0}};
  load.n_increments = unload.n_increments = 50;
  p.stages = {load, unload};
  const auto rows = point::run_strain_path(*law, p);

  double max_difference = 0;
  for (unsigned int step = 1; step <= 100; ++step)
  {
    const auto out = fe.solve_step((step - 1) * 0.01, step * 0.01);
    ASSERT_TRUE(out.converged) << out.reason;
    fe.commit();
    const auto& point_state = rows[step].state;
    for (const auto& s : postprocess::local_states(fe))
    {
      max_difference = std::max(
          {max_difference, std::abs(s.stress[1] - point_state.stress[0]),
           std::abs(s.stress[0] - point_state.stress[1]),
           std::abs(s.stress[2] - point_state.stress[2]), std::abs(s.stress[3]),
           std::abs(s.stress[4]), std::abs(s.void_ratio - point_state.void_ratio) * 1e3});
    }
  }
  // relative to the axial stress (several hundred kPa)
  EXPECT_LT(max_difference / std::abs(rows[50].state.stress[0]), 1e-8);
  EXPECT_LT(rows[50].state.stress[0], -300.0); // the path did load the point
}

TEST(FiniteElement, PatchTestWithBbar)
{
  Tensor<2, 2> A;
  A[0][0] = -1e-3, A[0][1] = 4e-4, A[1][0] = -2e-4, A[1][1] = 6e-4;
  // omega equal to the continuum rotation: with a uniform stress, moment
  // balance needs T12 = T21, so the homogeneous field has no relative rotation
  const double w0 = 0.5 * (A[1][0] - A[0][1]);
  const material::ElasticConstants c{4000, 6000, 1500};
  auto law = std::make_shared<material::MicropolarElasticLaw>(c, 0.5);
  for (bool bbar : {true, false})
  {
    PatchTest problem(A, w0);
    auto s = settings(law);
    s.discretization.bbar = bbar;
    solver::CosseratSolver fe(MPI_COMM_WORLD, s, problem);
    fe.setup();
    ASSERT_TRUE(fe.solve_step(0.0, 1.0).converged);
    fe.commit();
    // exact generalized strain and stress of the homogeneous field
    material::StrainIncrement e;
    e.strain = {{A[0][0], A[1][1], 0.0, A[0][1] + w0, A[1][0] - w0}};
    material::State expected, start;
    start.stress = {{-100, -100, -100, 0, 0}};
    law->integrate(start, e, expected, nullptr);
    for (const auto& st : postprocess::local_states(fe))
    {
      for (int i = 0; i < 5; ++i)
        EXPECT_NEAR(st.stress[i], expected.stress[i], 1e-9)
            << "bbar " << bbar << " i " << i;
      EXPECT_NEAR(st.couple_stress[0], 0.0, 1e-9);
      EXPECT_NEAR(st.couple_stress[1], 0.0, 1e-9);
    }
  }
}

TEST(FiniteElement, PatchTestHoldsWithHangingNodesAndAfterARefinementUnderLoad)
{
  // the patch of PatchTestWithBbar with two cells refined before the load
  // (hanging nodes) and two more after it (transfer, then equilibrium at
  // the same load): the homogeneous field stays exact to round-off
  Tensor<2, 2> A;
  A[0][0] = -1e-3, A[0][1] = 4e-4, A[1][0] = -2e-4, A[1][1] = 6e-4;
  const double w0 = 0.5 * (A[1][0] - A[0][1]);
  const material::ElasticConstants c{4000, 6000, 1500};
  auto law = std::make_shared<material::MicropolarElasticLaw>(c, 0.5);
  PatchTest problem(A, w0);
  solver::CosseratSolver fe(MPI_COMM_WORLD, settings(law), problem);
  fe.setup();
  auto refine_near = [&fe](const Point<2>& p)
  {
    for (const auto& cell : fe.mesh().active_cell_iterators())
      if (cell->is_locally_owned() && cell->center().distance(p) < 0.2)
        cell->set_refine_flag();
    fe.refine_flagged_cells();
  };
  refine_near(Point<2>(0.4, 0.4));
  ASSERT_GT(fe.n_cells(), 16u);
  ASSERT_TRUE(fe.solve_step(0.0, 1.0).converged);
  fe.commit();
  material::StrainIncrement e;
  e.strain = {{A[0][0], A[1][1], 0.0, A[0][1] + w0, A[1][0] - w0}};
  material::State expected, start;
  start.stress = {{-100, -100, -100, 0, 0}};
  law->integrate(start, e, expected, nullptr);
  auto check = [&](const char* when)
  {
    for (const auto& st : postprocess::local_states(fe))
    {
      for (int i = 0; i < 5; ++i)
        EXPECT_NEAR(st.stress[i], expected.stress[i], 1e-9) << when << " i " << i;
      EXPECT_NEAR(st.couple_stress[0], 0.0, 1e-9) << when;
      EXPECT_NEAR(st.couple_stress[1], 0.0, 1e-9) << when;
    }
  };
  check("hanging nodes");
  const unsigned int before = fe.n_cells();
  refine_near(Point<2>(0.75, 0.6));
  EXPECT_GT(fe.n_cells(), before);
  std::ostringstream log;
  const auto out = fe.restore_equilibrium(log);
  ASSERT_TRUE(out.converged) << out.reason << log.str();
  check("refined under load");
}

TEST(FiniteElement, RefinementGivesEveryChildPointAStateOfItsParent)
{
  // a hypoplastic element loaded past the elastic range, then refined: every
  // point of the children holds exactly one of the parent's states (so an
  // admissible one), equilibrium is found again and the loading goes on
  auto law = std::make_shared<material::MicropolarHypoplasticLaw>(normal, 1.0);
  SingleElement problem;
  solver::CosseratSolver fe(MPI_COMM_WORLD, settings(law), problem);
  fe.setup();
  for (unsigned int step = 1; step <= 20; ++step)
  {
    ASSERT_TRUE(fe.solve_step((step - 1) * 0.01, step * 0.01).converged);
    fe.commit();
  }
  const auto parent = postprocess::local_states(fe);
  ASSERT_EQ(parent.size(), 4u);
  for (const auto& cell : fe.mesh().active_cell_iterators())
    cell->set_refine_flag();
  fe.refine_flagged_cells();
  ASSERT_EQ(fe.n_cells(), 4u);
  const auto children = postprocess::local_states(fe);
  ASSERT_EQ(children.size(), 16u);
  for (const auto& c : children)
  {
    bool found = false;
    for (const auto& p : parent)
      found =
          found || (c.stress == p.stress && c.void_ratio == p.void_ratio &&
                    c.accumulated_deviatoric_strain == p.accumulated_deviatoric_strain);
    EXPECT_TRUE(found) << "a child point holds a state no parent point had: sigma_11 = "
                       << c.stress[0];
  }
  EXPECT_LT(parent[0].stress[1], -150.0); // the element was loaded
  std::ostringstream log;
  ASSERT_TRUE(fe.restore_equilibrium(log).converged) << log.str();
  for (unsigned int step = 21; step <= 30; ++step)
  {
    ASSERT_TRUE(fe.solve_step((step - 1) * 0.01, step * 0.01).converged) << step;
    fe.commit();
  }
}

TEST(FiniteElement, RigidRotationLeavesTheStressUnchanged)
{
  const double theta = 2e-3;
  Tensor<2, 2> A; // u = theta (-y, x)
  A[0][1] = -theta, A[1][0] = theta;
  auto law = std::make_shared<material::MicropolarHypoplasticLaw>(normal, 1.0);
  PatchTest problem(A, theta);
  solver::CosseratSolver fe(MPI_COMM_WORLD, settings(law), problem);
  fe.setup();
  ASSERT_TRUE(fe.solve_step(0.0, 1.0).converged);
  fe.commit();
  for (const auto& st : postprocess::local_states(fe))
  {
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(st.stress[i], -100.0, 1e-9);
    EXPECT_NEAR(st.stress[3], 0.0, 1e-9);
    EXPECT_NEAR(st.stress[4], 0.0, 1e-9);
    EXPECT_NEAR(st.couple_stress[0], 0.0, 1e-9);
  }
}

TEST(FiniteElement, TiedTopMovesAsARigidPlate)
{
  auto stiff = std::make_shared<material::MicropolarElasticLaw>(
      material::ElasticConstants{4000, 6000, 1500}, 0.5);
  auto soft = std::make_shared<material::MicropolarElasticLaw>(
      material::ElasticConstants{1000, 1500, 500}, 0.5);
  double spread[2] = {0, 0};
  for (bool tied : {false, true})
  {
    RigidPlate problem(tied);
    auto s = settings(stiff);
    s.laws = {stiff, soft};
    s.initial_state =
        problems::InitialState({{"Material", 0.6, stiff->void_ratio_limits()},
                                {"Material soft", 0.6, soft->void_ratio_limits()}},
                               nullptr, 0.1);
    solver::CosseratSolver fe(MPI_COMM_WORLD, s, problem);
    fe.setup();
    ASSERT_TRUE(fe.solve_step(0.0, 1.0).converged);
    fe.commit();
    const auto top = postprocess::boundary_values(fe, 3, problems::u2);
    ASSERT_EQ(top.size(), 5u);
    const auto [lo, hi] = std::minmax_element(top.begin(), top.end());
    EXPECT_LT(*hi, -1e-3); // the plate went down
    spread[tied] = *hi - *lo;
  }
  EXPECT_GT(spread[0], 1e-3);  // free: the soft half settles more
  EXPECT_LT(spread[1], 1e-14); // tied: one vertical displacement
}

TEST(FiniteElement, PeriodicSimpleShearIsHomogeneous)
{
  const double gamma = 2e-3, mu = 6000;
  auto law = std::make_shared<material::MicropolarElasticLaw>(
      material::ElasticConstants{4000, mu, 1500}, 0.5);
  for (bool fully_periodic : {false, true})
  {
    PeriodicShear problem(gamma, fully_periodic);
    solver::CosseratSolver fe(MPI_COMM_WORLD, settings(law), problem);
    fe.setup();
    const auto out = fe.solve_step(0.0, 1.0);
    ASSERT_TRUE(out.converged) << out.reason;
    fe.commit();
    // simple shear: E12 = E21 = gamma/2 (omega = -gamma/2), T12 = T21 = mu gamma
    for (const auto& st : postprocess::local_states(fe))
    {
      EXPECT_NEAR(st.stress[3], mu * gamma, 1e-8) << "fully periodic " << fully_periodic;
      EXPECT_NEAR(st.stress[4], mu * gamma, 1e-8);
      EXPECT_NEAR(st.stress[0], -100.0, 1e-8);
      EXPECT_NEAR(st.stress[1], -100.0, 1e-8);
      EXPECT_NEAR(st.couple_stress[0], 0.0, 1e-8);
    }
  }
}

TEST(FiniteElement, NewtonConvergesQuadraticallyOnASmallBiaxialMesh)
{
  ParameterHandler prm;
  apps::declare_application_parameters(prm);
  const std::string file = std::string(COSSERAT_SOURCE_DIR) + "/parameters/biaxial.prm";
  auto app = apps::read_application(
      prm, file,
      {"Biaxial test/Mesh size=2.5", "Linear solver/Type=direct",
       "Linear solver/Direct solver=Amesos_Klu", "Newton/Force tolerance=1e-10",
       "Newton/Moment tolerance=1e-10"});
  solver::CosseratSolver fe(MPI_COMM_WORLD, app.settings, *app.problem);
  fe.setup();
  double lambda = 0;
  unsigned int checked = 0;
  for (unsigned int step = 0; step < 10; ++step, lambda += 0.02)
  {
    const auto out = fe.solve_step(lambda, lambda + 0.02);
    ASSERT_TRUE(out.converged) << out.reason;
    fe.commit();
    EXPECT_LE(out.iterations, 6u);
    const auto& r = out.force_history;
    // once in the quadratic regime: r_{k+1} <= C r_k^2
    for (std::size_t k = 1; k + 1 < r.size(); ++k)
      if (r[k] < 1e-2 && r[k + 1] > 1e-13)
      {
        EXPECT_LT(r[k + 1], 50.0 * r[k] * r[k]) << "step " << step << " iteration " << k;
        ++checked;
      }
  }
  EXPECT_GE(checked, 10u);
}

namespace
{
/// Steps of 5 % of the loading to eps1 = -4 % (before the peak) on a 1.25 mm
/// biaxial mesh at the default material tolerance 1e-4 and Newton
/// tolerances 1e-10; a step that fails is counted and redone in quarters.
struct ToleranceRun
{
  unsigned int failures = 0;
  std::vector<std::vector<double>> histories; // force residuals of converged steps
};

ToleranceRun run_at_default_material_tolerance(bool freeze)
{
  ParameterHandler prm;
  apps::declare_application_parameters(prm);
  const std::string file = std::string(COSSERAT_SOURCE_DIR) + "/parameters/biaxial.prm";
  auto app = apps::read_application(
      prm, file,
      {"Biaxial test/Mesh size=1.25", "Biaxial test/Axial strain=-0.04",
       "Linear solver/Type=direct", "Linear solver/Direct solver=Amesos_Klu",
       "Material normal/Integration/Tolerance=1e-4",
       "Material soft/Integration/Tolerance=1e-4", "Newton/Force tolerance=1e-10",
       "Newton/Moment tolerance=1e-10",
       std::string("Newton/Freeze material substeps=") + (freeze ? "true" : "false")});
  solver::CosseratSolver fe(MPI_COMM_WORLD, app.settings, *app.problem);
  fe.setup();
  ToleranceRun run;
  double lambda = 0, increment = 0.05;
  while (lambda < 1.0 - 1e-12)
  {
    const double next = std::min(1.0, lambda + increment);
    const auto out = fe.solve_step(lambda, next);
    if (!out.converged)
    {
      ++run.failures;
      fe.revert();
      increment *= 0.25;
      if (increment < 1e-3)
        break;
      continue;
    }
    fe.commit();
    run.histories.push_back(out.force_history);
    lambda = next;
    increment = 0.05;
  }
  return run;
}
} // namespace

TEST(FiniteElement, FrozenSubstepsGiveQuadraticConvergenceAtTheDefaultMaterialTolerance)
{
  const ToleranceRun frozen = run_at_default_material_tolerance(true);
  EXPECT_EQ(frozen.failures, 0u);
  ASSERT_EQ(frozen.histories.size(), 20u);
  unsigned int checked = 0;
  for (std::size_t s = 0; s < frozen.histories.size(); ++s)
  {
    const auto& r = frozen.histories[s];
    EXPECT_LE(r.back(), 1e-10) << "step " << s;
    EXPECT_LE(r.size(), 6u) << "step " << s;
    for (std::size_t k = 1; k + 1 < r.size(); ++k)
      if (r[k] < 1e-2 && r[k + 1] > 1e-12) // above the round-off floor
      {
        // quadratic: a floor or linear rate would give ratios of 1e4 and more
        EXPECT_LT(r[k + 1], 500.0 * r[k] * r[k]) << "step " << s << " iteration " << k;
        ++checked;
      }
  }
  EXPECT_GE(checked, 20u);

  // the same steps with the substep count chosen anew at every iteration
  // stall at a residual floor: the update jumps where a point changes its count
  const ToleranceRun free = run_at_default_material_tolerance(false);
  EXPECT_GE(free.failures, 1u);
}

TEST(FiniteElement, BiaxialTestLocalizesInABandFromTheSoftZone)
{
  ParameterHandler prm;
  apps::declare_application_parameters(prm);
  // the shipped input (Table 6.1 materials, l = 1 mm) on a coarser mesh
  const std::string file = std::string(COSSERAT_SOURCE_DIR) + "/parameters/biaxial.prm";
  auto app =
      apps::read_application(prm, file,
                             {"Biaxial test/Mesh size=1.25", "Linear solver/Type=amg",
                              "Biaxial test/Axial strain=-0.1"});
  solver::CosseratSolver fe(MPI_COMM_WORLD, app.settings, *app.problem);
  fe.setup();
  double lambda = 0, increment = 0.01;
  while (lambda < 1.0 - 1e-12)
  {
    increment = std::min(increment, 1.0 - lambda);
    const auto out = fe.solve_step(lambda, lambda + increment);
    if (!out.converged)
    {
      fe.revert();
      increment *= 0.25;
      ASSERT_GT(increment, 1e-4) << out.reason;
      continue;
    }
    fe.commit();
    lambda += increment;
  }
  // past the peak (about 4.5 %): the band is the set of cells whose
  // accumulated deviatoric strain is 1.5 times the median
  const auto cells = postprocess::cell_summaries(fe);
  std::vector<double> strains;
  for (const auto& c : cells)
    strains.push_back(c.deviatoric_strain);
  std::nth_element(strains.begin(), strains.begin() + strains.size() / 2, strains.end());
  const double mean = strains[strains.size() / 2]; // the median
  double max_dev = 0;
  for (const auto& c : cells)
    max_dev = std::max(max_dev, c.deviatoric_strain);
  std::cout << "accumulated deviatoric strain: median " << mean << ", max " << max_dev
            << "\n";
  double omega_in = 0, omega_out = 0, near_soft_zone = 0;
  unsigned int in = 0;
  for (const auto& c : cells)
    if (c.deviatoric_strain > 1.5 * mean)
    {
      ++in;
      omega_in += c.abs_omega;
      // next to the soft zone (0..12.5 x 10..22.5 mm)
      if (c.center[0] < 12.5 + 2.5 && c.center[1] > 10 - 2.5 && c.center[1] < 22.5 + 2.5)
        ++near_soft_zone;
    }
    else
      omega_out += c.abs_omega;
  ASSERT_GT(in, 0u);
  omega_in /= in;
  omega_out /= (cells.size() - in);
  const double fraction = double(in) / cells.size();
  EXPECT_GT(fraction, 0.02);
  EXPECT_LT(fraction, 0.45); // a band, not the whole specimen
  EXPECT_GT(omega_in, 3.0 * omega_out);
  EXPECT_GT(near_soft_zone, 0.0); // the band starts at the soft zone
  std::cout << "band: " << in << " of " << cells.size() << " cells, mean |omega| "
            << omega_in << " inside, " << omega_out << " outside\n";
}

TEST(FiniteElement, BadInputNamesTheEntryAndTheFile)
{
  ParameterHandler prm;
  apps::declare_application_parameters(prm);
  const std::string file = ::testing::TempDir() + "/bad_biaxial.prm";
  std::ofstream(file) << "set Problem = biaxial\n";
  auto message = [&](const std::string& o)
  {
    ParameterHandler p;
    apps::declare_application_parameters(p);
    try
    {
      apps::read_application(p, file, {o});
    }
    catch (const InputError& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("Biaxial test/Mesh size=0").find("Biaxial test/Mesh size"),
            std::string::npos);
  EXPECT_NE(message("Biaxial test/Mesh size=0.3").find("multiple of the mesh size"),
            std::string::npos);
  EXPECT_NE(message("Biaxial test/Axial strain=0.05").find("Axial strain"),
            std::string::npos);
  EXPECT_NE(
      message("Material soft/Internal length=0").find("Material soft/Internal length"),
      std::string::npos);
  EXPECT_NE(message("Step control/Cutback factor=1.5").find("Cutback factor"),
            std::string::npos);
  // a value given by --set is reported as coming from --set, not from the file
  EXPECT_NE(message("Biaxial test/Axial strain=0.05")
                .find("(--set \"Biaxial test/Axial strain=0.05\")"),
            std::string::npos);
  EXPECT_EQ(message("Biaxial test/Axial strain=0.05").find("bad_biaxial.prm"),
            std::string::npos);
  // a value from the file names the file
  const std::string file2 = ::testing::TempDir() + "/bad_biaxial_2.prm";
  std::ofstream(file2) << "set Problem = biaxial\nsubsection Biaxial test\n"
                          "  set Axial strain = 0.05\nend\n";
  ParameterHandler p2;
  apps::declare_application_parameters(p2);
  try
  {
    apps::read_application(p2, file2, {});
    ADD_FAILURE() << "a positive axial strain was accepted";
  }
  catch (const InputError& e)
  {
    EXPECT_NE(std::string(e.what()).find("bad_biaxial_2.prm"), std::string::npos);
    EXPECT_EQ(std::string(e.what()).find("--set"), std::string::npos);
  }
}

int main(int argc, char** argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
