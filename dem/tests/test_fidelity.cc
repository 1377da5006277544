// Fidelity of the contact laws: rigid walls by default, and oblique impacts
// that never create energy (the incremental tangential force).
#include "dem/app/dem_parameters.h"
#include "dem/engine/particle_io.h"
#include "dem/engine/simulation.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace cosserat::dem;

namespace
{
/// Glass of Chung & Ooi's test 1 (E = 48 GPa, nu = 0.2, rho = 2800), Hertz.
ContactParameters glass()
{
  ContactParameters p;
  p.normal_law = NormalLaw::hertz;
  p.youngs_modulus = 48e9;
  p.poisson_ratio = 0.2;
  p.density = 2800;
  p.restitution = 1.0;
  p.local_damping = 0.0;
  return p;
}

struct Impact
{
  double energy_ratio = 0;           ///< kinetic energy after over before
  double max_overlap = 0;            ///< [m]
  double tangential_restitution = 0; ///< -v_t(after)/v_t(before) at the contact point
};

/**
 * A sphere (3D) or disk (2D) of radius R at speed v and angle @p degrees
 * from the contact normal onto a wall, or (@p pair) onto an equal particle
 * coming the other way, without gravity, at @p step_factor times the
 * automatic step, until the contact opens.
 */
template <int dim>
Impact oblique_impact(const ContactParameters& p, double degrees, bool pair = false,
                      bool simd = true, double step_factor = 1.0)
{
  const double R = 0.01, v = 3.9;
  Simulation<dim> sim(p);
  sim.set_threads(1);
  sim.set_simd(simd);
  if (!pair)
  {
    Wall<dim> wall;
    wall.normal[dim - 1] = 1.0;
    sim.add_wall(wall);
  }
  const double a = degrees * M_PI / 180;
  Vec<dim> x{}, u{};
  x[dim - 1] = R + 1e-7;
  u[0] = v * std::sin(a);
  u[dim - 1] = -v * std::cos(a);
  sim.add_particle(x, R, u);
  if (pair)
    sim.add_particle(-1.0 * x, R, -1.0 * u);
  const auto dt = sim.automatic_time_step(0.05, 2 * v);
  sim.set_time_step(step_factor * dt.dt);
  const double e0 = sim.kinetic_energy();
  Impact out;
  bool touched = false;
  auto overlap = [&]()
  {
    return pair ? 2 * R - norm(sim.positions()[0] - sim.positions()[1])
                : R - sim.positions()[0][dim - 1];
  };
  for (int k = 0; k < 10000000; ++k)
  {
    sim.step();
    const double delta = overlap();
    out.max_overlap = std::max(out.max_overlap, delta);
    touched = touched || delta > 0;
    if (touched && delta < -1e-7)
      break;
  }
  out.energy_ratio = sim.kinetic_energy() / e0;
  // The contact point's tangential velocity: v_x + (w x R(-e_n))_x.
  double vt = sim.velocities()[0][0];
  if constexpr (dim == 3)
    vt -= R * sim.spins()[0][1];
  else
    vt += R * sim.spins()[0];
  out.tangential_restitution = u[0] != 0 ? vt / u[0] : 0.0;
  return out;
}
} // namespace

TEST(DemFidelity, WallsAreRigidByDefault)
{
  EXPECT_EQ(ContactParameters{}.wall_material, WallMaterial::rigid);
  dealii::ParameterHandler prm;
  declare_run_parameters(prm);
  prm.enter_subsection("Contact");
  EXPECT_EQ(prm.get("Wall material"), "rigid");
  prm.leave_subsection();
  // A sphere on a wall at the defaults: the Hertz overlap of a rigid wall,
  // (15 m v^2 / (16 E* sqrt(R)))^{2/5} with E* = E/(1 - nu^2) (the
  // particle-material wall gave 32 % more).
  ContactParameters p = glass();
  p.friction = 0;
  const Impact i = oblique_impact<3>(p, 0);
  const double R = 0.01, v = 3.9, m = 2800 * 4.0 / 3 * M_PI * R * R * R;
  const double e_star = 48e9 / (1 - 0.2 * 0.2);
  const double k_hz = 4.0 / 3.0 * e_star * std::sqrt(R);
  EXPECT_NEAR(i.max_overlap / hertz_max_overlap(k_hz, m, v), 1.0, 2e-3);
}

