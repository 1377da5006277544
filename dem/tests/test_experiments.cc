// Small biaxial and simple shear runs: the servo reaches the confining
// stress, the averaged stress matches the wall stresses, the stress-boundary
// balls carry the lateral load, and the extraction of Table 3.1 works.
#include "dem/app/calibration_link.h"
#include "dem/engine/averaging.h"
#include "dem/engine/experiments.h"

#ifdef COSSERAT_DEM_WITH_MATERIAL
#include "material/calibration.h"
#include "material/hypoplastic_law.h"
#include "point/strain_path_driver.h"
#endif

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>

using namespace cosserat::dem;

namespace
{
ExperimentParameters small_test(unsigned int n)
{
  ExperimentParameters p;
  p.generation.n_particles = n;
  p.generation.pore_ratio = 0.2;
  p.generation.expansion_stages = 10;
  p.generation.steps_per_stage = 100;
  p.generation.max_relaxation_steps = 5000;
  // Quasi-static, locally damped tests: 0.2 (as the shipped biaxial input
  // files) is stable here and four times faster than the energy-conserving
  // default, which undamped free motion needs (docs/dem.md, time step).
  p.generation.time_step_safety = 0.2;
  p.generation_friction = 0.0;
  p.confining_stress = 1e6;
  p.strain_rate = 10.0;
  p.final_strain = 0.03;
  p.output_strain_interval = 0.001;
  p.snapshot_strain_interval = 0;
  p.progress_interval = 1e9;
  return p;
}

ContactParameters stiff_contacts()
{
  ContactParameters c;
  c.normal_stiffness = 2e8;
  c.local_damping = 0.7;
  c.friction = 0.5;
  return c;
}
} // namespace

// Study of the servo's integral gain (docs/dem.md): DEM_SERVO_STUDY=1.
TEST(DemExperiments, ServoGainStudyIsRunOnRequest)
{
  const char* on = std::getenv("DEM_SERVO_STUDY");
  if (!on)
    GTEST_SKIP();
  for (int dim3 = 0; dim3 < 2; ++dim3)
    for (double gain : {0.0, 0.002, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3})
    {
      auto p = small_test(dim3 ? 400 : 300);
      p.servo_integral_gain = gain;
      double worst = 0, worst_late = 0;
      if (!dim3)
      {
        Simulation<2> sim(stiff_contacts());
        sim.set_threads(1);
        ExperimentObserver<2> obs;
        obs.row = [&](const TestRow& r)
        {
          worst = std::max(worst, std::abs(r.servo_error));
          if (-r.eps_axial > 0.005)
            worst_late = std::max(worst_late, std::abs(r.servo_error));
        };
        run_biaxial_test<2>(sim, p, obs);
      }
      else
      {
        p.generation.pore_ratio = 0.67;
        auto c = stiff_contacts();
        c.normal_stiffness = 5e5;
        Simulation<3> sim(c);
        sim.set_threads(1);
        ExperimentObserver<3> obs;
        obs.row = [&](const TestRow& r)
        {
          worst = std::max(worst, std::abs(r.servo_error));
          if (-r.eps_axial > 0.005)
            worst_late = std::max(worst_late, std::abs(r.servo_error));
        };
        run_biaxial_test<3>(sim, p, obs);
      }
      std::cout << (dim3 ? "3D" : "2D") << " gain " << gain << ": worst " << worst
                << ", after 0.5 % " << worst_late << std::endl;
    }
}

TEST(DemExperiments, ServoWallsSettleAtTheDefaultTimeStep)
{
  // At the default step (safety 0.05) the walls' dashpots react more to a
  // wall speed than their springs do in one step (b > k dt). A servo gain
  // from k alone then made the walls chatter at their speed limit, two
  // steps per period, 8 % off the target for the whole isotropic stage.
  for (const bool simple_shear : {false, true})
  {
    auto c = stiff_contacts();
    c.normal_stiffness = 1e9;
    c.wall_friction = simple_shear ? 0.577 : 0.0;
    Simulation<2> sim(c);
    sim.set_threads(1);
    auto p = small_test(300);
    p.generation.time_step_safety = default_time_step_safety;
    p.confining_stress = 6e6;
    p.max_isotropic_steps = 20000;
    p.final_strain = 0.001;
    const auto s = simple_shear ? run_simple_shear_test<2>(sim, p, {})
                                : run_biaxial_test<2>(sim, p, {});
    EXPECT_TRUE(s.isotropic_converged) << (simple_shear ? "simple shear" : "biaxial");
    EXPECT_LT(s.isotropic_steps, 10000u);
  }
}

