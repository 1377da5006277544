#include "material/calibration.h"

#include "material/admissibility.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

using namespace cosserat::material;

TEST(Calibration, ReproducesTable61NormalElements)
{
  const auto c = calibrate({200.0, 35.0, 10.0, 0.2});
  EXPECT_NEAR(c.C1, -55.56, 0.005);
  EXPECT_NEAR(c.C2, -142.55, 0.005);
  EXPECT_NEAR(c.C3, -523.67, 0.005);
  EXPECT_NEAR(c.C4, -151.01, 0.005);
}

TEST(Calibration, SatisfiesItsFourConditionsFromTheRateLaw)
{
  // residuals come from inserting the test states into eq. 3.27 directly
  for (double E : {50.0, 90.0, 200.0, 800.0})
    for (double phi : {20.0, 30.0, 35.0, 45.0})
      for (double psi : {-5.0, 0.0, 10.0, 30.0})
        for (double nu : {0.0, 0.1, 0.2, 0.3})
        {
          const TriaxialQuantities q{E, phi, psi, nu};
          const auto r = calibration_residuals(q, calibrate(q));
          for (double x : r)
            EXPECT_LT(std::abs(x), 1e-10) << E << " " << phi << " " << psi << " " << nu;
        }
}

TEST(Calibration, ResidualsDetectWrongConstants)
{
  const TriaxialQuantities q{200.0, 35.0, 10.0, 0.2};
  auto c = calibrate(q);
  c.C3 *= 1.01;
  const auto r = calibration_residuals(q, c);
  EXPECT_GT(std::abs(r[2]), 1e-3);
}

TEST(Calibration, FailureStressRatio)
{
  EXPECT_NEAR(failure_stress_ratio(30.0), 3.0, 1e-12);
  EXPECT_NEAR(failure_stress_ratio(35.0), 3.690172, 1e-6);
}

