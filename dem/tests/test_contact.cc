// Binary collisions against analytical solutions (Chung & Ooi 2011, test 1;
// linear spring-dashpot) and the objectivity of the tangential spring.
#include "dem/engine/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <utility>
#include <vector>

using namespace cosserat::dem;

namespace
{
struct ImpactRecord
{
  double duration = 0, max_overlap = 0, max_force = 0, v_after = 0;
};

/// Two equal particles approaching head-on at +-v0 along axis 0.
template <int dim>
ImpactRecord head_on(const ContactParameters& p, double radius, double v0, double dt)
{
  Simulation<dim> sim(p);
  sim.set_threads(1);
  Vec<dim> a{}, b{};
  a[0] = -radius - 1e-9;
  b[0] = radius + 1e-9;
  Vec<dim> va{}, vb{};
  va[0] = v0;
  vb[0] = -v0;
  sim.add_particle(a, radius, va);
  sim.add_particle(b, radius, vb);
  sim.set_time_step(dt);
  ImpactRecord rec;
  double t_start = -1;
  double prev_delta = -1;
  for (int k = 0; k < 10000000; ++k)
  {
    sim.step();
    const double delta = 2 * radius - norm(sim.positions()[1] - sim.positions()[0]);
    if (delta > 0 && t_start < 0)
    {
      // Linear interpolation of the instant the overlap became zero.
      t_start = sim.time - dt * delta / (delta - prev_delta);
    }
    if (delta > 0)
    {
      rec.max_overlap = std::max(rec.max_overlap, delta);
      rec.max_force = std::max(rec.max_force, std::abs(sim.forces()[0][0]));
    }
    if (t_start >= 0 && delta <= 0)
    {
      const double t_end = sim.time - dt * (-delta) / (prev_delta - delta);
      rec.duration = t_end - t_start;
      rec.v_after = sim.velocities()[1][0] - sim.velocities()[0][0];
      break;
    }
    prev_delta = delta;
  }
  return rec;
}
} // namespace

// Chung & Ooi test 1: glass spheres R = 10 mm, +-10 m/s, E = 48 GPa, nu = 0.2,
// rho = 2800 kg/m^3. Hertz: max overlap ~274 um, max force ~10.7 kN, ~40 us.
TEST(DemContact, HertzImpactOfSpheresMatchesHertzTheory)
{
  ContactParameters p;
  p.normal_law = NormalLaw::hertz;
  p.youngs_modulus = 48e9;
  p.poisson_ratio = 0.2;
  p.density = 2800;
  p.restitution = 1.0;
  p.friction = 0.0;
  const double R = 0.01, v0 = 10.0;
  const auto rec = head_on<3>(p, R, v0, 2e-9);

  const double e_star = p.youngs_modulus / (2 * (1 - 0.04));
  const double r_star = R / 2;
  const double m_star = 0.5 * 2800 * 4.0 / 3.0 * M_PI * R * R * R;
  const double v = 2 * v0;
  const double k_hz = 4.0 / 3.0 * e_star * std::sqrt(r_star);
  const double delta_max = std::pow(5.0 * m_star * v * v / (4.0 * k_hz), 0.4);
  const double f_max = k_hz * std::pow(delta_max, 1.5);
  const double t_c = 2.9432 * delta_max / v;
  EXPECT_NEAR(delta_max, 274e-6, 2e-6);
  EXPECT_NEAR(f_max, 10.7e3, 0.1e3);
  EXPECT_NEAR(t_c, 40e-6, 1e-6);
  EXPECT_NEAR(rec.max_overlap / delta_max, 1.0, 0.01);
  EXPECT_NEAR(rec.max_force / f_max, 1.0, 0.01);
  EXPECT_NEAR(rec.duration / t_c, 1.0, 0.01);
  EXPECT_NEAR(rec.v_after / v, 1.0, 1e-3); // elastic: the spheres separate at 2 v0
}