TEST(DemFidelity, NoObliqueImpactCreatesEnergy)
{
  // Undamped Hertz with friction 0.4, sphere on a rigid wall and sphere on
  // sphere, at angles from the normal from nearly head-on (the contact
  // sticks) to grazing (it slides), in 3D (SIMD batches and the scalar
  // kernel) and 2D, for tangential stiffness ratios 0.5 and 1: at a fine
  // step no impact returns more kinetic energy than it came with (to the
  // 3e-8 of the head-on integration), and at the automatic step none returns
  // more than the head-on impact (the integration's own error, up to 6e-5).
  ContactParameters p = glass();
  p.friction = 0.4;
  p.wall_friction = 0.4;
  for (double ratio : {0.5, 1.0})
    for (bool pair : {false, true})
    {
      p.tangential_stiffness_ratio = ratio;
      const double head_on = oblique_impact<3>(p, 0.0, pair).energy_ratio;
      for (double deg : {1.0, 2.0, 5.0, 10.0, 20.0, 45.0, 70.0, 89.0})
      {
        const std::string what = std::to_string(deg) + " degrees, ratio " +
                                 std::to_string(ratio) + (pair ? ", pair" : ", wall");
        EXPECT_LE(oblique_impact<3>(p, deg, pair, true, 0.1).energy_ratio, 1.0 + 1e-6)
            << what;
        for (bool simd : {true, false})
          EXPECT_LE(oblique_impact<3>(p, deg, pair, simd).energy_ratio, head_on + 1e-9)
              << what << ", simd " << simd;
        EXPECT_LE(oblique_impact<2>(p, deg, pair, true, 0.1).energy_ratio, 1.0 + 1e-6)
            << what << ", 2D";
      }
    }
  // The defect the incremental force removes: the total spring on a
  // stiffness that grows with the overlap gains 2e-4 at 5 degrees and 1e-3
  // at 10 (tangential restitution above 1), at the fine step too.
  p.tangential_model = TangentialModel::linear_history;
  for (double deg : {5.0, 10.0})
  {
    const Impact i = oblique_impact<3>(p, deg, false, true, 0.1);
    EXPECT_GT(i.energy_ratio, 1.0 + 1e-4) << deg;
    EXPECT_GT(i.tangential_restitution, 1.0) << deg;
  }
}

TEST(DemFidelity, IncrementalAndTotalTangentialSpringsAgreeForTheLinearLaw)
{
  // k_t is constant for the linear law: the two tangential models are the
  // same law, and the incremental one is computed to the same bits.
  ContactParameters p;
  p.normal_stiffness = 1e7;
  p.friction = 0.4;
  p.wall_friction = 0.4;
  p.restitution = 0.8;
  const Impact a = oblique_impact<3>(p, 20.0);
  p.tangential_model = TangentialModel::linear_history;
  const Impact b = oblique_impact<3>(p, 20.0);
  EXPECT_EQ(a.energy_ratio, b.energy_ratio);
  EXPECT_EQ(a.tangential_restitution, b.tangential_restitution);
  EXPECT_LT(a.energy_ratio, 1.0);
}

namespace
{
std::vector<unsigned char> from_base64(const std::string& s)
{
  std::vector<unsigned char> out;
  unsigned v = 0;
  int bits = 0;
  for (char c : s)
  {
    int d = -1;
    if (c >= 'A' && c <= 'Z')
      d = c - 'A';
    else if (c >= 'a' && c <= 'z')
      d = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      d = c - '0' + 52;
    else if (c == '+')
      d = 62;
    else if (c == '/')
      d = 63;
    if (d < 0)
      continue;
    v = (v << 6) | d;
    bits += 6;
    if (bits >= 8)
    {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((v >> bits) & 0xff));
    }
  }
  return out;
}