TEST(DemExperiments, BiaxialTestIn2DKeepsTheLateralStressWithServoWalls)
{
  Simulation<2> sim(stiff_contacts());
  sim.set_threads(1);
  std::vector<TestRow> rows;
  ExperimentObserver<2> obs;
  obs.row = [&](const TestRow& r) { rows.push_back(r); };
  const auto p = small_test(300);
  const auto s = run_biaxial_test<2>(sim, p, obs);
  EXPECT_TRUE(s.isotropic_converged);
  ASSERT_GE(rows.size(), 25u);
  // Isotropic start: both wall stresses at the confining stress.
  EXPECT_NEAR(rows.front().sigma_axial / -1e6, 1.0, 0.02);
  EXPECT_NEAR(rows.front().sigma_lateral / -1e6, 1.0, 0.02);
  // The servo keeps the lateral stress while the axial stress rises.
  double peak_ratio = 0;
  for (const auto& r : rows)
  {
    EXPECT_NEAR(r.sigma_lateral / -1e6, 1.0, 0.1) << "eps_axial " << r.eps_axial;
    peak_ratio = std::max(peak_ratio, r.sigma_axial / r.sigma_lateral);
  }
  EXPECT_GT(peak_ratio, 1.5);
  // The servo (eq. 2.14 plus its integral part) holds the target within 1 %
  // through the dilation (12 % with the proportional servo alone, 0.31 %
  // with the default integral gain), and the row reports that error.
  double worst = 0, worst_at = 0, mean = 0;
  for (const auto& r : rows)
  {
    mean += r.servo_error / rows.size();
    EXPECT_NEAR(r.servo_error, -r.sigma_lateral / 1e6 - 1, 1e-12);
    if (std::abs(r.servo_error) > worst)
    {
      worst = std::abs(r.servo_error);
      worst_at = r.eps_axial;
    }
  }
  std::cout << "2D servo: worst error " << worst << " at eps_axial " << worst_at
            << std::endl;
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(worst, 0.0);
  // No lag behind the dilation: the mean error is 0.40 % with an integral
  // gain of 0.01 (the earlier default), 0.02 % with 0.2.
  EXPECT_LT(std::abs(mean), 0.001);
  EXPECT_NEAR(rows.back().eps_axial, -0.03, 0.002);
  EXPECT_GT(rows.back().eps_lateral, 0.0);

  // Averaged stress (eq. 2.16) in the middle against the wall stresses.
  Vec<2> lo{{1e300, 1e300}}, hi{{-1e300, -1e300}};
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
    for (int d = 0; d < 2; ++d)
    {
      lo[d] = std::min(lo[d], sim.positions()[i][d]);
      hi[d] = std::max(hi[d], sim.positions()[i][d]);
    }
  const Vec<2> c = 0.5 * (lo + hi);
  const double width = hi[0] - lo[0];
  const auto a = average_stress<2>(sim, c, 0.8 * width);
  // 300 disks and a dynamic rate: agreement within 15 %.
  EXPECT_NEAR(a.sigma[0][0] / rows.back().sigma_lateral, 1.0, 0.15);
  EXPECT_NEAR(a.sigma[1][1] / rows.back().sigma_axial, 1.0, 0.15);
  EXPECT_LT(a.skew, 0.1 * std::abs(a.sigma_1));

  // Table 2.1 study: the stress is less symmetric for smaller averaging diameters.
  const auto study = stress_asymmetry_study<2>(sim, lo, hi);
  ASSERT_EQ(study.size(), 3u);
  EXPECT_GT(study[2].inside_s_sigma1, study[0].inside_s_sigma1); // 1.2 d50 vs 4 d50
  EXPECT_GT(study[2].outside_s_sigma1, study[0].outside_s_sigma1);
  EXPECT_GT(study[0].n_inside, 0u);
}

