// Periodic boundaries: pairs across the period, a pair carried across it,
// momentum and a restart across it, generation without overlaps through it,
// the periodic shear test with its profiles, and the refusal of periods too
// short for the neighbour search.
#include "dem/engine/experiments.h"
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"
#include "dem/tests/command_line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace cosserat::dem;
using namespace dem_test;

namespace
{
/// Frictional, damped contacts without local damping (which would not
/// conserve momentum).
ContactParameters frictional()
{
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.youngs_modulus = 1e9;
  p.friction = 0.5;
  p.restitution = 0.6;
  p.local_damping = 0;
  return p;
}

/// Opposite external forces of 200 N on particles 0 and 1 along the line
/// between their nearest images: a central attraction that keeps a pair
/// touching (forces of a fixed direction would tip it over).
template <int dim>
void hold(Simulation<dim>& sim)
{
  const Vec<dim> d = sim.separation(0, 1);
  const Vec<dim> f = (200.0 / norm(d)) * d;
  sim.external_forces()[0] = -1.0 * f;
  sim.external_forces()[1] = f;
}

/// Step @p sim @p n times, holding its pair together.
template <int dim>
void step_held(Simulation<dim>& sim, unsigned int n)
{
  for (unsigned int k = 0; k < n; ++k)
  {
    hold(sim);
    sim.step();
  }
}

/// Two touching particles (overlap 0.2 mm, radii 1 and 0.8 mm) at
/// @p x0 (the first) along x, held together by external forces, sliding
/// and spinning against each other, in
/// a box periodic along x (3D: and y) of 20 mm from 0; @p steps steps.
/// Returns the simulation.
template <int dim>
Simulation<dim> sliding_pair(double x0, NormalLaw law, unsigned int steps)
{
  ContactParameters p = frictional();
  p.normal_law = law;
  Simulation<dim> sim(p);
  sim.set_threads(1);
  for (int d = 0; d < dim - 1; ++d)
    sim.set_periodic(d, 0.0, 0.02);
  Vec<dim> a, b, va, vb;
  a[0] = x0;
  b[0] = x0 - 1.6e-3; // through x = 0 when x0 < 1.6 mm
  a[dim - 1] = b[dim - 1] = 0.01;
  if constexpr (dim == 3)
    a[1] = b[1] = 0.0195;
  va[dim - 1] = 0.05;
  vb[dim - 1] = -0.05;
  va[0] = -0.01;
  sim.add_particle(a, 1e-3, va);
  sim.add_particle(b, 0.8e-3, vb);
  if constexpr (dim == 2)
    sim.spins()[0] = 20.0;
  else
    sim.spins()[0] = Vec<3>{{{5.0, -10.0, 20.0}}};
  sim.compute_forces(); // the contact, for the critical step
  sim.set_time_step(0.02 * sim.critical_time_step());
  step_held(sim, steps);
  return sim;
}

template <int dim>
void expect_pair_as_interior(NormalLaw law)
{
  // The same pair through x = 0 and in the middle of the box: the same
  // forces and torques (the positions differ by the period, so to the
  // round-off of positions 20 mm apart).
  const auto across = sliding_pair<dim>(0.5e-3, law, 300);
  const auto inside = sliding_pair<dim>(10.5e-3, law, 300);
  ASSERT_EQ(across.n_contacts(), 1u);
  ASSERT_EQ(inside.n_contacts(), 1u);
  // The contact force (forces() adds the external ones) and the torques.
  const Vec<dim> fc = inside.contacts()[0].force;
  const double f = norm(fc);
  ASSERT_GT(f, 50.0); // in contact, about the 200 N that hold the pair
  EXPECT_LT(norm(across.contacts()[0].force - fc), 1e-9 * f);
  for (int k = 0; k < 2; ++k)
  {
    EXPECT_LT(norm(across.forces()[k] - inside.forces()[k]), 1e-9 * f) << k;
    if constexpr (dim == 2)
      EXPECT_NEAR(across.torques()[k], inside.torques()[k],
                  1e-9 * std::abs(inside.torques()[k]));
    else
      EXPECT_LT(norm(across.torques()[k] - inside.torques()[k]),
                1e-9 * norm(inside.torques()[k]));
  }
}
} // namespace

