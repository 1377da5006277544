// The element-test driver: limits of the triaxial test, mixed control,
// loading-unloading and simple shear.
#include "material/calibration.h"
#include "material/elastic_law.h"
#include "material/hypoplastic_law.h"
#include "point/strain_path_driver.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace cosserat;
using namespace cosserat::point;

namespace
{
const material::HypoplasticConstants normal =
    material::calibrate({200.0, 35.0, 10.0, 0.2});
constexpr double pi = 3.14159265358979323846;
} // namespace

TEST(StrainPathDriver, TriaxialCompressionApproachesTheCalibratedFailureState)
{
  const material::MicropolarHypoplasticLaw law(normal, 1.0);
  const auto rows = run_strain_path(
      law, standard_programme(TestType::triaxial_compression, -100.0, 0.6, {-0.2}, 1e-3));
  ASSERT_EQ(rows.size(), 201u);
  const auto end = derived_quantities(rows.back());
  const auto before = derived_quantities(rows[rows.size() - 11]);
  EXPECT_NEAR(end.stress_ratio, material::failure_stress_ratio(35.0), 1e-3);
  // dilatancy: d eps_v / d eps_1 -> -tan(psi)
  const double slope =
      (end.eps_vol - before.eps_vol) / (end.eps_axial - before.eps_axial);
  EXPECT_NEAR(slope, -std::tan(10.0 * pi / 180.0), 1e-3);
  // lateral stress held by the mixed control
  EXPECT_NEAR(rows.back().state.stress[1], -100.0, 1e-7);
  EXPECT_NEAR(rows.back().state.stress[2], -100.0, 1e-7);
  // initial stiffness and Poisson ratio are the calibrated ones
  const auto first = derived_quantities(rows[1]);
  EXPECT_NEAR((first.sigma_1 + 100.0) / first.eps_axial, 200.0 * 100.0, 0.02 * 20000.0);
  const auto start =
      run_strain_path(law, standard_programme(TestType::triaxial_compression, -100.0, 0.6,
                                              {-1e-6}, 1e-7));
  EXPECT_NEAR(-start.back().strain[1] / start.back().strain[0], 0.2, 1e-4);
  EXPECT_NEAR((start.back().state.stress[0] + 100.0) / start.back().strain[0], 20000.0,
              5.0);
}

TEST(StrainPathDriver, TriaxialExtensionReachesTheLateralFailureRatio)
{
  const material::MicropolarHypoplasticLaw law(normal, 1.0);
  const auto rows = run_strain_path(
      law, standard_programme(TestType::triaxial_extension, -100.0, 0.6, {0.15}, 1e-3));
  const auto end = derived_quantities(rows.back());
  EXPECT_NEAR(end.sigma_1, -100.0, 1e-6); // cell pressure is now the major stress
  // eq. 3.27 with these constants has its extension limit at a much larger
  // ratio than R_f in compression; the path becomes stationary there
  const auto before = derived_quantities(rows[rows.size() - 31]);
  EXPECT_GT(end.stress_ratio, 20.0);
  EXPECT_LT(std::abs(end.stress_ratio - before.stress_ratio), 1e-3 * end.stress_ratio);
  EXPECT_LT(end.sigma_3, 0.0);
}

TEST(StrainPathDriver, LoadingUnloadingIsStifferOnUnloading)
{
  const material::MicropolarHypoplasticLaw law(normal, 1.0);
  const auto rows =
      run_strain_path(law, standard_programme(TestType::biaxial, -100.0, 0.6,
                                              {-0.02, -0.015, -0.04}, 1e-4));
  // find the unloading stage and compare secant stiffnesses
  std::size_t load_end = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].stage == 1)
      load_end = i;
  const double load_stiffness =
      (rows[load_end].state.stress[0] - rows[load_end - 10].state.stress[0]) /
      (rows[load_end].strain[0] - rows[load_end - 10].strain[0]);
  const double unload_stiffness =
      (rows[load_end + 10].state.stress[0] - rows[load_end].state.stress[0]) /
      (rows[load_end + 10].strain[0] - rows[load_end].strain[0]);
  EXPECT_GT(unload_stiffness, 3.0 * load_stiffness);
  // plane strain held, lateral stress held
  for (const auto& r : rows)
  {
    EXPECT_NEAR(r.strain[2], 0.0, 1e-15);
    EXPECT_NEAR(r.state.stress[1], -100.0, 1e-7);
  }
  EXPECT_NEAR(rows.back().strain[0], -0.04, 1e-12);
}