TEST(Calibration, RefusesBadQuantitiesNamingThem)
{
  auto message = [](TriaxialQuantities q)
  {
    try
    {
      calibrate(q);
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({200, 0, 10, 0.2}).find("friction angle"), std::string::npos);
  EXPECT_NE(message({200, 90, 10, 0.2}).find("friction angle"), std::string::npos);
  EXPECT_NE(message({200, 35, 10, 0.5}).find("Poisson ratio"), std::string::npos);
  EXPECT_NE(message({200, 35, 10, -0.1}).find("Poisson ratio"), std::string::npos);
  EXPECT_NE(message({-1, 35, 10, 0.2}).find("stiffness ratio"), std::string::npos);
  EXPECT_NE(message({NAN, 35, 10, 0.2}).find("stiffness ratio"), std::string::npos);
  EXPECT_NE(message({200, 35, 95, 0.2}).find("dilatancy angle"), std::string::npos);
}

namespace
{
constexpr double pi = 3.14159265358979323846;

/// Eq. 3.27 on full 3x3 tensors, written out independently of the library:
/// T' = C1 trT D + C2 trD T + C3 tr(TD)/trT T + C4 |D| (T + T*).
using M3 = std::array<std::array<double, 3>, 3>;
M3 rate_327_tensor(const HypoplasticConstants& c, const M3& T, const M3& D)
{
  double trT = 0, trD = 0, TD = 0, DD = 0;
  for (int i = 0; i < 3; ++i)
  {
    trT += T[i][i];
    trD += D[i][i];
    for (int j = 0; j < 3; ++j)
    {
      TD += T[i][j] * D[j][i];
      DD += D[i][j] * D[i][j];
    }
  }
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
    {
      const double Tstar = T[i][j] - (i == j ? trT / 3.0 : 0.0);
      r[i][j] = c.C1 * trT * D[i][j] + c.C2 * trD * T[i][j] + c.C3 * TD / trT * T[i][j] +
                c.C4 * std::sqrt(DD) * (T[i][j] + Tstar);
    }
  return r;
}

M3 diagonal(double a, double b, double c)
{
  return {{{a, 0, 0}, {0, b, 0}, {0, 0, c}}};
}
} // namespace

TEST(BiaxialCalibration, SatisfiesItsFiveConditionsInTheRateLaw)
{
  int checked = 0;
  for (double E : {50.0, 200.0, 800.0})
    for (double phi : {25.0, 35.0, 45.0})
      for (double psi : {0.0, 10.0, 20.0})
        for (double nu : {0.1, 0.3, 0.5})
        {
          const BiaxialQuantities q{E, phi, psi, nu};
          const BiaxialCalibration cal = calibrate_biaxial(q);
          for (const auto& s : cal.solutions)
          {
            if (!s.physical)
              continue;
            const auto& c = s.constants;
            // The test's states, at a lateral stress of -100 kPa (the law is
            // homogeneous, so any value must work), inserted into eq. 3.27.
            const double sc = -100.0, e1 = -1e-3;
            const double Rf =
                (1 + std::sin(phi * pi / 180)) / (1 - std::sin(phi * pi / 180));
            // plane-strain dilatancy: sin psi = eps_v_rate/|eps1_rate - eps2_rate|
            const double sp = std::sin(psi * pi / 180);
            const double e2f = -e1 * (1 + sp) / (1 - sp);
            EXPECT_NEAR(sp, (e1 + e2f) / std::abs(e1 - e2f), 1e-14);
            const M3 start =
                rate_327_tensor(c, diagonal(sc, sc, sc), diagonal(e1, -nu * e1, 0));
            const M3 fail =
                rate_327_tensor(c, diagonal(Rf * sc, sc, s.out_of_plane_ratio * sc),
                                diagonal(e1, e2f, 0));
            const double scale = E * std::abs(sc * e1);
            EXPECT_LT(std::abs(start[0][0] / e1 - E * std::abs(sc)) / (E * std::abs(sc)),
                      1e-10);
            EXPECT_LT(std::abs(start[1][1]) / scale, 1e-10);
            for (int i = 0; i < 3; ++i)
              EXPECT_LT(std::abs(fail[i][i]) / scale, 1e-10)
                  << E << " " << phi << " " << psi << " " << nu << " component " << i;
            // and the library's own residuals agree
            for (double r : biaxial_calibration_residuals(q, c, s.out_of_plane_ratio))
              EXPECT_LT(std::abs(r), 1e-10);
            ++checked;
          }
        }
  EXPECT_GT(checked, 60);
}

TEST(BiaxialCalibration, ResidualsDetectAWrongOutOfPlaneStress)
{
  const BiaxialQuantities q{200.0, 35.0, 10.0, 0.2};
  const BiaxialSolution s = calibrate_biaxial_unique(q);
  const auto r =
      biaxial_calibration_residuals(q, s.constants, 1.01 * s.out_of_plane_ratio);
  EXPECT_GT(std::abs(r[4]), 1e-4);
}

TEST(BiaxialCalibration, RecoversConstantsFromTheirOwnPlaneStrainResponse)
{
  // Table 6.1 normal constants -> their plane-strain biaxial quantities (the
  // admissibility report) -> biaxial calibration: the same constants back,
  // and the out-of-plane ratio of the stationary state.
  const HypoplasticConstants table{-55.56, -142.55, -523.67, -151.01};
  const PathResponse ps = integrate_path(table, LoadingPath::plane_strain_biaxial);
  ASSERT_TRUE(ps.stationary);
  const BiaxialSolution s =
      calibrate_biaxial_unique({ps.initial_stiffness_ratio, ps.friction_angle,
                                ps.dilatancy_angle, ps.initial_poisson_ratio});
  EXPECT_NEAR(s.constants.C1, table.C1, 1e-6);
  EXPECT_NEAR(s.constants.C2, table.C2, 1e-6);
  EXPECT_NEAR(s.constants.C3, table.C3, 1e-5);
  EXPECT_NEAR(s.constants.C4, table.C4, 1e-6);
  EXPECT_NEAR(s.out_of_plane_ratio, ps.out_of_plane_over_lateral, 1e-8);
}

TEST(BiaxialCalibration, DilatancyConventionOfPlaneStrain)
{
  // nu_f = -eps2_rate/eps1_rate; no volume change at psi = 0
  EXPECT_DOUBLE_EQ(plane_strain_failure_poisson_ratio(0.0), 1.0);
  const double nf = plane_strain_failure_poisson_ratio(30.0);
  EXPECT_NEAR((nf - 1.0) / (nf + 1.0), 0.5, 1e-14);
}

TEST(BiaxialCalibration, RefusesBadQuantitiesNamingThem)
{
  auto message = [](BiaxialQuantities q)
  {
    try
    {
      calibrate_biaxial(q);
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({200, 0, 10, 0.2}).find("friction angle"), std::string::npos);
  EXPECT_NE(message({200, 35, 10, 1.0}).find("Poisson ratio"), std::string::npos);
  EXPECT_NE(message({0, 35, 10, 0.2}).find("stiffness ratio"), std::string::npos);
  EXPECT_NE(message({200, 35, -90, 0.2}).find("dilatancy angle"), std::string::npos);
  // in-plane Poisson ratios up to 1 are plane-strain values, accepted here
  EXPECT_EQ(message({200, 35, 10, 0.6}), "no error");
}