TEST(DemExperiments, StressBoundaryBallsCarryTheLateralLoad)
{
  Simulation<2> sim(stiff_contacts());
  sim.set_threads(1);
  std::vector<TestRow> rows;
  ExperimentObserver<2> obs;
  obs.row = [&](const TestRow& r) { rows.push_back(r); };
  auto p = small_test(300);
  p.lateral_boundary = LateralBoundary::boundary_balls;
  p.final_strain = 0.02;
  run_biaxial_test<2>(sim, p, obs);
  ASSERT_GE(rows.size(), 15u);
  EXPECT_FALSE(sim.walls()[0].active);
  // Equilibrium of the sample: the boundary forces sum to P times the height.
  const auto side = find_boundary_balls<2>(sim);
  double right = 0, left = 0;
  int n_right = 0, n_left = 0;
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    if (side[i] > 0)
    {
      right += 2 * sim.radii()[i] * p.confining_stress;
      ++n_right;
    }
    if (side[i] < 0)
    {
      left += 2 * sim.radii()[i] * p.confining_stress;
      ++n_left;
    }
  }
  const double height = sim.walls()[3].point[1] - sim.walls()[2].point[1];
  EXPECT_GT(n_right, 5);
  EXPECT_GT(n_left, 5);
  // Eq. 2.15 loads only the exposed balls, which leave gaps along a side:
  // they carry a part of P times the side, and the CSV reports that part.
  for (double load : {left, right})
  {
    EXPECT_GT(load / (p.confining_stress * height), 0.2);
    EXPECT_LT(load / (p.confining_stress * height), 1.0);
  }
  EXPECT_NEAR(rows.back().sigma_lateral / (-0.5 * (left + right) / height), 1.0, 0.1);
  // A deviator develops: the axial stress exceeds the lateral stress the
  // boundary balls carry (this 300-disk sample: 1.5 times at 2 % strain).
  EXPECT_GT(rows.back().sigma_axial / rows.back().sigma_lateral, 1.3);
}

TEST(DemExperiments, TributaryStressBoundaryCarriesThePressure)
{
  Simulation<2> sim(stiff_contacts());
  sim.set_threads(1);
  std::vector<TestRow> rows;
  ExperimentObserver<2> obs;
  obs.row = [&](const TestRow& r) { rows.push_back(r); };
  auto p = small_test(300);
  p.lateral_boundary = LateralBoundary::boundary_balls;
  p.boundary_force = BoundaryForce::tributary_area;
  p.final_strain = 0.02;
  run_biaxial_test<2>(sim, p, obs);
  ASSERT_GE(rows.size(), 15u);
  for (const auto& r : rows)
    EXPECT_NEAR(r.sigma_lateral / -1e6, 1.0, 1e-3);
  // Each side's forces sum to P times the height, pointing inwards.
  const double height = sim.walls()[3].point[1] - sim.walls()[2].point[1];
  const auto f = tributary_boundary_forces<2>(
      sim, p.confining_stress, sim.walls()[2].point[1], sim.walls()[3].point[1]);
  double in_from_left = 0, in_from_right = 0;
  for (double fi : f)
    (fi > 0 ? in_from_left : in_from_right) += fi;
  EXPECT_NEAR(in_from_left / (p.confining_stress * height), 1.0, 1e-9);
  EXPECT_NEAR(-in_from_right / (p.confining_stress * height), 1.0, 1e-9);
  EXPECT_LT(rows.back().sigma_axial, -1.3e6);
}