TEST(DemPeriodic, APairAcrossThePeriodFeelsItsNearestImage)
{
  // Two disks 1.8 mm apart through the boundary of a 20 mm period (18.2 mm
  // apart in the box): overlap 0.2 mm, the force k delta along x, pushing
  // each away from the boundary it touches through.
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.friction = 0;
  Simulation<2> sim(p);
  sim.set_threads(1);
  sim.set_periodic(0, 0.0, 0.02);
  sim.add_particle({{{0.0009, 0.01}}}, 1e-3);
  sim.add_particle({{{0.0191, 0.01}}}, 1e-3);
  sim.compute_forces();
  EXPECT_NEAR(sim.forces()[0][0], 1e6 * 0.2e-3, 1e-6);
  EXPECT_NEAR(sim.forces()[1][0], -1e6 * 0.2e-3, 1e-6);
  EXPECT_EQ(sim.n_contacts(), 1u);
  const auto c = sim.contacts();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].separation[0], 0.0018, 1e-12); // x_0 - x_1 through the period
}

TEST(DemPeriodic, APairThroughXEqualsZeroGivesTheForcesOfTheSamePairInside)
{
  expect_pair_as_interior<2>(NormalLaw::linear);
  expect_pair_as_interior<2>(NormalLaw::hertz);
  expect_pair_as_interior<3>(NormalLaw::linear);
  expect_pair_as_interior<3>(NormalLaw::hertz);
}

TEST(DemPeriodic, APairCarriedAcrossTheBoundaryKeepsItsContactAndHistory)
{
  // A touching pair of particles moved at prescribed velocities (fixed
  // particles) along x (3D: and y) through the boundaries several times,
  // sliding against each other by 0.15 mm, less than the Coulomb limit: the
  // tangential spring grows all the way, so a history lost at a wrap would
  // restart it. The contact force stays that of the same pair in a box
  // without periods, and the unwrapped positions follow the open run.
  auto check = [](auto tag)
  {
    constexpr int dim = decltype(tag)::value;
    constexpr unsigned int steps = 4000;
    auto make = [](bool periodic)
    {
      Simulation<dim> sim(frictional());
      sim.set_threads(1);
      if (periodic)
        for (int d = 0; d < dim - 1; ++d)
          sim.set_periodic(d, 0.0, 0.008);
      Vec<dim> a, b;
      a[0] = 7.0e-3, b[0] = 5.4e-3; // overlap 0.2 mm: 200 N
      a[dim - 1] = b[dim - 1] = 0.01;
      if constexpr (dim == 3)
        a[1] = b[1] = 7.9e-3;
      sim.add_particle(a, 1e-3);
      sim.add_particle(b, 0.8e-3);
      sim.compute_forces(); // the contact, for the critical step
      sim.set_time_step(0.1 * sim.critical_time_step());
      // Five periods along x in the run, 0.15 mm of sliding along the axis.
      const double dt = sim.time_step();
      for (std::size_t i = 0; i < 2; ++i)
      {
        sim.fixed_particles()[i] = 1;
        sim.velocities()[i][0] = 0.04 / (steps * dt);
        if constexpr (dim == 3)
          sim.velocities()[i][1] = 0.02 / (steps * dt);
        sim.velocities()[i][dim - 1] = (i == 0 ? 0.15e-3 : 0.0) / (steps * dt);
      }
      return sim;
    };
    Simulation<dim> periodic = make(true), open = make(false);
    unsigned int wraps = 0;
    double previous = periodic.positions()[0][0], tangential = 0;
    for (unsigned int k = 0; k < 40; ++k)
    {
      periodic.step(steps / 40);
      open.step(steps / 40);
      wraps += periodic.positions()[0][0] < previous - 0.004;
      previous = periodic.positions()[0][0];
      ASSERT_EQ(periodic.n_contacts(), 1u) << dim << "D after " << (k + 1) * steps / 40;
      ASSERT_EQ(open.n_contacts(), 1u);
      const Vec<dim> fc = open.contacts()[0].force;
      EXPECT_LT(norm(periodic.contacts()[0].force - fc), 1e-8 * norm(fc)) << dim;
      for (int i = 0; i < 2; ++i)
        EXPECT_LT(norm(periodic.unwrapped_position(i) - open.positions()[i]), 1e-12)
            << dim;
      // The tangential force grows at every step (no slip, no reset).
      const Vec<dim> nrm = open.contacts()[0].normal;
      const double t = norm(fc - dot(fc, nrm) * nrm);
      EXPECT_GT(t, tangential) << dim << "D after " << (k + 1) * steps / 40;
      tangential = t;
    }
    EXPECT_GE(wraps, 4u) << dim; // it went through the boundary several times
    EXPECT_GT(open.positions()[0][0], 0.04);
    EXPECT_GT(periodic.n_neighbour_builds(), 5u) << dim;
    // k_t 0.15 mm = 75 N at the end, below mu F_n = 100 N.
    EXPECT_NEAR(tangential, 0.5e6 * 0.15e-3, 10.0) << dim;
  };
  check(std::integral_constant<int, 2>{});
  check(std::integral_constant<int, 3>{});
}