// The automatic step for Hertz resolves the impact of test 1 by >= 50 steps,
// so overlap, force, duration and restitution match Hertz theory to 1 %
// (the former step, 0.2 t_crit at 1e-3 r, gave 3 steps and e = 1.05).
TEST(DemContact, AutomaticStepResolvesAHertzImpact)
{
  ContactParameters p;
  p.normal_law = NormalLaw::hertz;
  p.youngs_modulus = 48e9;
  p.poisson_ratio = 0.2;
  p.density = 2800;
  p.restitution = 1.0;
  p.friction = 0.0;
  const double R = 0.01, v0 = 10.0, v = 2 * v0;
  Simulation<3> probe(p);
  probe.add_particle({{-R, 0, 0}}, R, {{v0, 0, 0}});
  probe.add_particle({{R + 1e-3, 0, 0}}, R, {{-v0, 0, 0}});
  const auto est = probe.automatic_time_step(default_time_step_safety, v);
  EXPECT_NE(est.reason.find("Hertz contact duration"), std::string::npos) << est.reason;
  const double e_star = p.youngs_modulus / (2 * (1 - 0.04));
  const double m_star = 0.5 * 2800 * 4.0 / 3.0 * M_PI * R * R * R;
  const double k_hz = 4.0 / 3.0 * e_star * std::sqrt(R / 2);
  const double delta_max = std::pow(5.0 * m_star * v * v / (4.0 * k_hz), 0.4);
  const double t_c = 2.9432 * delta_max / v;
  EXPECT_NEAR(est.contact_duration / t_c, 1.0, 1e-3);
  EXPECT_NEAR(hertz_max_overlap(k_hz, m_star, v) / delta_max, 1.0, 1e-12);
  const auto rec = head_on<3>(p, R, v0, est.dt);
  EXPECT_GE(rec.duration / est.dt, 50);
  EXPECT_NEAR(rec.max_overlap / delta_max, 1.0, 0.01);
  EXPECT_NEAR(rec.max_force / (k_hz * std::pow(delta_max, 1.5)), 1.0, 0.01);
  EXPECT_NEAR(rec.duration / t_c, 1.0,
              0.025); // one step of 50, from the interpolated ends
  EXPECT_NEAR(rec.v_after / v, 1.0, 0.01);
}

TEST(DemContact, LinearImpactOfDisksMatchesHarmonicOscillator)
{
  ContactParameters p;
  p.normal_law = NormalLaw::linear;
  p.normal_stiffness = 1e6;
  p.restitution = 1.0;
  p.friction = 0.0;
  const double R = 1e-3, v0 = 0.5;
  const double m = p.density * M_PI * R * R;
  const double m_star = m / 2;
  const double omega = std::sqrt(p.normal_stiffness / m_star);
  const auto rec = head_on<2>(p, R, v0, 1e-3 / omega);
  EXPECT_NEAR(rec.duration / (M_PI / omega), 1.0, 0.01);
  EXPECT_NEAR(rec.max_overlap / (2 * v0 / omega), 1.0, 0.01);
  EXPECT_NEAR(rec.max_force / (p.normal_stiffness * 2 * v0 / omega), 1.0, 0.01);
}

TEST(DemContact, LinearDashpotGivesItsRestitutionCoefficient)
{
  for (double e : {0.3, 0.6, 0.9})
  {
    ContactParameters p;
    p.normal_stiffness = 1e7;
    p.restitution = e;
    p.friction = 0.0;
    const double R = 1e-3, v0 = 0.2;
    const double m_star = 0.5 * p.density * 4.0 / 3.0 * M_PI * R * R * R;
    const double zeta = damping_ratio(e);
    const double omega0 = std::sqrt(p.normal_stiffness / m_star);
    const auto rec = head_on<3>(p, R, v0, 1e-3 / omega0);
    EXPECT_NEAR(rec.v_after / (2 * v0), e, 2e-3 * e) << "e = " << e;
    // Damped half period pi / (omega0 sqrt(1 - zeta^2)).
    EXPECT_NEAR(rec.duration * omega0 * std::sqrt(1 - zeta * zeta) / M_PI, 1.0, 0.01);
  }
}