// The stress boundary's volume from the boundary balls: a block sliding along
// a band keeps it (the outer extent counted 30 % dilation here), and in a
// wall-bounded biaxial test it follows the walls' volumetric strain.
TEST(DemExperiments, BoundaryBallVolumeIgnoresASlidingBlock)
{
  Simulation<2> lattice;
  const double r = 0.5e-3;
  for (int row = 0; row < 20; ++row)
    for (int col = 0; col < 10; ++col)
      lattice.add_particle({{(col + 0.5) * 2 * r, (row + 0.5) * 2 * r}}, r);
  const double W = 20 * r, H = 40 * r;
  EXPECT_NEAR(boundary_ball_volume<2>(lattice, 0, H) / (W * H), 1.0, 1e-12);
  for (std::size_t i = 0; i < lattice.n_particles(); ++i)
    if (lattice.positions()[i][1] > 0.5 * H)
      lattice.positions()[i][0] += 0.3 * W;
  // Only the slab at the slip plane sees both blocks: 1.5 % of the volume
  // (the outer extent: 30 %).
  EXPECT_NEAR(boundary_ball_volume<2>(lattice, 0, H) / (W * H), 1.0, 0.02);

  Simulation<2> sim(stiff_contacts());
  sim.set_threads(1);
  std::vector<double> eps_walls, eps_balls;
  double v0 = 0;
  ExperimentObserver<2> obs;
  obs.row = [&](const TestRow& row)
  {
    const double v =
        boundary_ball_volume<2>(sim, sim.walls()[2].point[1], sim.walls()[3].point[1]);
    if (v0 == 0)
      v0 = v;
    eps_walls.push_back(row.eps_vol);
    eps_balls.push_back(v / v0 - 1);
  };
  run_biaxial_test<2>(sim, small_test(300), obs);
  ASSERT_GE(eps_walls.size(), 25u);
  double largest = 0;
  for (std::size_t k = 0; k < eps_walls.size(); ++k)
  {
    EXPECT_NEAR(eps_balls[k], eps_walls[k], 2e-3) << k;
    largest = std::max(largest, std::abs(eps_walls[k]));
  }
  EXPECT_GT(largest, 5e-3); // the sample did change its volume
}

// Issue 10, §4: an isotropic compression of the same sample, 1 -> 2 MPa,
// with the tributary-area stress boundary (volume from the boundary balls)
// and with servo walls (volume of the box, and of its boundary balls).
TEST(DemExperiments, StressBoundaryIsotropicCompressionMatchesWalls)
{
  // The sample at the end of the isotropic stage at 1 MPa: taken at the
  // first row of the loading stage, before any loading step.
  struct Stop
  {
  };
  Simulation<2> sim(stiff_contacts());
  sim.set_threads(1);
  auto p = small_test(300);
  std::unique_ptr<Simulation<2>> at_start;
  ExperimentObserver<2> obs;
  obs.row = [&](const TestRow&)
  {
    at_start = std::make_unique<Simulation<2>>(sim);
    throw Stop{};
  };
  EXPECT_THROW(run_biaxial_test<2>(sim, p, obs), Stop);
  ASSERT_TRUE(at_start);
  p.boundary_force = BoundaryForce::tributary_area;
  p.stress_tolerance = 5e-3;
  // With friction 0.5 the unbalanced force ratio levels off near 0.03 (it
  // stays there over 2e5 steps, with the servo stresses within 1e-3).
  p.generation.unbalanced_force_threshold = 0.05;
  Simulation<2> walls = *at_start, balls = *at_start;
  const auto w = isotropic_compression<2>(walls, p, 2e6, LateralBoundary::servo_walls);
  const auto b = isotropic_compression<2>(balls, p, 2e6, LateralBoundary::boundary_balls);
  // The walls' sample measured by its boundary balls: separates the volume
  // measure from the mechanics of the boundary.
  auto ball_volume = [](const Simulation<2>& s)
  { return boundary_ball_volume<2>(s, s.walls()[2].point[1], s.walls()[3].point[1]); };
  const double eps_walls_by_balls = ball_volume(walls) / ball_volume(*at_start) - 1;
  std::cout << "walls' sample, boundary-ball volume: eps_v " << eps_walls_by_balls
            << std::endl;
  std::cout << "isotropic 1 -> 2 MPa: eps_v walls " << w.eps_vol << " (" << w.steps
            << " steps), stress boundary " << b.eps_vol << " (" << b.steps
            << " steps), boundary-ball volume over the box at 1 MPa "
            << b.volume_start / w.volume_start << "; stress errors " << w.stress_error
            << ", " << b.stress_error << ", unbalanced " << w.unbalanced_ratio << ", "
            << b.unbalanced_ratio << std::endl;
  EXPECT_TRUE(w.converged);
  EXPECT_TRUE(b.converged);
  EXPECT_LT(w.eps_vol, -5e-3); // a real compression (-1.15 %)
  // Measured the same way (boundary balls), the stress boundary compresses
  // the sample as the walls do: -1.027 % against -1.038 % (1 % apart, the
  // two runs rearrange differently; 3 % allowed).
  EXPECT_NEAR(b.eps_vol / eps_walls_by_balls, 1.0, 0.03);
  // The box of the walls also counts the growth of the wall overlaps (about
  // 2 x 1 MPa x d / k_n over the width, ~0.1 % in eps_v): the box reads
  // -1.148 %, 10 % more than the boundary balls.
  EXPECT_GT(b.eps_vol / w.eps_vol, 0.85);
  EXPECT_LT(b.eps_vol / w.eps_vol, 1.0);
}

