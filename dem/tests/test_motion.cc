// Single-particle motion on a wall, energy conservation and reproducibility.
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

using namespace cosserat::dem;

namespace
{
/// A ball resting on the wall z = 0 (last axis) under gravity g, at its static overlap.
template <int dim>
Simulation<dim> ball_on_wall(const ContactParameters& p, double R, double g)
{
  Simulation<dim> sim(p);
  sim.set_threads(1);
  Wall<dim> wl;
  wl.normal[dim - 1] = 1.0;
  sim.add_wall(wl);
  Vec<dim> grav{};
  grav[dim - 1] = -g;
  sim.set_gravity(grav);
  Vec<dim> x{};
  const double m = p.density * ball_volume<dim>(R);
  x[dim - 1] = R - m * g / p.normal_stiffness;
  sim.add_particle(x, R);
  sim.set_time_step(0.05 * sim.critical_time_step());
  return sim;
}

template <int dim>
void check_slide_then_roll(double inertia_factor_expected)
{
  ContactParameters p;
  p.normal_stiffness = 1e5;
  p.restitution = 0.3;
  p.wall_friction = 0.3;
  const double R = 5e-3, g = 9.81, v0 = 1.0;
  auto sim = ball_on_wall<dim>(p, R, g);
  sim.velocities()[0][0] = v0;
  // Sliding phase: v = v0 - mu g t until v = v0/(1 + f), f = I/(m R^2).
  const double f = inertia_factor_expected;
  const double t_roll = v0 * f / ((1 + f) * p.wall_friction * g);
  const double t_half = 0.5 * t_roll;
  while (sim.time < t_half)
    sim.step();
  EXPECT_NEAR(sim.velocities()[0][0], v0 - p.wall_friction * g * sim.time, 0.005 * v0);
  while (sim.time < 2.0 * t_roll)
    sim.step();
  const double v_roll = v0 / (1 + f);
  EXPECT_NEAR(sim.velocities()[0][0] / v_roll, 1.0, 0.01);
  // Rolling without sliding: v = -omega x R along the contact (omega about the third axis
  // / y).
  if constexpr (dim == 2)
    EXPECT_NEAR(-sim.spins()[0] * R / sim.velocities()[0][0], 1.0, 0.01);
  else
    EXPECT_NEAR(sim.spins()[0][1] * R / sim.velocities()[0][0], 1.0, 0.01);
}
} // namespace

TEST(DemMotion, SphereSlidesAtMuGThenRollsAtFiveSevenths)
{
  check_slide_then_roll<3>(0.4);
}

// A disk's inertia is 1/2 m r^2: it ends rolling at 2/3 of v0, not 5/7.
TEST(DemMotion, DiskSlidesAtMuGThenRollsAtTwoThirds)
{
  check_slide_then_roll<2>(0.5);
}

TEST(DemMotion, RollingResistanceBringsARollingBallToRest)
{
  ContactParameters p;
  p.normal_stiffness = 1e5;
  p.restitution = 0.3;
  p.wall_friction = 0.5;
  p.rolling_friction = 0.05;
  p.rolling_stiffness_ratio = 1.0;
  const double R = 5e-3, g = 9.81, v0 = 0.2;
  auto sim = ball_on_wall<3>(p, R, g);
  sim.velocities()[0][0] = v0;
  sim.spins()[0][1] =
      v0 / (R - 9.81 * p.density * ball_volume<3>(R) / p.normal_stiffness);
  // Rolling torque mu_r F_n a: (m + I/a^2) dv/dt = -mu_r m g, v stops at 7 v0/(5 mu_r g).
  const double t_stop = 7.0 * v0 / (5.0 * p.rolling_friction * g);
  while (sim.time < 0.5 * t_stop)
    sim.step();
  EXPECT_NEAR(sim.velocities()[0][0], 0.5 * v0, 0.03 * v0);
  while (sim.time < 1.5 * t_stop)
    sim.step();
  EXPECT_LT(std::abs(sim.velocities()[0][0]), 1e-3 * v0);
  EXPECT_LT(std::abs(sim.spins()[0][1]) * R, 1e-3 * v0);
  const double x_stop = sim.positions()[0][0];
  while (sim.time < 2.0 * t_stop)
    sim.step();
  EXPECT_NEAR(sim.positions()[0][0], x_stop, 1e-3 * R); // stays at rest

  // Without rolling resistance it keeps rolling.
  p.rolling_friction = 0;
  auto free = ball_on_wall<3>(p, R, g);
  free.velocities()[0][0] = v0;
  free.spins()[0][1] = v0 / R;
  while (free.time < t_stop)
    free.step();
  EXPECT_NEAR(free.velocities()[0][0], v0, 0.01 * v0);
}