// Hertz with the Tsuji dashpot whose alpha is solved for e: the requested
// restitution within 1 % at the automatic step, for two sphere sizes and
// speeds (e does not depend on them) and against a wall. The former
// linear-dashpot ratio gave 12.6 % low at e = 0.3.
TEST(DemContact, HertzDashpotGivesItsRestitutionCoefficient)
{
  for (double e : {0.3, 0.6, 0.9})
    for (const auto& [R, v0] : {std::pair{0.01, 10.0}, std::pair{0.002, 0.5}})
    {
      ContactParameters p;
      p.normal_law = NormalLaw::hertz;
      p.youngs_modulus = 48e9;
      p.poisson_ratio = 0.2;
      p.density = 2800;
      p.restitution = e;
      p.friction = 0.0;
      Simulation<3> probe(p);
      probe.add_particle({{-R, 0, 0}}, R);
      const double dt = probe.automatic_time_step(default_time_step_safety, 2 * v0).dt;
      const auto rec = head_on<3>(p, R, v0, dt);
      EXPECT_NEAR(rec.v_after / (2 * v0), e, 0.01 * e) << "e = " << e << ", R = " << R;
      std::cout << "Hertz e = " << e << ", R = " << R << ", v0 = " << v0
                << ": pair rebounds at " << rec.v_after / (2 * v0);
      // The same sphere against a wall (m* = m, R* = R).
      Simulation<3> sim(p);
      sim.set_threads(1);
      Wall<3> wall;
      wall.normal = {{1, 0, 0}};
      sim.add_wall(wall);
      sim.add_particle({{R + 1e-9, 0, 0}}, R, {{-v0, 0, 0}});
      sim.set_time_step(sim.automatic_time_step(default_time_step_safety, v0).dt);
      for (int k = 0;
           k < 100000 && !(sim.velocities()[0][0] > 0 && sim.positions()[0][0] > R); ++k)
        sim.step();
      EXPECT_NEAR(sim.velocities()[0][0] / v0, e, 0.01 * e)
          << "wall, e = " << e << ", R = " << R;
      std::cout << ", sphere on a wall at " << sim.velocities()[0][0] / v0 << std::endl;
    }
  // The dimensionless relation itself: no damping, e = 1; e falls with alpha.
  EXPECT_NEAR(hertz_restitution(0.0), 1.0, 1e-6);
  EXPECT_GT(hertz_restitution(0.5), hertz_restitution(1.0));
  EXPECT_NEAR(hertz_restitution(2 * std::sqrt(1.5) * hertz_damping_ratio(0.45)), 0.45,
              1e-9);
}

namespace
{
/// A sphere at v0 onto a fixed wall at x = 0: max overlap, duration, rebound speed.
ImpactRecord on_wall(const ContactParameters& p, double R, double v0)
{
  Simulation<3> sim(p);
  sim.set_threads(1);
  Wall<3> wall;
  wall.normal = {{1, 0, 0}};
  sim.add_wall(wall);
  sim.add_particle({{R + 1e-9, 0, 0}}, R, {{-v0, 0, 0}});
  const double dt = sim.automatic_time_step(default_time_step_safety, v0).dt / 10;
  sim.set_time_step(dt);
  ImpactRecord rec;
  double steps = 0;
  for (int k = 0;
       k < 1000000 && !(sim.velocities()[0][0] > 0 && sim.positions()[0][0] > R); ++k)
  {
    sim.step();
    const double delta = R - sim.positions()[0][0];
    if (delta > 0)
    {
      ++steps;
      rec.max_overlap = std::max(rec.max_overlap, delta);
    }
  }
  rec.duration = steps * dt;
  rec.v_after = sim.velocities()[0][0];
  return rec;
}
} // namespace

// Walls of their own material: the effective modulus (Hertz) or stiffness
// (linear) of a particle-wall contact sets the overlap and the duration of an
// impact; the wall restitution sets the rebound.
TEST(DemContact, WallMaterialSetsTheEffectiveQuantities)
{
  const double R = 0.005, v0 = 2.0, E = 48e9, nu = 0.2, Ew = 200e9, nuw = 0.3;
  const double m = 2800 * 4.0 / 3.0 * M_PI * R * R * R;
  ContactParameters p;
  p.normal_law = NormalLaw::hertz;
  p.youngs_modulus = E;
  p.poisson_ratio = nu;
  p.density = 2800;
  p.restitution = 1.0;
  p.friction = 0.0;
  const std::vector<std::pair<WallMaterial, double>> cases = {
      {WallMaterial::particle, E / (2 * (1 - nu * nu))},
      {WallMaterial::rigid, E / (1 - nu * nu)},
      {WallMaterial::own, 1 / ((1 - nu * nu) / E + (1 - nuw * nuw) / Ew)}};
  for (const auto& [material, e_star] : cases)
  {
    p.wall_material = material;
    p.wall_youngs_modulus = Ew;
    p.wall_poisson_ratio = nuw;
    const auto rec = on_wall(p, R, v0);
    const double k_hz = 4.0 / 3.0 * e_star * std::sqrt(R);
    const double delta_max = std::pow(5.0 * m * v0 * v0 / (4.0 * k_hz), 0.4);
    EXPECT_NEAR(rec.max_overlap / delta_max, 1.0, 0.01) << static_cast<int>(material);
    EXPECT_NEAR(rec.duration / (2.94328 * delta_max / v0), 1.0, 0.01)
        << static_cast<int>(material);
    EXPECT_NEAR(rec.v_after / v0, 1.0, 0.01);
  }
  // Linear: a rigid wall is the particle's own spring 2 k_n; an own wall
  // k_w in series with it.
  p.normal_law = NormalLaw::linear;
  p.normal_stiffness = 1e6;
  for (const auto& [material, k] : std::vector<std::pair<WallMaterial, double>>{
           {WallMaterial::particle, 1e6},
           {WallMaterial::rigid, 2e6},
           {WallMaterial::own, 1 / (1 / 2e6 + 1 / 3e6)}})
  {
    p.wall_material = material;
    p.wall_normal_stiffness = 3e6;
    const auto rec = on_wall(p, R, v0);
    EXPECT_NEAR(rec.duration / (M_PI * std::sqrt(m / k)), 1.0, 0.01)
        << static_cast<int>(material);
  }
  // Restitution of the wall contacts, Hertz and linear.
  for (NormalLaw law : {NormalLaw::linear, NormalLaw::hertz})
  {
    p.normal_law = law;
    p.wall_material = WallMaterial::rigid;
    p.restitution = 0.9;
    p.wall_restitution = 0.5;
    EXPECT_NEAR(on_wall(p, R, v0).v_after / v0, 0.5, 0.005);
  }
}