TEST(DemExperiments, SimpleShearWithRotatingWallsMobilisesFriction)
{
  auto c = stiff_contacts();
  c.wall_friction = 0.5;
  Simulation<2> sim(c);
  sim.set_threads(1);
  std::vector<TestRow> rows;
  ExperimentObserver<2> obs;
  obs.row = [&](const TestRow& r) { rows.push_back(r); };
  auto p = small_test(300);
  p.aspect_ratio = 0.5;
  p.final_strain = 0.05;
  run_simple_shear_test<2>(sim, p, obs);
  ASSERT_GE(rows.size(), 40u);
  EXPECT_NEAR(rows.back().gamma, 0.05, 0.002);
  // The side walls turned by atan(gamma).
  EXPECT_NEAR(std::atan2(sim.walls()[0].normal[1], sim.walls()[0].normal[0]),
              -std::atan(0.05), 1e-3);
  // The vertical stress is kept; the shear stress builds up.
  EXPECT_NEAR(rows.back().sigma_axial / -1e6, 1.0, 0.15);
  EXPECT_GT(rows.back().tau / 1e6, 0.1);
}

TEST(DemExperiments, BiaxialTestIn3DRunsBetweenPlaneStrainWalls)
{
  auto c = stiff_contacts();
  c.normal_stiffness = 5e5; // 3D contacts in N/m
  Simulation<3> sim(c);
  sim.set_threads(2);
  std::vector<TestRow> rows;
  ExperimentObserver<3> obs;
  obs.row = [&](const TestRow& r) { rows.push_back(r); };
  auto p = small_test(400);
  p.generation.pore_ratio = 0.67;
  p.depth_in_diameters = 3;
  p.confining_stress = 1e5;
  p.strain_rate = 2.0;
  p.final_strain = 0.005;
  const auto s = run_biaxial_test<3>(sim, p, obs);
  EXPECT_TRUE(s.isotropic_converged);
  ASSERT_GE(rows.size(), 5u);
  EXPECT_NEAR(rows.front().sigma_lateral / -1e5, 1.0, 0.02);
  EXPECT_NEAR(rows.front().sigma_axial / -1e5, 1.0, 0.02);
  // Within 1 % in every row, the start-up included: the axial wall
  // accelerates over Axial start-up steps (with a jump of its speed from 0
  // the first row after 0.01 % strain read 1.18 %).
  double worst = 0, worst_at = 0;
  for (const auto& r : rows)
  {
    EXPECT_NEAR(r.servo_error, 0.0, 0.01) << "eps_axial " << r.eps_axial;
    if (std::abs(r.servo_error) > worst)
    {
      worst = std::abs(r.servo_error);
      worst_at = r.eps_axial;
    }
  }
  std::cout << "3D servo: worst error " << worst << " at eps_axial " << worst_at
            << std::endl;
  EXPECT_NEAR(rows.back().eps_axial, -0.005, 2e-4);
  // Plane strain: the y walls did not move, yet carry stress.
  EXPECT_LT(rows.back().sigma_plane, -0.3e5);
  EXPECT_LT(rows.back().sigma_axial, rows.back().sigma_lateral);
}

