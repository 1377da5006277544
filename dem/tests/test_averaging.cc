// Averaging of seed §2.3: the five-particle rotation example (Figs. 2.20-2.21),
// stress of eq. 2.16, and strain rates by best fit and Delaunay.
#include "dem/engine/averaging.h"
#include "dem/engine/field_maps.h"
#include "dem/engine/generation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

using namespace cosserat::dem;

namespace
{
/// Centre particle spinning counter-clockwise at +w, four touching
/// neighbours spinning clockwise at -w, no translation.
template <int dim>
Simulation<dim> five_particles(double r, double w)
{
  Simulation<dim> sim;
  auto spin = [](double s)
  {
    if constexpr (dim == 2)
      return s;
    else
      return Vec<3>{{0, 0, s}};
  };
  Vec<dim> o{};
  sim.add_particle(o, r, {}, spin(w));
  for (int k = 0; k < 4; ++k)
  {
    Vec<dim> x{};
    x[0] = 2 * r * std::cos(k * M_PI / 2);
    x[1] = 2 * r * std::sin(k * M_PI / 2);
    sim.add_particle(x, r, {}, spin(-w));
  }
  return sim;
}

double z_of(double w)
{
  return w;
}
double z_of(const Vec<3>& w)
{
  return w[2];
}
} // namespace

template <int dim>
void check_five_particle_example()
{
  const double r = 1e-3, w = 2.0;
  const auto sim = five_particles<dim>(r, w);
  const Vec<dim> o{};
  // R <= r: the circle lies in the centre particle.
  EXPECT_NEAR(z_of(average_rotation<dim>(sim, o, 0.5 * r)), w, 1e-12);
  EXPECT_NEAR(z_of(average_rotation<dim>(sim, o, r)), w, 1e-12);
  // Each neighbour contributes -w (R - 2r)/R at the point nearest its centre
  // (times 3/2 in 3D, see average_rotation).
  const double f = dim == 2 ? 1.0 : 1.5;
  // r < R < 2r: counter-clockwise.
  EXPECT_NEAR(z_of(average_rotation<dim>(sim, o, 1.5 * r)), f * w / 3, 1e-12);
  // R = 2r: the intersect velocities vanish.
  EXPECT_NEAR(z_of(average_rotation<dim>(sim, o, 2 * r)), 0.0, 1e-12);
  // R > 2r: clockwise.
  EXPECT_NEAR(z_of(average_rotation<dim>(sim, o, 2.5 * r)), -f * w / 5, 1e-12);
}

TEST(DemAveraging, FiveParticleRotationExampleIsReproducedInTwoDimensions)
{
  check_five_particle_example<2>();
}
TEST(DemAveraging, FiveParticleRotationExampleIsReproducedInThreeDimensions)
{
  check_five_particle_example<3>();
}

TEST(DemAveraging, RigidRotationOfAPackingIsRecovered)
{
  Simulation<2> sim;
  SeededRandom rng(5);
  const double omega = 3.0;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
    {
      const Vec<2> x{
          {i * 1e-3 + rng.uniform(-1e-4, 1e-4), j * 1e-3 + rng.uniform(-1e-4, 1e-4)}};
      const Vec<2> c{{9.5e-3, 9.5e-3}};
      sim.add_particle(x, 0.45e-3, cross(omega, x - c), omega);
    }
  const Vec<2> c{{9.5e-3, 9.5e-3}};
  for (double R : {1e-3, 2.5e-3, 4e-3})
    EXPECT_NEAR(average_rotation<2>(sim, c, R), omega, 1e-12 * omega);
  // The best fit and the Delaunay tessellation give the same spin.
  const auto L = best_fit_velocity_gradient<2>(sim, c, 8e-3);
  EXPECT_NEAR(0.5 * (L[1][0] - L[0][1]), omega, 1e-9);
  const auto Ld = delaunay_velocity_gradient<2>(sim, c, 8e-3);
  EXPECT_NEAR(0.5 * (Ld[1][0] - Ld[0][1]), omega, 1e-9);
}

