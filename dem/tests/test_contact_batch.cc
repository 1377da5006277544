// The SIMD contact batches (contact_batch.h) against the scalar contact
// kernel: both lane widths on random contacts, and whole 3D runs with the
// batches on and off, bit for bit.
#include "dem/engine/contact_batch.h"
#include "dem/engine/generation.h"
#include "dem/engine/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace cosserat::dem;

namespace
{
/// Random touching contacts, a third of them with springs long enough to slide.
ContactBatch random_batch(unsigned int seed, int n)
{
  SeededRandom rng(seed);
  ContactBatch b;
  b.n = n;
  for (int e = 0; e < n; ++e)
  {
    b.pair[e] = e, b.i[e] = e, b.j[e] = e + 1;
    b.ri[e] = rng.uniform(0.3e-3, 0.5e-3), b.rj[e] = rng.uniform(0.3e-3, 0.5e-3);
    b.rs[e] = b.ri[e] + b.rj[e];
    const double dist = b.rs[e] * rng.uniform(0.98, 0.9999);
    double u[3] = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double l = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    b.dx[e] = dist * u[0] / l, b.dy[e] = dist * u[1] / l, b.dz[e] = dist * u[2] / l;
    b.dist2[e] = ((0.0 + b.dx[e] * b.dx[e]) + b.dy[e] * b.dy[e]) + b.dz[e] * b.dz[e];
    b.mi[e] = rng.uniform(1e-7, 1e-6), b.mj[e] = rng.uniform(1e-7, 1e-6);
    b.vx[e] = rng.uniform(-0.1, 0.1), b.vy[e] = rng.uniform(-0.1, 0.1);
    b.vz[e] = rng.uniform(-0.1, 0.1);
    b.wix[e] = rng.uniform(-100, 100), b.wiy[e] = rng.uniform(-100, 100);
    b.wiz[e] = rng.uniform(-100, 100);
    b.wjx[e] = rng.uniform(-100, 100), b.wjy[e] = rng.uniform(-100, 100);
    b.wjz[e] = rng.uniform(-100, 100);
    const double spring = e % 3 == 0 ? 1e-4 : (e % 3 == 1 ? 1e-7 : 0.0);
    b.hx[e] = spring * rng.uniform(-1, 1), b.hy[e] = spring * rng.uniform(-1, 1);
    b.hz[e] = spring * rng.uniform(-1, 1);
  }
  return b;
}

bool same_bits(const double* a, const double* b, int n)
{
  return std::memcmp(a, b, n * sizeof(double)) == 0;
}
} // namespace

TEST(DemContactBatch, TwoAndFourLanesGiveTheSameBits)
{
  if (contact_batch_lanes() != 4)
    GTEST_SKIP() << "this processor has no AVX2: only the 2-lane batches run here";
  for (int variant = 0; variant < 8; ++variant)
  {
    ContactBatchConstants c;
    c.hertz = variant & 1;
    c.damped = variant & 2;
    c.tangential_damping = variant & 4;
    c.tangential = true;
    c.k_lin = 1e7;
    c.hertz_prefactor = 4.0 / 3.0 * 1e9;
    c.two_zeta = c.damped ? 2.0 * 0.2 : 0.0;
    c.stiffness_ratio = 0.5;
    c.friction = 0.5;
    c.dt = 1e-7;
    c.half_dt = 0.5e-7;
    // 61 contacts: the last lanes are padding.
    ContactBatch a = random_batch(variant + 1, 61), b = a;
    evaluate_contact_batch_lanes2(c, a);
    evaluate_contact_batch_lanes4(c, b);
    const int n = a.n;
    for (const auto& [x, y] : {std::pair{a.fx, b.fx},
                               {a.fy, b.fy},
                               {a.fz, b.fz},
                               {a.fn, b.fn},
                               {a.hx, b.hx},
                               {a.hy, b.hy},
                               {a.hz, b.hz},
                               {a.tix, b.tix},
                               {a.tiy, b.tiy},
                               {a.tiz, b.tiz},
                               {a.tjx, b.tjx},
                               {a.tjy, b.tjy},
                               {a.tjz, b.tjz}})
      EXPECT_TRUE(same_bits(x, y, n)) << "variant " << variant;
    // The springs slid where they were long (the cap holds) and the
    // normal forces are positive: the contacts are real ones.
    int sliding = 0;
    for (int e = 0; e < n; ++e)
    {
      EXPECT_GT(a.fn[e], 0.0);
      const double ft[3] = {a.fx[e] - a.fn[e] * a.dx[e] / std::sqrt(a.dist2[e]),
                            a.fy[e] - a.fn[e] * a.dy[e] / std::sqrt(a.dist2[e]),
                            a.fz[e] - a.fn[e] * a.dz[e] / std::sqrt(a.dist2[e])};
      const double t = std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
      EXPECT_LE(t, 0.5 * a.fn[e] * (1 + 1e-9) + 1e-12 * a.fn[e]);
      sliding += t > 0.5 * a.fn[e] * (1 - 1e-9);
    }
    EXPECT_GE(sliding, n / 4) << "variant " << variant;
  }
}

