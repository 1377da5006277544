#include "material/calibration.h"

#include <gtest/gtest.h>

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