template <int dim>
void check_affine_field()
{
  SeededRandom rng(11);
  Tensor<dim> L;
  for (auto& row : L)
    for (auto& v : row)
      v = rng.uniform(-1, 1);
  Vec<dim> v0;
  for (int d = 0; d < dim; ++d)
    v0[d] = rng.uniform(-1, 1);
  std::vector<Vec<dim>> x, v;
  for (int k = 0; k < 60; ++k)
  {
    Vec<dim> p, u = v0;
    for (int d = 0; d < dim; ++d)
      p[d] = rng.uniform(0, 0.01);
    for (int i = 0; i < dim; ++i)
      for (int j = 0; j < dim; ++j)
        u[i] += L[i][j] * p[j];
    x.push_back(p);
    v.push_back(u);
  }
  const auto Lb = best_fit_velocity_gradient<dim>(x, v);
  std::size_t n_simplices = 0;
  const auto Ld = delaunay_velocity_gradient<dim>(x, v, &n_simplices);
  EXPECT_GT(n_simplices, 60u);
  for (int i = 0; i < dim; ++i)
    for (int j = 0; j < dim; ++j)
    {
      EXPECT_NEAR(Lb[i][j], L[i][j], 1e-10);
      EXPECT_NEAR(Ld[i][j], L[i][j], 1e-9);
    }
}

TEST(DemAveraging, BestFitAndDelaunayRecoverAnAffineVelocityField2D)
{
  check_affine_field<2>();
}
TEST(DemAveraging, BestFitAndDelaunayRecoverAnAffineVelocityField3D)
{
  check_affine_field<3>();
}

// One interior particle moves against a simple shear: the tessellation
// average depends on the hull's velocities only, the best fit sees it.
TEST(DemAveraging, InteriorParticleChangesTheBestFitNotTheDelaunayAverage)
{
  std::vector<Vec<2>> x, v;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
    {
      x.push_back({{i * 1.0 + 0.01 * j, j * 1.0}});
      v.push_back({{0.1 * j, 0.0}}); // simple shear dv_x/dy = 0.1
    }
  v[6] = {{-1.0, 0.0}}; // interior, off the centroid
  const auto Lb = best_fit_velocity_gradient<2>(x, v);
  const auto Ld = delaunay_velocity_gradient<2>(x, v);
  EXPECT_NEAR(Ld[0][1], 0.1, 1e-9);
  EXPECT_NEAR(Ld[0][0], 0.0, 1e-9);
  EXPECT_GT(std::abs(Lb[0][1] - 0.1) + std::abs(Lb[0][0]), 0.01);
}

TEST(DemAveraging, BallIntersectionVolumesMatchClosedForms)
{
  EXPECT_NEAR(ball_intersection_volume<2>(1, 1, 1), 2 * M_PI / 3 - std::sqrt(3.0) / 2,
              1e-12);
  EXPECT_NEAR(ball_intersection_volume<3>(1, 1, 1), 5 * M_PI / 12, 1e-12);
  EXPECT_NEAR(ball_intersection_volume<2>(3, 1, 1), M_PI, 1e-12);
  EXPECT_EQ(ball_intersection_volume<3>(1, 1, 2.5), 0.0);
}

// Stress of eq. 2.16 for a compressed pair and a loaded tangential spring:
// sigma_ij = -(1/V) l_i f_j, V the solid volume, skew part from the friction.
TEST(DemAveraging, StressOfAPairFollowsEq216)
{
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.restitution = 1.0;
  p.friction = 10.0;
  p.tangential_damping = false;
  Simulation<2> sim(p);
  sim.set_threads(1);
  const double r = 1e-3, delta = 2e-5;
  sim.add_particle({{0, 0}}, r);
  sim.add_particle({{2 * r - delta, 0}}, r);
  sim.fixed_particles()[0] = sim.fixed_particles()[1] = 1;
  sim.set_time_step(1e-7);
  sim.velocities()[1] = {{0, 1e-6 / (100 * 1e-7)}};
  sim.step(100);
  sim.velocities()[1] = {{0, 0}};
  sim.step();
  const auto a = average_stress<2>(sim, {{r, 0}}, 10 * r);
  const double V = M_PI * 25 * r * r;                 // the averaging circle
  EXPECT_NEAR(a.volume, 2 * M_PI * r * r, 1e-12 * V); // solid volume inside
  EXPECT_NEAR(a.region_volume, V, 1e-12 * V);
  ASSERT_EQ(a.n_contacts, 1u);
  const Vec<2> l = sim.positions()[0] - sim.positions()[1]; // from 1 to 0
  const Vec<2> f0 = sim.forces()[0];
  EXPECT_NEAR(a.sigma[0][0], -l[0] * f0[0] / V, 1e-9 * std::abs(l[0] * f0[0] / V));
  EXPECT_NEAR(a.sigma[0][1], -l[0] * f0[1] / V, 1e-9 * std::abs(l[0] * f0[1] / V));
  EXPECT_NEAR(a.sigma[1][0], -l[1] * f0[0] / V, 1e-6 * std::abs(l[0] * f0[0] / V));
  EXPECT_LT(a.sigma[0][0], 0); // compression negative
  EXPECT_NEAR(a.skew, 0.5 * std::abs(a.sigma[0][1] - a.sigma[1][0]),
              1e-12 * std::abs(a.sigma[0][0]));
  EXPECT_GT(a.skew, 0.01 * std::abs(a.sigma[0][0]));
}

