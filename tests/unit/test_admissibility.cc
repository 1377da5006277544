// The admissibility report: stationary states of eq. 3.27 along the three
// element-test paths, and the one-line summary for a program's start-up.
#include "material/admissibility.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace cosserat::material;

namespace
{
const HypoplasticConstants table61_normal{-55.56, -142.55, -523.67, -151.01};

/// The stationary conditions, checked in the rate law at the reported state.
double stationary_residual(const HypoplasticConstants& c, const PathResponse& r)
{
  const double sc = -100.0;
  const std::array<double, 3> T = {r.axial_over_lateral * sc, sc,
                                   r.out_of_plane_over_lateral * sc};
  const bool ps = r.path == LoadingPath::plane_strain_biaxial;
  const double d1 = r.path == LoadingPath::triaxial_extension ? 1.0 : -1.0;
  // lateral rate from the reported dilatancy rate eps_v_rate/|eps1_rate|
  const double x = (r.dilatancy_rate - d1) / (ps ? 1.0 : 2.0);
  const auto rate = principal_rate(c, T, {d1, x, ps ? 0.0 : x});
  return std::max({std::abs(rate[0]), std::abs(rate[1]), std::abs(rate[2])}) /
         (std::abs(c.C3) * std::abs(sc));
}
} // namespace

TEST(Admissibility, Table61NormalConstantsInPlaneStrain)
{
  const PathResponse r =
      integrate_path(table61_normal, LoadingPath::plane_strain_biaxial);
  ASSERT_TRUE(r.stationary) << r.stop_reason;
  EXPECT_NEAR(r.axial_over_lateral, 11.47, 0.01);
  EXPECT_NEAR(r.out_of_plane_over_lateral, 6.74, 0.01);
  EXPECT_NEAR(r.friction_angle,
              std::asin((r.stress_ratio - 1) / (r.stress_ratio + 1)) * 180 /
                  3.14159265358979323846,
              1e-12);
  EXPECT_LT(stationary_residual(table61_normal, r), 1e-10);
}

TEST(Admissibility, TriaxialCompressionFindsTheCalibratedState)
{
  for (const TriaxialQuantities q :
       {TriaxialQuantities{200, 35, 10, 0.2}, TriaxialQuantities{180, 30, 10, 0.2},
        TriaxialQuantities{400, 40, 15, 0.25}})
  {
    const HypoplasticConstants c = calibrate(q);
    const PathResponse r = integrate_path(c, LoadingPath::triaxial_compression);
    ASSERT_TRUE(r.stationary) << r.stop_reason;
    EXPECT_NEAR(r.stress_ratio, failure_stress_ratio(q.friction_angle), 1e-8);
    EXPECT_NEAR(r.friction_angle, q.friction_angle, 1e-7);
    EXPECT_NEAR(r.dilatancy_angle, q.dilatancy_angle, 1e-7);
    EXPECT_NEAR(r.initial_stiffness_ratio, q.stiffness_ratio, 1e-8 * q.stiffness_ratio);
    EXPECT_NEAR(r.initial_poisson_ratio, q.poisson_ratio, 1e-10);
    EXPECT_LT(stationary_residual(c, r), 1e-10);
  }
}

TEST(Admissibility, BiaxialCalibrationIsStationaryInPlaneStrain)
{
  const BiaxialQuantities q{200, 35, 10, 0.2};
  const BiaxialSolution s = calibrate_biaxial_unique(q);
  const PathResponse r = integrate_path(s.constants, LoadingPath::plane_strain_biaxial);
  ASSERT_TRUE(r.stationary);
  EXPECT_NEAR(r.axial_over_lateral, failure_stress_ratio(35.0), 1e-8);
  EXPECT_NEAR(r.out_of_plane_over_lateral, s.out_of_plane_ratio, 1e-8);
  EXPECT_NEAR(r.dilatancy_angle, 10.0, 1e-7);
  EXPECT_NEAR(r.initial_stiffness_ratio, 200.0, 1e-8);
  EXPECT_NEAR(r.initial_poisson_ratio, 0.2, 1e-10);
  bool warning = true;
  const std::string line =
      admissibility_summary(s.constants, warning, CalibrationTest::biaxial, 35.0);
  EXPECT_FALSE(warning) << line;
  EXPECT_NE(line.find("PS phi = 35.0"), std::string::npos) << line;
}

TEST(Admissibility, DegenerateConstantsHaveNoStationaryState)
{
  // the constants the triaxial link derives from the 3D DEM biaxial: the
  // plane-strain stress ratio grows without bound
  const HypoplasticConstants dem3d{-75.4, -190.8, -819.5, -182.9};
  const PathResponse r = integrate_path(dem3d, LoadingPath::plane_strain_biaxial);
  EXPECT_FALSE(r.stationary);
  EXPECT_FALSE(r.stop_reason.empty());
  EXPECT_GT(r.stress_ratio, 1e5);
  // without the C4 term nothing limits the stress ratio at all
  const HypoplasticConstants no_c4{-55.56, -142.55, -523.67, 0.0};
  for (LoadingPath p :
       {LoadingPath::triaxial_compression, LoadingPath::plane_strain_biaxial})
    EXPECT_FALSE(integrate_path(no_c4, p).stationary) << path_name(p);
  bool warning = false;
  const std::string line = admissibility_summary(dem3d, warning);
  EXPECT_TRUE(warning);
  EXPECT_NE(line.find("PS no stationary state"), std::string::npos) << line;
  EXPECT_NE(format_admissibility_report(check_admissibility(dem3d))
                .find("no stationary state up to 50 % axial strain"),
            std::string::npos);
}

TEST(Admissibility, WarnsWhenPlaneStrainMobilisesAnotherAngle)
{
  bool warning = false;
  const std::string line =
      admissibility_summary(table61_normal, warning, CalibrationTest::triaxial, 35.0);
  EXPECT_TRUE(warning) << line;
  EXPECT_NE(line.find("57.1"), std::string::npos) << line;
  // given directly (no calibrated angle), the same constants pass
  admissibility_summary(table61_normal, warning);
  EXPECT_FALSE(warning);
}