TEST(DemContact, CriticalTimeStepFollowsEq212)
{
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.restitution = 0.5;
  Simulation<2> sim(p);
  sim.add_particle({{0, 0}}, 1e-3);
  sim.add_particle({{1, 0}}, 2e-3);
  const double m = p.density * M_PI * 1e-6, ms = m / 2;
  const double zeta = damping_ratio(0.5);
  const double b = 2 * zeta * std::sqrt(ms * p.normal_stiffness);
  const double om = std::sqrt(p.normal_stiffness / ms + std::pow(b / (2 * ms), 2));
  EXPECT_NEAR(sim.critical_time_step(), M_PI / om, 1e-12 * M_PI / om);
}

// A pair in contact with a loaded tangential spring turned rigidly by 90
// degrees: the spring turns with it and keeps its length.
TEST(DemContact, TangentialSpringRotatesWithTheContactFrame)
{
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.restitution = 1.0;
  p.friction = 10.0; // no sliding
  p.tangential_damping = false;
  Simulation<2> sim(p);
  sim.set_threads(1);
  const double R = 1e-3, delta = 1e-5;
  sim.add_particle({{0, 0}}, R);
  sim.add_particle({{2 * R - delta, 0}}, R);
  sim.fixed_particles()[0] = sim.fixed_particles()[1] = 1;
  const double dt = 1e-7;
  sim.set_time_step(dt);
  // Load the spring by a relative tangential displacement of 1e-6 m.
  sim.velocities()[1] = {{0, 1e-6 / (100 * dt)}};
  sim.step(100);
  sim.velocities()[1] = {{0, 0}};
  sim.step(1);
  Vec<2> n0 = sim.positions()[1] - sim.positions()[0];
  n0 *= 1.0 / norm(n0);
  const Vec<2> ft0 = sim.forces()[1] - dot(sim.forces()[1], n0) * n0;
  const double t0 = norm(ft0);
  ASSERT_NEAR(t0, 0.5, 0.01); // k_t * 1e-6 m
  // Rigid rotation about the pair's centre at Omega, velocities set each step.
  const double omega = 1000.0;
  const int n = static_cast<int>(std::round(0.5 * M_PI / omega / dt));
  const Vec<2> c = 0.5 * (sim.positions()[0] + sim.positions()[1]);
  const double ca = std::cos(omega * dt), sa = std::sin(omega * dt);
  for (int k = 0; k < n; ++k)
  {
    // Velocities along the chord, so the positions stay on the circle.
    for (int i = 0; i < 2; ++i)
    {
      const Vec<2> d = sim.positions()[i] - c;
      const Vec<2> target = c + Vec<2>{{ca * d[0] - sa * d[1], sa * d[0] + ca * d[1]}};
      sim.velocities()[i] = (1.0 / dt) * (target - sim.positions()[i]);
      sim.spins()[i] = omega;
    }
    sim.step();
  }
  Vec<2> nrm = sim.positions()[1] - sim.positions()[0];
  nrm *= 1.0 / norm(nrm);
  ASSERT_NEAR(dot(nrm, Vec<2>{{-n0[1], n0[0]}}), 1.0, 1e-6); // turned by 90 degrees
  const Vec<2> ft = sim.forces()[1] - dot(sim.forces()[1], nrm) * nrm;
  EXPECT_NEAR(norm(ft) / t0, 1.0, 1e-4);
  // The tangential force turned with the pair: rotate ft0 by +90 degrees.
  const Vec<2> expected{{-ft0[1], ft0[0]}};
  EXPECT_NEAR(dot(ft, expected) / (t0 * norm(ft)), 1.0, 1e-6);
}