TEST(DemMotion, TorsionResistanceStopsASpinAboutTheNormal)
{
  ContactParameters p;
  p.normal_stiffness = 1e5;
  p.restitution = 0.3;
  p.wall_friction = 0.5;
  p.torsion_friction = 0.05;
  p.torsion_stiffness_ratio = 1.0;
  const double R = 5e-3, g = 9.81;
  auto sim = ball_on_wall<3>(p, R, g);
  sim.spins()[0][2] = 20.0;
  // Torque mu_o F_n a: I dw/dt = -mu_o m g a, so the spin stops at w0 I / (mu_o m g a).
  const double a = R;
  const double t_stop = 20.0 * 0.4 * R * R / (p.torsion_friction * g * a);
  while (sim.time < 0.5 * t_stop)
    sim.step();
  EXPECT_NEAR(sim.spins()[0][2], 10.0, 0.5);
  while (sim.time < 1.5 * t_stop)
    sim.step();
  EXPECT_LT(std::abs(sim.spins()[0][2]), 0.02);
}

// Frictionless elastic balls in a box: kinetic plus elastic energy is conserved.
TEST(DemMotion, EnergyIsConservedWithoutDamping)
{
  for (int run = 0; run < 2; ++run)
  {
    ContactParameters p;
    p.normal_law = run == 0 ? NormalLaw::linear : NormalLaw::hertz;
    p.normal_stiffness = 1e5;
    p.youngs_modulus = 1e8;
    p.restitution = 1.0;
    p.friction = 0.0;
    Simulation<3> sim(p);
    sim.set_threads(1);
    add_box_walls<3>(sim, {{0, 0, 0}}, {{0.02, 0.02, 0.02}});
    SeededRandom rng(7);
    for (int i = 0; i < 40; ++i)
    {
      const Vec<3> x{{rng.uniform(0.002, 0.018), rng.uniform(0.002, 0.018),
                      rng.uniform(0.002, 0.018)}};
      bool ok = true;
      for (const auto& y : sim.positions())
        ok = ok && norm(x - y) > 2.2e-3;
      if (!ok)
        continue;
      sim.add_particle(x, 1e-3,
                       {{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}});
    }
    sim.set_time_step(0.02 * sim.critical_time_step(1e-5));
    sim.compute_forces();
    const double e0 = sim.kinetic_energy() + sim.elastic_energy();
    std::size_t touched = 0;
    for (int k = 0; k < 2000; ++k)
    {
      sim.step(10);
      std::size_t c = sim.n_contacts();
      for (const auto& wl : sim.walls())
        c += wl.n_contacts;
      touched += c > 0;
    }
    const double e1 = sim.kinetic_energy() + sim.elastic_energy();
    EXPECT_GT(touched, 100u); // collisions did happen
    EXPECT_NEAR(e1 / e0, 1.0, 1e-3) << (run == 0 ? "linear" : "hertz");
  }
}

namespace
{
Simulation<2> small_sample(unsigned int threads, std::uint64_t seed)
{
  ContactParameters p;
  p.normal_stiffness = 1e7;
  p.local_damping = 0.7;
  Simulation<2> sim(p);
  sim.set_threads(threads);
  GenerationParameters g;
  g.n_particles = 400;
  g.mean_radius = 0.5e-3;
  g.pore_ratio = 0.25;
  g.expansion_stages = 5;
  g.steps_per_stage = 100;
  g.max_relaxation_steps = 500;
  g.seed = seed;
  const Vec<2> size = box_size_for<2>(400 * M_PI * 0.25e-6, g.pore_ratio, {{1.0, 1.0}});
  add_box_walls<2>(sim, {{0, 0}}, size);
  generate_by_radius_expansion<2>(sim, {{0, 0}}, size, g);
  return sim;
}
} // namespace

TEST(DemReproducibility, SameSeedGivesIdenticalSamples)
{
  const auto a = small_sample(1, 42), b = small_sample(1, 42), c = small_sample(1, 43);
  ASSERT_EQ(a.n_particles(), b.n_particles());
  bool same = true, differs = false;
  for (std::size_t i = 0; i < a.n_particles(); ++i)
    for (int d = 0; d < 2; ++d)
    {
      same = same && a.positions()[i][d] == b.positions()[i][d] &&
             a.velocities()[i][d] == b.velocities()[i][d];
      differs = differs || a.positions()[i][d] != c.positions()[i][d];
    }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  EXPECT_GT(a.n_contacts(), 300u);
}