TEST(DemPeriodic, MomentumIsConservedAndARestartContinuesBitwiseAcrossThePeriod)
{
  // A lattice of disks moving across a periodic box (smooth walls above and
  // below), with friction and dashpots but no local damping: the x momentum
  // stays as it was to round-off while particles wrap, and a saved state
  // continues with the same bits.
  ContactParameters p = frictional();
  p.normal_stiffness = 1e7;
  p.wall_friction = 0;
  auto make = [&]()
  {
    Simulation<2> sim(p);
    sim.set_threads(1);
    sim.set_periodic(0, 0.0, 0.03);
    Wall<2> lo, hi;
    lo.normal[1] = 1;
    hi.point[1] = 0.02;
    hi.normal[1] = -1;
    sim.add_wall(lo);
    sim.add_wall(hi);
    SeededRandom rng(7);
    for (int i = 0; i < 15; ++i)
      for (int j = 0; j < 10; ++j)
        sim.add_particle({{{i * 2.0e-3 + 1e-3, j * 1.99e-3 + 1.05e-3}}}, 0.99e-3,
                         {{{2.0 + rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)}}});
    sim.set_time_step(0.05 * sim.critical_time_step());
    return sim;
  };
  Simulation<2> sim = make();
  auto momentum = [](const Simulation<2>& s)
  {
    double px = 0;
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      px += s.masses()[i] * s.velocities()[i][0];
    return px;
  };
  const double p0 = momentum(sim), e0 = sim.kinetic_energy();
  sim.step(4000);
  // Particles went through the boundary (what the wrapping took off) and
  // collided (energy lost in the dashpots).
  unsigned int wrapped = 0;
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
    wrapped += std::abs(sim.unwrapped_position(i)[0] - sim.positions()[i][0]) > 0.01;
  EXPECT_GT(wrapped, 20u);
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    EXPECT_GE(sim.positions()[i][0], -0.005);
    EXPECT_LT(sim.positions()[i][0], 0.035);
  }
  EXPECT_LT(sim.kinetic_energy(), 0.99 * e0); // collisions (dashpots) happened
  EXPECT_NEAR(momentum(sim), p0, 1e-12 * std::abs(p0));
  std::stringstream state;
  sim.save_state(state);
  Simulation<2> copy;
  copy.load_state(state);
  sim.step(500);
  copy.step(500);
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
  {
    EXPECT_EQ(sim.positions()[i][0], copy.positions()[i][0]);
    EXPECT_EQ(sim.velocities()[i][1], copy.velocities()[i][1]);
    EXPECT_EQ(sim.unwrapped_position(i)[0], copy.unwrapped_position(i)[0]);
  }
}

TEST(DemPeriodic, GenerationPlacesNoParticleOnAnotherThroughThePeriod)
{
  for (int dim3 = 0; dim3 < 2; ++dim3)
  {
    GenerationParameters g;
    g.n_particles = 400;
    g.pore_ratio = dim3 ? 0.6 : 0.2;
    g.expansion_stages = 5;
    g.steps_per_stage = 100;
    g.max_relaxation_steps = 500;
    auto check = [&](auto& sim)
    {
      constexpr int dim = std::decay_t<decltype(sim)>::dimension;
      Vec<dim> aspect;
      for (int d = 0; d < dim; ++d)
        aspect[d] = 1.0;
      const Vec<dim> size =
          box_size_for<dim>(drawn_solid_volume<dim>(g), g.pore_ratio, aspect);
      add_box_walls<dim>(sim, Vec<dim>{}, size);
      for (int d = 0; d < dim - 1; ++d)
      {
        sim.set_periodic(d, 0.0, size[d]);
        sim.walls()[2 * d].active = sim.walls()[2 * d + 1].active = false;
      }
      generate_by_radius_expansion<dim>(sim, Vec<dim>{}, size, g);
      // Pairs through the boundary carry load like any other: their overlaps
      // are those of the pairs inside (a missed pair through the boundary
      // would leave particles placed on top of each other there).
      double worst_in = 0, worst_across = 0, sum_in = 0, sum_across = 0;
      std::size_t across = 0, inside = 0;
      for (const auto& c : sim.contacts())
        if (c.j >= 0)
        {
          const double rs = sim.radii()[c.i] + sim.radii()[c.j];
          const double o =
              (rs - norm(c.separation)) / std::min(sim.radii()[c.i], sim.radii()[c.j]);
          const Vec<dim> raw = sim.positions()[c.i] - sim.positions()[c.j];
          if (norm(raw - c.separation) > 0)
            ++across, worst_across = std::max(worst_across, o), sum_across += o;
          else
            ++inside, worst_in = std::max(worst_in, o), sum_in += o;
        }
      ASSERT_GT(across, 10u) << dim;
      ASSERT_GT(inside, 100u) << dim;
      EXPECT_LT(worst_across, 1.5 * worst_in) << dim;
      EXPECT_LT(sum_across / across, 1.5 * sum_in / inside) << dim;
      EXPECT_LT(worst_across, 0.3) << dim;
    };
    if (dim3)
    {
      Simulation<3> sim(ContactParameters{});
      sim.set_threads(1);
      check(sim);
    }
    else
    {
      Simulation<2> sim(ContactParameters{});
      sim.set_threads(1);
      check(sim);
    }
  }
}