/// The doubles of the DataArray @p name of a compressed binary VTU file.
std::vector<double> vtu_doubles(const std::string& vtu, const std::string& name)
{
  const auto at = vtu.find("Name=\"" + name + "\"");
  EXPECT_NE(at, std::string::npos) << name;
  if (at == std::string::npos)
    return {};
  const auto begin = vtu.find('>', at) + 2, end = vtu.find("\n</DataArray>", at);
  const std::string body = vtu.substr(begin, end - begin);
  // The header: 4 UInt64 (32 bytes), 44 base64 characters.
  const auto header = from_base64(body.substr(0, 44));
  std::uint64_t h[4];
  std::memcpy(h, header.data(), sizeof h);
  const auto z = from_base64(body.substr(44));
  EXPECT_EQ(z.size(), h[3]);
  std::vector<double> v(h[1] / sizeof(double));
  uLongf size = h[1];
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(v.data()), &size, z.data(), z.size()),
            Z_OK);
  return v;
}
} // namespace

TEST(DemFidelity, ParticleVtuIsCompressedBinaryWithForcesTorquesAndStresses)
{
  // Two spheres pressed together and spinning, one touching a wall.
  ContactParameters p;
  p.normal_stiffness = 1e6;
  p.friction = 0.5;
  Simulation<3> sim(p);
  sim.set_threads(1);
  Wall<3> wall;
  wall.point[0] = -1.0e-3;
  wall.normal[0] = 1.0;
  sim.add_wall(wall);
  const double r = 1e-3;
  sim.add_particle({{0, 0, 0}}, r, {{0, 0, 0.01}}, {{0, 0, 3}});
  sim.add_particle({{1.9e-3, 0, 0}}, r, {{0, 0.01, 0}}, {{1, 0, 0}});
  sim.step(3);
  const auto d = std::filesystem::temp_directory_path() / "cosserat_dem_test_vtu";
  std::filesystem::create_directories(d);
  const std::string path = (d / "particles.vtu").string();
  write_particles_vtu<3>(path, sim);
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  const std::string vtu = s.str();
  EXPECT_NE(vtu.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_EQ(vtu.find("format=\"ascii\""), std::string::npos);
  const auto force = vtu_doubles(vtu, "force"), torque = vtu_doubles(vtu, "torque"),
             velocity = vtu_doubles(vtu, "velocity"), spin = vtu_doubles(vtu, "spin"),
             stress = vtu_doubles(vtu, "stress");
  ASSERT_EQ(force.size(), 6u);
  ASSERT_EQ(stress.size(), 18u);
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_EQ(force[3 * i + k], sim.forces()[i][k]);
      EXPECT_EQ(torque[3 * i + k], sim.torques()[i][k]);
      EXPECT_EQ(velocity[3 * i + k], sim.velocities()[i][k]);
      EXPECT_EQ(spin[3 * i + k], sim.spins()[i][k]);
    }
  EXPECT_NE(torque[0], 0.0);
  // The stress of particle 1 (one contact, with 0): -a F_n / V n (x) n in
  // the normal part, a the lever r - delta/2.
  const auto c = sim.contacts();
  const double delta = 2 * r - norm(sim.positions()[1] - sim.positions()[0]);
  const double v = 4.0 / 3.0 * M_PI * r * r * r;
  double fn1 = 0;
  for (const auto& ct : c)
    if (ct.j == 1 || ct.i == 1)
      fn1 = ct.normal_force;
  // (to 1e-6: after three steps the normal is 1e-5 rad off the x axis)
  EXPECT_NEAR(stress[9 + 0], -(r - 0.5 * delta) * fn1 / v, 1e-6 * std::abs(fn1 / v * r));
  // Both particles' stresses times their volumes sum to the sum of eq. 2.16
  // over the contacts (branch vectors from the centres, the wall included).
  double total = 0, expected = 0;
  for (int i = 0; i < 2; ++i)
    total += stress[9 * i] * v;
  for (const auto& ct : c)
  {
    expected += (ct.point[0] - sim.positions()[ct.i][0]) * ct.force[0];
    if (ct.j >= 0)
      expected -= (ct.point[0] - sim.positions()[ct.j][0]) * ct.force[0];
  }
  EXPECT_NEAR(total, expected, 1e-12 * std::abs(expected));
  EXPECT_LT(total, 0.0); // compression negative
}