TEST(DemExperiments, SimpleShearIn3DReachesAPeakShearResistance)
{
  auto c = stiff_contacts();
  c.normal_stiffness = 5e5;
  c.wall_friction = 0.5;
  Simulation<3> sim(c);
  sim.set_threads(2);
  std::vector<TestRow> rows;
  ExperimentObserver<3> obs;
  obs.row = [&](const TestRow& r) { rows.push_back(r); };
  auto p = small_test(400);
  p.generation.pore_ratio = 0.67;
  p.depth_in_diameters = 3;
  p.aspect_ratio = 0.5;
  p.confining_stress = 1e5;
  p.strain_rate = 5.0;
  p.final_strain = 0.02;
  run_simple_shear_test<3>(sim, p, obs);
  ASSERT_GE(rows.size(), 15u);
  // Side walls turned about the y axis by atan(gamma): normal (cos, 0, -sin).
  EXPECT_NEAR(sim.walls()[0].normal[2], -std::sin(std::atan(0.02)), 1e-4);
  EXPECT_NEAR(sim.walls()[0].normal[1], 0.0, 1e-12);
  EXPECT_NEAR(rows.back().sigma_axial / -1e5, 1.0, 0.3);
  // The shear resistance is mobilised in the direction of shearing: a peak
  // tau/sigma_n of a granular friction, and a positive mean. (The last row's
  // tau is no test: this loose 400-sphere sample softens to a few kPa, and
  // the sign there changes with round-off.)
  double tau_max = 0, tau_mean = 0;
  for (const auto& r : rows)
  {
    tau_max = std::max(tau_max, r.tau);
    tau_mean += r.tau / rows.size();
  }
  EXPECT_GT(tau_max / 1e5, 0.2);
  EXPECT_LT(tau_max / 1e5, 0.6);
  EXPECT_GT(tau_mean / 1e5, 0.05);
}