TEST(DemAveraging, SymmetricEigenvaluesAreTheRootsOfTheCharacteristicPolynomial)
{
  const Tensor<3> t{{{2, 1, 0}, {1, 2, 0}, {0, 0, 5}}};
  const auto e = symmetric_eigenvalues<3>(t);
  EXPECT_NEAR(e[0], 1, 1e-12);
  EXPECT_NEAR(e[1], 3, 1e-12);
  EXPECT_NEAR(e[2], 5, 1e-12);
  const auto e2 = symmetric_eigenvalues<2>(Tensor<2>{{{-3, 1}, {1, -3}}});
  EXPECT_NEAR(e2[0], -4, 1e-12);
  EXPECT_NEAR(e2[1], -2, 1e-12);
}

// The pore-ratio map for the FE model: a square lattice of disks has
// e = 4/pi - 1 everywhere (cells clipped at the sides included); a lattice
// twice as sparse on the right half has e = 8/pi - 1 there.
TEST(DemFieldMaps, PoreRatioAndRotationMapsOfLatticesAreExact)
{
  Simulation<2> sim;
  const double r = 0.5e-3;
  for (int row = 0; row < 20; ++row)
    for (int col = 0; col < 20; ++col)
      if (col < 10 || col % 2 == 0)
        sim.add_particle({{(col + 0.5) * 2 * r, (row + 0.5) * 2 * r}}, r);
  // Right half: columns 10, 12, ..., 18 kept; the right side ends at column 18.
  const auto g = pore_ratio_map<2>(sim, 2 * r, 4 * r);
  const double W = 38 * r, H = 40 * r;
  EXPECT_NEAR((g.nx - 1) * g.hx, W, 1e-12);
  EXPECT_NEAR((g.ny - 1) * g.hy, H, 1e-12);
  EXPECT_EQ(g.nx, 20u);
  EXPECT_EQ(g.ny, 21u);
  for (std::size_t j = 0; j < g.ny; ++j)
  {
    // Left: dense lattice, including the corner and side cells.
    for (std::size_t i = 0; i <= 6; ++i)
      EXPECT_NEAR(g.values[j * g.nx + i], 4 / M_PI - 1, 0.01) << i << ' ' << j;
    // Right, away from the transition: every other column.
    for (std::size_t i = 13; i + 2 < g.nx; ++i)
      EXPECT_NEAR(g.values[j * g.nx + i], 8 / M_PI - 1, 0.05) << i << ' ' << j;
  }
  // Rotation: particles turned by 0.01 rad on the left, -0.02 on the right.
  for (std::size_t i = 0; i < sim.n_particles(); ++i)
    sim.rotations()[i] = sim.positions()[i][0] < 20 * r ? 0.01 : -0.02;
  const auto rot = rotation_map<2>(sim, 2 * r, 4 * r);
  EXPECT_NEAR(rot.values[5 * rot.nx + 2], 0.01, 1e-12);
  EXPECT_NEAR(rot.values[5 * rot.nx + 17], -0.02, 1e-12);
  // 3D: the FE rotation is about e_x x e_z = -e_y.
  Simulation<3> s3;
  s3.add_particle({{r, r, r}}, r);
  s3.add_particle({{3 * r, r, r}}, r);
  s3.rotations()[0] = s3.rotations()[1] = Vec<3>{{0.5, 0.03, 0.7}};
  const auto r3 = rotation_map<3>(s3, 2 * r, 4 * r);
  for (double v : r3.values)
    EXPECT_NEAR(v, -0.03, 1e-12);
  // The CSV: header x,y,e, mm from the lower-left corner, x fastest.
  const std::string path = "/tmp/cosserat_dem_pore_ratio_map.csv";
  write_plane_grid_csv(path, g, "e");
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x,y,e");
  std::getline(in, line);
  EXPECT_EQ(line.substr(0, 4), "0,0,");
  std::getline(in, line);
  EXPECT_EQ(line.substr(0, 4), "1,0,"); // 2 r = 1 mm
}