TEST(DemPeriodic, APeriodShorterThanTwiceTheReachIsRefused)
{
  // Disks of 1 mm radius: reach 2 r_max + skin = 2.5 mm, so a 4.9 mm period
  // is refused at the first neighbour search and a 5.1 mm one works (the
  // disks 1.9 mm apart directly, 3.2 mm through the boundary).
  for (const double period : {4.9e-3, 5.1e-3})
  {
    Simulation<2> sim(frictional());
    sim.set_threads(1);
    sim.set_periodic(0, 0.0, period);
    sim.add_particle({{{1e-3, 0.01}}}, 1e-3);
    sim.add_particle({{{2.9e-3, 0.01}}}, 1e-3);
    if (period < 5e-3)
    {
      try
      {
        sim.compute_forces();
        ADD_FAILURE() << "a " << period << " m period was accepted";
      }
      catch (const InstabilityError& e)
      {
        EXPECT_NE(std::string(e.what()).find("shorter than twice the neighbour reach"),
                  std::string::npos)
            << e.what();
      }
    }
    else
    {
      sim.compute_forces();
      // One contact, the direct one: overlap 0.1 mm, disk 0 pushed to -x.
      EXPECT_EQ(sim.n_contacts(), 1u);
      EXPECT_NEAR(sim.forces()[0][0], -1e6 * 0.1e-3, 1e-9);
    }
  }
}