TEST(StrainPathDriver, SimpleShearKeepsTheStressSymmetricAndTheNormalStress)
{
  const material::MicropolarHypoplasticLaw law(normal, 0.5);
  const auto rows = run_strain_path(
      law, standard_programme(TestType::simple_shear, -100.0, 0.6, {0.1}, 1e-3));
  const auto& last = rows.back();
  EXPECT_NEAR(last.state.stress[3], last.state.stress[4], 1e-8);
  EXPECT_NEAR(last.state.stress[1], -100.0, 1e-7);
  EXPECT_NEAR(last.strain[3], 0.1, 1e-12);
  // the shear stress mobilises a friction-like ratio below tan(phi) bounds
  const double ratio = std::abs(last.state.stress[3] / last.state.stress[1]);
  EXPECT_GT(ratio, 0.3);
  EXPECT_LT(ratio, 1.0);
}

TEST(StrainPathDriver, MixedControlOfElasticLawMatchesClosedForm)
{
  // uniaxial stress (sig22 = sig33 = 0 increments) on an elastic point:
  // eps22/eps11 = -nu, sig11/eps11 = E with the classical formulas
  const double lambda = 4000, mu = 6000;
  const material::MicropolarElasticLaw law({lambda, mu, 1000}, 1.0);
  LoadingProgramme p;
  p.initial_state.stress = {{-50, -50, -50, 0, 0}};
  Stage s;
  s.n_increments = 3;
  s.target = {{-1e-3, -50, -50, 0, 0, 0, 0}};
  s.stress_controlled = {{false, true, true, false, false, false, false}};
  p.stages.push_back(s);
  const auto rows = run_strain_path(law, p);
  const double E = mu * (3 * lambda + 2 * mu) / (lambda + mu);
  const double nu = lambda / (2 * (lambda + mu));
  EXPECT_NEAR((rows.back().state.stress[0] + 50) / -1e-3, E, 1e-6 * E);
  EXPECT_NEAR(rows.back().strain[1] / -1e-3, -nu, 1e-9);
}

TEST(StrainPathDriver, ControlComponentsRoundTrip)
{
  material::StrainIncrement e;
  e.strain = {{1, 2, 3, 4, 5}};
  e.curvature = {{6, 7}};
  const auto x = to_control_strain(e);
  EXPECT_EQ(x[3], 9.0);
  EXPECT_EQ(x[4], -1.0);
  const auto back = from_control_strain(x);
  for (unsigned int i = 0; i < 7; ++i)
    EXPECT_DOUBLE_EQ(back[i], e[i]);
}

TEST(StrainPathDriver,
     PlaneStrainWithBiaxiallyCalibratedConstantsReachesTheirFailureState)
{
  // The plane-strain driver (mixed control, the law's own integration), not
  // the calibration's rate law: sigma1/sigma2 -> R_f, E_i, and the stated
  // dilatancy rate sin psi = eps_v_rate/|eps1_rate - eps2_rate|.
  const material::BiaxialQuantities q{200.0, 35.0, 10.0, 0.2};
  const auto s = material::calibrate_biaxial_unique(q);
  const material::MicropolarHypoplasticLaw law(s.constants, 1.0);
  const auto rows = run_strain_path(
      law, standard_programme(TestType::biaxial, -100.0, 0.6, {-0.3}, 1e-3));
  const auto& end = rows.back();
  const auto& before = rows[rows.size() - 11];
  EXPECT_NEAR(end.state.stress[0] / end.state.stress[1],
              material::failure_stress_ratio(35.0), 1e-3);
  EXPECT_NEAR(end.state.stress[2] / end.state.stress[1], s.out_of_plane_ratio, 1e-3);
  EXPECT_NEAR(end.state.stress[1], -100.0, 1e-7);
  EXPECT_DOUBLE_EQ(end.strain[2], 0.0);
  const double de1 = end.strain[0] - before.strain[0];
  const double de2 = end.strain[1] - before.strain[1];
  EXPECT_NEAR((de1 + de2) / std::abs(de1 - de2), std::sin(10.0 * pi / 180.0), 1e-3);
  const auto start = run_strain_path(
      law, standard_programme(TestType::biaxial, -100.0, 0.6, {-1e-6}, 1e-7));
  EXPECT_NEAR((start.back().state.stress[0] + 100.0) / start.back().strain[0], 20000.0,
              5.0);
  EXPECT_NEAR(-start.back().strain[1] / start.back().strain[0], 0.2, 1e-4);
}