namespace
{
/// A sheared 3D packing of 800 spheres: generated, then one wall moving.
std::string sheared_packing(NormalLaw law, double restitution)
{
  ContactParameters p;
  p.normal_law = law;
  p.normal_stiffness = 1e7;
  p.youngs_modulus = 1e9;
  p.friction = 0.5;
  p.wall_friction = 0.3;
  p.restitution = restitution;
  p.local_damping = 0.3;
  // Walls of their own material under Hertz (a law of their own in the batches).
  if (law == NormalLaw::hertz)
    p.wall_material = WallMaterial::rigid;
  Simulation<3> sim(p);
  sim.set_threads(1);
  GenerationParameters g;
  g.n_particles = 800;
  g.mean_radius = 0.5e-3;
  g.pore_ratio = 0.6;
  g.expansion_stages = 5;
  g.steps_per_stage = 100;
  g.max_relaxation_steps = 500;
  g.seed = 5;
  generate_in_box<3>(sim, g, {{1.0, 1.0, 1.0}});
  std::ostringstream out;
  sim.save_state(out);
  return out.str();
}

Simulation<3> continue_run(const std::string& state, bool batching, unsigned int threads)
{
  Simulation<3> sim;
  std::istringstream in(state);
  sim.load_state(in);
  sim.set_simd(batching);
  sim.set_threads(threads);
  sim.set_parallel_threshold(threads > 1 ? 0 : 512);
  // Shear: the top wall slides, so contacts open, close and slide.
  sim.walls().back().velocity[0] = 0.05;
  // Some particles with a prescribed motion: the AVX2 kicks skip their blocks.
  for (std::uint32_t i : {0u, 1u, 2u, 37u, 401u})
  {
    sim.fixed_particles()[i] = 1;
    sim.velocities()[i] = Vec<3>{{0.01, 0.0, 0.0}};
  }
  sim.step(400);
  return sim;
}

template <class T>
bool same_bits(Span<const T> a, Span<const T> b)
{
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
} // namespace

TEST(DemContactBatch, BatchedAndScalarRunsAreBitForBitEqual)
{
  for (const auto& [law, e] : {std::pair{NormalLaw::linear, 0.5},
                               {NormalLaw::hertz, 0.3},
                               {NormalLaw::linear, 1.0}})
  {
    const std::string state = sheared_packing(law, e);
    for (unsigned int threads : {1u, 2u})
    {
      const Simulation<3> a = continue_run(state, false, threads),
                          b = continue_run(state, true, threads);
      EXPECT_TRUE(same_bits(a.positions(), b.positions()));
      EXPECT_TRUE(same_bits(a.velocities(), b.velocities()));
      EXPECT_TRUE(same_bits(a.spins(), b.spins()));
      EXPECT_TRUE(same_bits(a.forces(), b.forces()));
      EXPECT_TRUE(same_bits(a.torques(), b.torques()));
      const auto ca = a.contacts(), cb = b.contacts();
      ASSERT_EQ(ca.size(), cb.size());
      bool forces_equal = true;
      for (std::size_t k = 0; k < ca.size(); ++k)
        forces_equal = forces_equal &&
                       std::memcmp(&ca[k].force, &cb[k].force, sizeof(ca[k].force)) == 0;
      EXPECT_TRUE(forces_equal);
      EXPECT_EQ(a.elastic_energy(), b.elastic_energy());
      unsigned int wall_contacts = 0;
      for (std::size_t k = 0; k < a.walls().size(); ++k)
      {
        EXPECT_EQ(std::memcmp(&a.walls()[k].force, &b.walls()[k].force, sizeof(Vec<3>)),
                  0);
        EXPECT_EQ(a.walls()[k].stiffness, b.walls()[k].stiffness);
        EXPECT_EQ(a.walls()[k].n_contacts, b.walls()[k].n_contacts);
        wall_contacts += a.walls()[k].n_contacts;
      }
      EXPECT_GT(wall_contacts, 200u);
      EXPECT_GT(a.n_contacts(), 1500u);
      // The run moved: the state is not the loaded one.
      EXPECT_GT(a.kinetic_energy(), 0.0);
    }
  }
}

TEST(DemContactBatch, SimdKicksIn2DGiveTheScalarBits)
{
  ContactParameters p;
  p.normal_stiffness = 1e7;
  p.friction = 0.5;
  p.local_damping = 0.5;
  Simulation<2> sim(p);
  sim.set_threads(1);
  GenerationParameters g;
  g.n_particles = 1003; // not a multiple of 4: a scalar tail
  g.mean_radius = 0.5e-3;
  g.pore_ratio = 0.2;
  g.expansion_stages = 5;
  g.steps_per_stage = 100;
  g.max_relaxation_steps = 500;
  generate_in_box<2>(sim, g, {{1.0, 1.0}});
  std::ostringstream out;
  sim.save_state(out);
  auto run = [&](bool simd)
  {
    Simulation<2> s;
    std::istringstream in(out.str());
    s.load_state(in);
    s.set_simd(simd);
    s.walls().back().velocity[0] = 0.05;
    s.fixed_particles()[5] = 1;
    s.velocities()[5] = Vec<2>{{0.0, 0.01}};
    s.step(400);
    return s;
  };
  const Simulation<2> a = run(false), b = run(true);
  EXPECT_TRUE(same_bits(a.positions(), b.positions()));
  EXPECT_TRUE(same_bits(a.velocities(), b.velocities()));
  EXPECT_TRUE(same_bits(a.spins(), b.spins()));
  EXPECT_TRUE(same_bits(a.rotations(), b.rotations()));
  EXPECT_GT(a.kinetic_energy(), 0.0);
  EXPECT_GT(a.n_contacts(), 1000u);
}