TEST(DemCalibrationLink, ExtractsTable31QuantitiesFromACurve)
{
  // Piecewise-linear curve: deviator E e up to 0.5 %, hardening to the peak
  // ratio 4.25 at 2 %, softening after; lateral strain 0.2 e before the peak,
  // slope 2.5 after (dilation rate 1.5).
  const double sc = -6000, E = 90 * 6000, qy = E * 0.005, qf = 3.25 * 6000;
  std::vector<CurvePoint> c;
  for (int k = 0; k <= 60; ++k)
  {
    const double e = 0.001 * k; // compression positive magnitude
    const double q = e <= 0.005  ? E * e
                     : e <= 0.02 ? qy + (qf - qy) * (e - 0.005) / 0.015
                                 : qf * (1 - 0.5 * (e - 0.02));
    const double el = e <= 0.02 ? 0.2 * e : 0.2 * 0.02 + 2.5 * (e - 0.02);
    c.push_back({-e, el, -e + el, sc - q, sc, 0.6});
  }
  const auto q = extract_quantities(c, 0.15, 0.0015);
  EXPECT_NEAR(q.stiffness_ratio, 90, 1e-9);
  EXPECT_EQ(q.n_initial_points, 6u); // 0 .. 0.5 %
  EXPECT_NEAR(q.poisson_ratio, 0.2, 1e-9);
  EXPECT_NEAR(q.peak_stress_ratio, 4.25, 1e-9);
  EXPECT_NEAR(q.friction_angle, std::asin(3.25 / 5.25) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(q.peak_axial_strain, -0.02, 1e-12);
  // Window 1.9 .. 2.1 %: the mean of the rates -0.8 (before) and 1.5 (after).
  EXPECT_EQ(q.n_window_points, 3u);
  EXPECT_NEAR(q.dilation_rate, 0.35, 1e-9);
  EXPECT_NEAR(q.dilatancy_angle, std::atan(0.35) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(q.plane_strain_dilatancy_angle, std::asin(0.35 / 2.35) * 180 / M_PI, 1e-9);
  // An exact line: no uncertainty; the fit range is reported.
  EXPECT_NEAR(q.initial_modulus_error, 0.0, 1e-6 * E);
  EXPECT_NEAR(q.fit_strain_end, 0.005, 1e-12);

  // A stated strain range with scatter: E_i by least squares with its standard
  // error. Deviator E e + 0.2 % of E*0.005 alternating noise on 0 .. 0.3 %.
  std::vector<CurvePoint> noisy;
  for (int k = 0; k <= 60; ++k)
  {
    const double e = 0.0001 * k;
    const double q_k = E * e + (k % 2 ? 1 : -1) * (k > 0) * 0.002 * E * 0.005;
    noisy.push_back({-e, 0.2 * e, -0.8 * e, sc - q_k, sc, 0.6});
  }
  for (int k = 1; k <= 100; ++k) // then a peak
    noisy.push_back({-0.006 - 0.001 * k, 0.2 * 0.006, -0.8 * 0.006,
                     sc - E * 0.006 * (1 + 0.01 * k), sc, 0.6});
  const auto qn = extract_quantities(noisy, 0.3, 0.005, 0.003);
  EXPECT_EQ(qn.n_initial_points, 31u); // 0 .. 0.3 % every 0.01 %
  EXPECT_NEAR(qn.fit_strain_end, 0.003, 1e-12);
  EXPECT_NEAR(qn.stiffness_ratio, 90, 0.5);
  EXPECT_GT(qn.initial_modulus_error, 0.0);
  EXPECT_LT(qn.initial_modulus_error, 0.01 * E);
  // A wrong fit would be off by more than its error: the error is meaningful.
  EXPECT_LT(std::abs(qn.initial_modulus - E), 3 * qn.initial_modulus_error);
}

#ifdef COSSERAT_DEM_WITH_MATERIAL
TEST(DemCalibrationLink, PlaneStrainCurveIsCalibratedInPlaneStrain)
{
  // A plane-strain curve produced by the material point itself (constants
  // calibrated from 200/35/10/0.2 in plane strain): the link must use the
  // plane-strain calibration, say so in the material section, and predict
  // the curve's own peak with the material point on the same test.
  const auto s = cosserat::material::calibrate_biaxial_unique({200, 35, 10, 0.2});
  const cosserat::material::MicropolarHypoplasticLaw law(s.constants, 1.0);
  const auto rows = cosserat::point::run_strain_path(
      law, cosserat::point::standard_programme(cosserat::point::TestType::biaxial, -6000,
                                               0.6, {-0.2}, 5e-4));
  std::vector<CurvePoint> c;
  for (const auto& r : rows)
    c.push_back({r.strain[0], r.strain[1], r.strain[0] + r.strain[1], r.state.stress[0],
                 r.state.stress[1], 0.6});
  const auto q = extract_quantities(c, 0.3, 0.005);
  // the curve is stationary at its end: plane-strain psi is the stated one
  EXPECT_NEAR(q.peak_stress_ratio, cosserat::material::failure_stress_ratio(35), 1e-3);
  EXPECT_NEAR(q.plane_strain_dilatancy_angle, 10.0, 0.05);
  const auto dir = std::filesystem::temp_directory_path() / "cosserat_dem_link_ps";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  LinkOptions o;
  o.plots = false;
  const std::string report = run_calibration_link(c, o, dir.string());
  EXPECT_NE(report.find("Plane-strain biaxial calibration"), std::string::npos) << report;
  EXPECT_NE(report.find("Admissibility of C1..C4"), std::string::npos) << report;
  std::ifstream m(dir / "calibrated_material.prm");
  const std::string section((std::istreambuf_iterator<char>(m)), {});
  EXPECT_NE(section.find("Constants given as    = biaxial quantities"), std::string::npos)
      << section;
  // the material point on the DEM's test reaches the curve's peak ratio
  std::ifstream mp(dir / "material_point_biaxial.csv");
  std::string line, last;
  while (std::getline(mp, line))
    if (!line.empty() && line[0] != '#')
      last = line;
  const double ratio = std::stod(last.substr(last.rfind(',') + 1));
  EXPECT_NEAR(ratio, q.peak_stress_ratio, 1e-2 * q.peak_stress_ratio);
  // the seed's triaxial calibration of the same curve overshoots in plane strain
  LinkOptions t = o;
  t.test = LinkTest::triaxial;
  const std::string tri = run_calibration_link(c, t, dir.string());
  EXPECT_NE(tri.find("Triaxial calibration"), std::string::npos);
  std::filesystem::remove_all(dir);
}
#endif