namespace
{
/// A periodic shear run (linear contacts: 1e8 N/m per metre in 2D, 1e5 N/m
/// in 3D, overlaps about 0.1 % of d at 100 kPa) to U/H = 0.3.
std::string periodic_shear_prm(int dim, const fs::path& out, const std::string& sample)
{
  return "set Dimension = " + std::to_string(dim) +
         "\nset Test = periodic shear\nset Threads = 1\nset Time step safety factor = "
         "0.2\n"
         "subsection Contact\n set Normal stiffness = " +
         (dim == 2 ? "1e8" : "1e5") +
         "\n set Friction coefficient = 0.5\n set Local damping = 0.7\nend\n"
         "subsection Sample\n" +
         sample +
         " set Expansion stages = 10\n set Steps per stage = 100\n"
         " set Maximum relaxation steps = 3000\nend\n"
         "subsection Loading\n set Confining pressure = 100\n set Strain rate = 20\n"
         " set Final strain = 0.3\nend\n"
         "subsection Calibration\n set Enabled = false\nend\n"
         "subsection Output\n set Directory = " +
         out.string() +
         "\n set Row strain interval = 0.01\n set Snapshot strain interval = 0.1\n"
         " set Plots = false\n set Averaging study = false\n set Grid spacing = 0\n"
         " set VTU = false\nend\n";
}

void check_periodic_shear(int dim, const std::string& sample)
{
  const auto d = scratch("periodic_shear_" + std::to_string(dim));
  const auto out = d / "out";
  write(d / "ps.prm", periodic_shear_prm(dim, out, sample));
  ASSERT_EQ(run("'" + (d / "ps.prm").string() + "' --quiet", d / "log"), 0)
      << slurp(d / "log");
  const auto rows = data_lines(slurp(out / "dem_periodic_shear.csv"));
  ASSERT_GE(rows.size(), 25u);
  // A frictional layer (mu = 0.5) resists: tau/sigma positive, between 0.2
  // and 1 on average after U/H = 0.1; the servo holds the normal stress (on
  // average within 5 %, every row within 25 %).
  double ratio_sum = 0, error_sum = 0;
  int n_late = 0;
  for (const auto& r : rows)
  {
    const auto c = cells(r);
    if (std::stod(c[3]) < 0.1)
      continue;
    ratio_sum += std::stod(c[8]);
    error_sum += std::abs(std::stod(c[7]) + 100.0);
    ++n_late;
    EXPECT_NEAR(std::stod(c[7]), -100.0, 25.0) << dim << ": " << r; // sigma_v [kPa]
  }
  ASSERT_GT(n_late, 10);
  const double ratio = ratio_sum / n_late;
  EXPECT_GT(ratio, 0.2) << dim;
  EXPECT_LT(ratio, 1.0) << dim;
  EXPECT_LT(error_sum / n_late, 5.0) << dim;
  const auto last = cells(rows.back());
  const double gamma = std::stod(last[3]);
  EXPECT_NEAR(gamma, 0.3, 0.011);
  EXPECT_TRUE(std::isfinite(std::stod(last[4]))); // the dilation
  // The profile: the bins of the rough layers at the ends, the bottom one
  // (mostly) at rest, the top one moved by about U = gamma H; the mean
  // velocity grows from the bottom to the top layer (to 3 % of the top's
  // speed: a bin of grains moving with the one below may lag it a little).
  const auto profile = data_lines(slurp(out / "profile.csv"));
  ASSERT_GE(profile.size(), 8u);
  const auto top = cells(profile.back()), bottom = cells(profile.front());
  EXPECT_GT(std::stod(bottom[8]), 0.5) << dim; // the share on the rough layer
  EXPECT_GT(std::stod(top[8]), 0.5) << dim;
  const double u_top = std::stod(top[1]), v_top = std::stod(top[5]);
  ASSERT_GT(v_top, 0.0);
  EXPECT_LT(std::abs(std::stod(bottom[1])), 0.1 * u_top) << dim;
  const double height = std::stod(top[0]) - std::stod(bottom[0]);
  EXPECT_NEAR(u_top / (gamma * height), 1.0, 0.15) << dim;
  double previous = std::stod(bottom[5]);
  for (const auto& line : profile)
  {
    const double v = std::stod(cells(line)[5]);
    EXPECT_GE(v, previous - 0.03 * v_top) << dim << ": " << line;
    previous = std::max(previous, v);
  }
  // Grains inside the layer rotate, with the sign of the shear (clockwise,
  // omega < 0 in the FE model's x-y plane), more than the imposed layers.
  double omega_min = 0;
  for (const auto& line : profile)
    omega_min = std::min(omega_min, std::stod(cells(line)[3]));
  EXPECT_LT(omega_min, -0.02) << dim;
  EXPECT_TRUE(fs::exists(out / "profile_0000.csv")) << dim;
  const std::string header = slurp(out / "dem_periodic_shear.csv");
  EXPECT_NE(header.find("periodic shear"), std::string::npos);
}
} // namespace

TEST(DemPeriodic, PeriodicShearOf2dDisksWritesStressDilationAndProfiles)
{
  check_periodic_shear(2, " set Number of particles = 500\n set Pore ratio = 0.2\n"
                          " set Aspect ratio = 1\n");
}

TEST(DemPeriodic, PeriodicShearOf3dSpheresWritesStressDilationAndProfiles)
{
  check_periodic_shear(3, " set Number of particles = 600\n set Pore ratio = 0.6\n"
                          " set Aspect ratio = 1.5\n set Depth in diameters = 4\n");
}

TEST(DemPeriodic, APeriodicSampleTooNarrowIsRefusedBeforeTheRun)
{
  const auto d = scratch("periodic_narrow");
  struct Case
  {
    int dim;
    std::string sample, axis;
  };
  for (const Case& c :
       {Case{2, " set Number of particles = 100\n set Aspect ratio = 20\n", "along x"},
        Case{3,
             " set Number of particles = 600\n set Pore ratio = 0.6\n"
             " set Depth in diameters = 2\n",
             "along y"}})
  {
    const auto out = d / ("out" + std::to_string(c.dim));
    write(d / "ps.prm", periodic_shear_prm(c.dim, out, c.sample));
    EXPECT_EQ(run("'" + (d / "ps.prm").string() + "'", d / "log"), 2) << slurp(d / "log");
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("periodic shear"), std::string::npos) << log;
    EXPECT_NE(log.find(c.axis), std::string::npos) << log;
    EXPECT_NE(log.find("mean diameters wide"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out / "dem_periodic_shear.csv"));
  }
}