// 3D: a sheared contact turned rigidly about its normal (both spheres spin at
// Omega about the line of centres; the positions stay). The tangential force
// turns with the pair by 90 degrees and keeps its length. Before, the spring
// was only projected onto the tangent plane and stayed fixed in space.
TEST(DemContact, TangentialSpringSpinsWithARigidRotationAboutTheNormal)
{
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.restitution = 1.0;
  p.friction = 10.0; // no sliding
  p.tangential_damping = false;
  Simulation<3> sim(p);
  sim.set_threads(1);
  const double R = 1e-3, delta = 1e-5;
  sim.add_particle({{0, 0, 0}}, R);
  sim.add_particle({{2 * R - delta, 0, 0}}, R);
  sim.fixed_particles()[0] = sim.fixed_particles()[1] = 1;
  const double dt = 1e-7;
  sim.set_time_step(dt);
  sim.velocities()[1] = {{0, 1e-6 / (100 * dt), 0}};
  sim.step(100);
  sim.velocities()[1] = {{0, 0, 0}};
  sim.step(1);
  // The line of centres (the spring's loading moved sphere 1 by 1e-6 m in y).
  Vec<3> n = sim.positions()[1] - sim.positions()[0];
  n *= 1.0 / norm(n);
  const Vec<3> ft0 = sim.forces()[1] - dot(sim.forces()[1], n) * n;
  const double t0 = norm(ft0);
  ASSERT_NEAR(t0, 0.5, 0.01);
  const double omega = 1000.0;
  const int steps = static_cast<int>(std::round(0.5 * M_PI / omega / dt));
  for (int i = 0; i < 2; ++i)
    sim.spins()[i] = omega * n;
  sim.step(steps);
  const Vec<3> ft = sim.forces()[1] - dot(sim.forces()[1], n) * n;
  const double turned = steps * dt * omega; // pi/2 up to one step
  const Vec<3> expected = std::cos(turned) * ft0 + std::sin(turned) * cross(n, ft0);
  EXPECT_NEAR(norm(ft) / t0, 1.0, 1e-6);
  EXPECT_NEAR(dot(ft, expected) / (t0 * t0), 1.0, 1e-6)
      << ft0[0] << " " << ft0[1] << " " << ft0[2] << " -> " << ft[0] << " " << ft[1]
      << " " << ft[2];
}

namespace
{
/// Particles 1 mm apart from each other and from a wall, out of reach of the
/// neighbour and wall lists (radius plus the default skin of half a radius)
/// when the lists are built; then a radius grows into contact.
template <int dim>
void radius_change_rebuilds_the_lists()
{
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.friction = 0.0;
  const double R = 1e-3;
  {
    Simulation<dim> sim(p);
    sim.set_threads(1);
    Vec<dim> b{};
    b[0] = 3e-3;
    sim.add_particle(Vec<dim>{}, R);
    sim.add_particle(b, R);
    sim.compute_forces();
    EXPECT_EQ(sim.n_contacts(), 0u);
    sim.set_radius(1, 2.2e-3); // overlap 0.2 mm
    sim.compute_forces();
    EXPECT_EQ(sim.n_contacts(), 1u);
    EXPECT_NEAR(sim.forces()[0][0], -1e6 * 0.2e-3, 1e-9);
    EXPECT_NEAR(sim.forces()[1][0], 1e6 * 0.2e-3, 1e-9);
  }
  {
    Simulation<dim> sim(p);
    sim.set_threads(1);
    Wall<dim> wall;
    wall.point[0] = -3e-3;
    wall.normal[0] = 1.0;
    sim.add_wall(wall);
    sim.add_particle(Vec<dim>{}, R);
    sim.compute_forces();
    EXPECT_EQ(sim.walls()[0].n_contacts, 0u);
    sim.set_radius(0, 3.3e-3); // overlap 0.3 mm, rigid wall: stiffness 2 k_n
    sim.compute_forces();
    EXPECT_EQ(sim.walls()[0].n_contacts, 1u);
    EXPECT_NEAR(sim.forces()[0][0], 2e6 * 0.3e-3, 1e-9);
    EXPECT_NEAR(sim.walls()[0].force[0], -2e6 * 0.3e-3, 1e-9);
  }
}
} // namespace

// set_radius() forces a rebuild of the neighbour and wall lists: a pair or
// a wall out of the lists' reach at the last build is found once a radius
// has grown into contact.
TEST(DemContact, RadiusChangeRebuildsTheNeighbourAndWallLists)
{
  radius_change_rebuilds_the_lists<2>();
  radius_change_rebuilds_the_lists<3>();
}