TEST(DemReproducibility, OneAndTwoThreadsAgreeWithinRoundOff)
{
  // Short runs: in a granular packing round-off differences grow with time.
  auto run = [](unsigned int threads)
  {
    ContactParameters p;
    p.normal_stiffness = 1e7;
    Simulation<2> sim(p);
    sim.set_threads(threads);
    sim.set_parallel_threshold(0);
    add_box_walls<2>(sim, {{-0.5e-3, -0.5e-3}},
                     {{29 * 0.98e-3 + 0.5e-3, 29 * 0.98e-3 + 0.5e-3}});
    SeededRandom rng(3);
    for (int i = 0; i < 30; ++i)
      for (int j = 0; j < 30; ++j)
        sim.add_particle({{i * 0.98e-3 + rng.uniform(0, 1e-5), j * 0.98e-3}}, 0.5e-3,
                         {{rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01)}});
    sim.set_time_step(0.2 * sim.critical_time_step());
    sim.step(100);
    return sim;
  };
  const auto a = run(1), b = run(2);
  double dmax = 0, vmax = 0, vref = 0;
  for (std::size_t i = 0; i < a.n_particles(); ++i)
  {
    vref = std::max(vref, norm(a.velocities()[i]));
    dmax = std::max(dmax, norm(a.positions()[i] - b.positions()[i]));
    vmax = std::max(vmax, norm(a.velocities()[i] - b.velocities()[i]));
  }
  EXPECT_LT(dmax, 1e-9 * 0.5e-3);
  EXPECT_LT(vmax, 1e-9 * vref);
  EXPECT_GT(a.n_contacts(), 1000u);
}

namespace
{
/// Relative drift of kinetic plus elastic energy over @p steps steps in a dense,
/// frictionless, undamped packing of @p n disks at @p safety times the critical step.
double dense_packing_drift(unsigned int n, double safety, unsigned int steps,
                           double kinetic)
{
  ContactParameters p;
  p.normal_stiffness = 1e8;
  p.local_damping = 0.7;
  p.friction = 0.0;
  p.wall_friction = 0.0;
  Simulation<2> sim(p);
  sim.set_threads(1);
  GenerationParameters g;
  g.n_particles = n;
  g.mean_radius = 0.5e-3;
  g.pore_ratio = 0.18;
  g.expansion_stages = 10;
  g.steps_per_stage = 100;
  g.max_relaxation_steps = 1000;
  g.time_step_safety = 0.05;
  generate_in_box<2>(sim, g, {{1.0, 1.0}});
  // Undamped and frictionless from here on, with random velocities that make
  // the kinetic energy comparable to the elastic one.
  sim.contact.local_damping = 0.0;
  sim.contact.restitution = 1.0;
  sim.compute_forces();
  const double ee = sim.elastic_energy();
  SeededRandom rng(3);
  double ke = 0;
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    sim.velocities()[i] = Vec<2>{{rng.uniform(-1, 1), rng.uniform(-1, 1)}};
    ke += 0.5 * sim.masses()[i] * norm_squared(sim.velocities()[i]);
  }
  for (auto& v : sim.velocities())
    v *= std::sqrt(kinetic * ee / ke);
  sim.set_time_step(safety * sim.critical_time_step());
  const double e0 = sim.kinetic_energy() + sim.elastic_energy();
  sim.step(steps);
  const double e1 = sim.kinetic_energy() + sim.elastic_energy();
  return std::abs(e1 - e0) / e0;
}
} // namespace

// The check: a dense, frictionless, undamped packing conserves its
// energy to 1e-3 over 1e4 steps at the default safety factor; the former
// default 0.2 gained 40 % here.
TEST(DemTimeStep, DefaultSafetyFactorConservesEnergyInADensePacking)
{
  EXPECT_LT(dense_packing_drift(1000, default_time_step_safety, 10000, 0.01), 1e-3);
  EXPECT_GT(dense_packing_drift(1000, 0.2, 10000, 0.01), 0.1);
}

TEST(DemTimeStep, DriftOfADenseFrictionlessPackingIsMeasuredOnRequest)
{
  const char* n = std::getenv("DEM_DRIFT_N");
  if (!n)
    GTEST_SKIP() << "study: set DEM_DRIFT_N";
  for (double kin : {0.0, 0.01, 1.0})
    for (double f : {0.2, 0.15, 0.1, 0.08, 0.07, 0.06, 0.05, 0.03})
      std::cout << "N = " << n << ", kinetic/elastic " << kin << ", safety " << f
                << ": drift " << dense_packing_drift(std::atoi(n), f, 10000, kin)
                << std::endl;
}
