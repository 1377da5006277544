// The Abaqus UMAT host (abaqus/umat_law.h) with the Fortran UMATs of this
// folder and the project's own exported umat_: the calling convention, the
// micropolar completion, PNEWDT, non-finite output, closed-form solutions
// in the material-point driver, and the round trip of the native laws
// through libcosserat_abaqus.so.
#include "abaqus/abi.h"
#include "abaqus/umat_law.h"
#include "common/input_error.h"
#include "material/elastic_law.h"
#include "material/law_registry.h"
#include "material/material_parameters.h"
#include "point/strain_path_driver.h"
#include "tests/testing/random_states.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace cosserat;
using namespace cosserat::material;

namespace
{
const std::string test_umats = COSSERAT_TEST_UMATS;
const std::string exported = COSSERAT_ABAQUS_LIBRARY;

/// The law of a material section given as parameter-file lines (inside the
/// section; "Abaqus umat/X = v" lines go to the law's subsection).
MaterialSection section(const std::string& law, const std::vector<std::string>& lines)
{
  dealii::ParameterHandler prm;
  declare_material_section(prm);
  std::string text = "set Law = " + law + "\n";
  std::string sub;
  for (const auto& l : lines)
  {
    const auto slash = l.find('/');
    if (slash != std::string::npos && l.find('=') > slash)
      sub += "  set " + l.substr(slash + 1) + "\n";
    else
      text += "set " + l + "\n";
  }
  text += "subsection " + law_subsection(law) + "\n" + sub + "end\n";
  prm.parse_input_from_string(text);
  return parse_material_section(prm, "Material");
}

/// The host with the test UMATs of umat_tests.f (ELASTIC unless the lines
/// name another material).
std::shared_ptr<const MaterialLaw> umat(const std::vector<std::string>& lines)
{
  std::vector<std::string> all = {"Abaqus umat/Library = " + test_umats,
                                  "Abaqus umat/Material name = ELASTIC"};
  all.insert(all.end(), lines.begin(), lines.end());
  return section("abaqus umat", all).law;
}

std::string section_error(const std::string& law, const std::vector<std::string>& lines)
{
  try
  {
    section(law, lines);
  }
  catch (const InputError& e)
  {
    return e.what();
  }
  return "";
}

/// An isotropic state of -100 kPa, initialised by @p law.
State isotropic_state(const MaterialLaw& law)
{
  State s;
  s.stress = {{-100, -100, -100, 0, 0}};
  law.initialize_state(s);
  return s;
}

/// Index of an internal variable by name.
unsigned int slot(const MaterialLaw& law, const std::string& name)
{
  const auto v = law.internal_variables();
  for (unsigned int i = 0; i < v.size(); ++i)
    if (v[i].name == name)
      return i;
  ADD_FAILURE() << "no internal variable " << name;
  return 0;
}

double relative_difference(const State& a, const State& b)
{
  const auto x = a.generalized(), y = b.generalized();
  double d = 0, n = 0;
  for (unsigned int i = 0; i < n_generalized; ++i)
  {
    d = std::max(d, std::abs(x[i] - y[i]));
    n = std::max(n, std::abs(y[i]));
  }
  return d / n;
}

// Elastic constants of law (c) and the E, nu of the Fortran UMAT.
constexpr double lambda = 5000, mu = 10000, mu_c = 5000;
const double young = mu * (3 * lambda + 2 * mu) / (lambda + mu);
const double poisson = lambda / (2 * (lambda + mu));
std::string elastic_props(double scale = 1.0)
{
  std::ostringstream s;
  s << std::setprecision(17) << "Abaqus umat/Properties = " << young * scale << ", "
    << poisson;
  return s.str();
}
} // namespace

TEST(UmatHost, PassesEveryArgumentAsAbaqusDefinesIt)
{
  for (const int ntens : {4, 6})
  {
    const auto law = umat({"Abaqus umat/Components = " + std::to_string(ntens),
                           "Abaqus umat/Number of state variables = 18",
                           "Abaqus umat/Void ratio state variable = 0",
                           "Abaqus umat/Material name = ABI PROBE",
                           "Abaqus umat/Properties = 0.5, 7, 8",
                           "Abaqus umat/Micropolar shear modulus from = given",
                           "Abaqus umat/Micropolar shear modulus = 100"});
    State s = isotropic_state(*law);
    s.internal[slot(*law, "umat_strain_11")] = 1e-3;
    s.internal[slot(*law, "umat_strain_12")] = 2e-4;
    PointContext where;
    where.element = 7;
    where.point = 3;
    where.coordinates = {{1.5, 2.5, 0}};
    where.characteristic_length = 0.25;
    where.time = 0.3;
    where.time_increment = 0.1;
    where.step = 2;
    where.increment = 11;
    StrainIncrement d;
    d.strain = {{1e-4, 2e-4, 0, 3e-4, 1e-4}}; // gamma12 = 4e-4
    State end;
    Tangent K;
    const auto r = law->integrate_at(where, s, d, end, &K, 0);
    ASSERT_TRUE(r.ok()) << r.message;
    const std::vector<double> expected = {
        80,         // LEN(CMNAME): the hidden length
        9,          // LEN_TRIM('ABI PROBE'), blank padded
        3,          // NDI
        ntens - 3., // NSHR
        double(ntens),
        7,
        3,
        11,
        2, // NOEL, NPT, KINC, JSTEP(1)
        0.25,
        1.5,
        2.5,
        0.1,
        0.3,                 // CELENT, COORDS(1..2), DTIME, TIME(2)
        3,                   // NPROPS
        0.5 * (2e-4 + 4e-4), // DFGRD1(1,2) = I + eps at the end
        1,                   // DROT(1,1)
        1e-3};               // STRAN(1)
    for (unsigned int i = 0; i < expected.size(); ++i)
      EXPECT_NEAR(end.internal[i], expected[i], 1e-15) << "STATEV(" << i + 1 << ")";
    // DDSDDE(I, J) = 0.5 (1 + 10 I + J), read column-major: a transpose, or
    // a leading dimension of 4 with NTENS = 6, would change these
    auto D = [](int I, int J) { return 0.5 * (1 + 10 * I + J); };
    EXPECT_DOUBLE_EQ(K(c11, c22), D(1, 2));
    EXPECT_DOUBLE_EQ(K(c22, c11), D(2, 1));
    EXPECT_DOUBLE_EQ(K(c11, c12), D(1, 4));
    EXPECT_DOUBLE_EQ(K(c11, c21), D(1, 4)); // both enter gamma12
    EXPECT_DOUBLE_EQ(K(c12, c11), D(4, 1));
    EXPECT_DOUBLE_EQ(K(c33, c22), D(3, 2));
    // the skew part from mu_c = 0.5 G, G = 100 given
    EXPECT_DOUBLE_EQ(K(c12, c12), D(4, 4) + 50);
    EXPECT_DOUBLE_EQ(K(c12, c21), D(4, 4) - 50);
    EXPECT_DOUBLE_EQ(K(c31, c31), 150.0); // l^2 (G + mu_c), l = 1
    // STRESS += DDSDDE DSTRAN with DSTRAN = (1e-4, 2e-4, 0, 4e-4)
    const double dstran[4] = {1e-4, 2e-4, 0, 4e-4};
    for (int I = 1; I <= 4; ++I)
    {
      double ds = 0;
      for (int J = 1; J <= 4; ++J)
        ds += D(I, J) * dstran[J - 1];
      const double got =
          I < 4 ? end.stress[I - 1] : 0.5 * (end.stress[3] + end.stress[4]);
      EXPECT_NEAR(got, (I < 4 ? -100 : 0) + ds, 1e-13) << I;
    }
    EXPECT_NEAR(end.internal[slot(*law, "umat_strain_12")], 6e-4, 1e-18);
  }
}

TEST(UmatHost, RunsAUmatWithoutStateVariables)
{
  const auto law = umat({elastic_props(), "Abaqus umat/Number of state variables = 0",
                         "Abaqus umat/Void ratio state variable = 0"});
  const State s = isotropic_state(*law);
  EXPECT_EQ(s.internal.size(), law->internal_variables().size());
  StrainIncrement d;
  d.strain[c11] = -1e-4;
  State end;
  ASSERT_TRUE(law->integrate(s, d, end, nullptr).ok());
  EXPECT_NEAR(end.stress[c11], -100 - (lambda + 2 * mu) * 1e-4, 1e-9);
  EXPECT_NEAR(end.stress[c22], -100 - lambda * 1e-4, 1e-9);
}

// With G = mu given and mu_c / G = 0.5, an isotropic elastic UMAT with the
// same lambda and mu is law (c), eqs. 4.36-4.37, couple stresses and
// skew part included; in kPa and through a UMAT in MPa; with NTENS = 4
// and 6; G from DDSDDE(4,4) gives the same.
TEST(UmatHost, ElasticUmatWithTheMicropolarTermsIsLawC)
{
  const double l = 0.7;
  ElasticConstants c;
  c.lambda = lambda;
  c.mu = mu;
  c.mu_c = mu_c;
  const MicropolarElasticLaw native(c, l);
  for (const std::string variant : {"4", "6", "MPa", "DDSDDE"})
  {
    const bool mpa = variant == "MPa";
    std::vector<std::string> lines = {
        elastic_props(mpa ? 1e-3 : 1.0),
        "Internal length = 0.7",
        "Abaqus umat/Components = " + std::string(variant == "6" ? "6" : "4"),
        "Abaqus umat/Stress scale = " + std::string(mpa ? "0.001" : "1"),
        "Abaqus umat/Number of state variables = 0",
        "Abaqus umat/Void ratio state variable = 0"};
    if (variant != "DDSDDE")
    {
      lines.push_back("Abaqus umat/Micropolar shear modulus from = given");
      lines.push_back("Abaqus umat/Micropolar shear modulus = 10000");
    }
    const auto law = umat(lines);
    std::mt19937 rng(3);
    for (int trial = 0; trial < 20; ++trial)
    {
      State s = cosserat::testing::random_state(rng, l);
      law->initialize_state(s);
      const StrainIncrement d = cosserat::testing::random_increment(rng, 1e-3, l, true);
      State a, b;
      Tangent Ka, Kb;
      ASSERT_TRUE(law->integrate(s, d, a, &Ka).ok());
      ASSERT_TRUE(native.integrate(s, d, b, &Kb).ok());
      EXPECT_LT(relative_difference(a, b), 1e-13) << variant;
      EXPECT_NEAR(a.void_ratio, b.void_ratio, 1e-15);
      for (unsigned int i = 0; i < n_generalized; ++i)
        for (unsigned int j = 0; j < n_generalized; ++j)
          EXPECT_NEAR(Ka(i, j), Kb(i, j), 1e-9 * mu) << variant << " " << i << j;
    }
  }
}

// PNEWDT < 1 is a failure with that step factor; a NaN from the UMAT is a
// failure with 0.25; either way the state comes back as it was, with a
// finite tangent.
TEST(UmatHost, PnewdtBelowOneAndNonFiniteOutputAreRefusals)
{
  struct Refusal
  {
    std::string name, props, message;
    double factor;
  };
  for (const Refusal& c : {Refusal{"CUT", ", 5e-4", "PNEWDT", 0.5},
                           Refusal{"NAN", ", 0, 0", "non-finite", 0.25}})
  {
    const auto law =
        umat({"Abaqus umat/Material name = " + c.name, elastic_props() + c.props});
    const State s = isotropic_state(*law);
    StrainIncrement d;
    d.strain[c11] = -1e-3;
    State end;
    Tangent K;
    const auto r = law->integrate(s, d, end, &K);
    EXPECT_EQ(r.status, Status::failure) << c.name;
    EXPECT_DOUBLE_EQ(r.step_factor, c.factor) << c.name;
    EXPECT_NE(std::string(r.message).find(c.message), std::string::npos) << r.message;
    EXPECT_EQ(end.stress, s.stress);
    EXPECT_EQ(end.internal, s.internal);
    EXPECT_TRUE(is_finite(end));
    EXPECT_TRUE(is_finite(K));
  }
  // below its threshold the cutting UMAT accepts
  const auto law = umat({"Abaqus umat/Material name = CUT", elastic_props() + ", 5e-4"});
  StrainIncrement d;
  d.strain[c11] = -4e-4;
  State end;
  EXPECT_TRUE(law->integrate(isotropic_state(*law), d, end, nullptr).ok());
}

// Radial return is exact for J2 with linear hardening on a radial path, so
// the driver's triaxial compression and simple shear follow the closed form
// to round-off: dsigma1/deps1 = E then E H/(E + H) after |sigma1 - sigma3|
// reaches sigma_y0; dtau/dgamma = G then G H/(3 G + H) after tau reaches
// sigma_y0/sqrt(3). NSTATV = 13: the state variables beyond the UMAT's five
// keep their initial values.
TEST(UmatHost, VonMisesUmatFollowsTheClosedFormInTheDriver)
{
  const double E = 20000, nu = 0.3, sy = 60, H = 2000, G = E / (2 * (1 + nu));
  std::vector<std::string> extra;
  for (int i = 6; i <= 13; ++i)
    extra.push_back(std::to_string(i));
  const auto law = umat({"Abaqus umat/Material name = VONMISES",
                         "Abaqus umat/Properties = 20000, 0.3, 60, 2000",
                         "Abaqus umat/Number of state variables = 13",
                         "Abaqus umat/Void ratio state variable = 0",
                         "Abaqus umat/Initial state variables = 0, 0, 0, 0, 0, 6, 7, 8, "
                         "9, 10, 11, 12, 13"});
  {
    const auto p = point::standard_programme(point::TestType::triaxial_compression, -100,
                                             0.6, {-0.01}, 2.5e-4);
    const auto rows = point::run_strain_path(*law, p);
    ASSERT_EQ(rows.size(), 41u);
    const double eps_y = sy / E, Et = E * H / (E + H);
    for (const auto& row : rows)
    {
      const double e = -row.strain[0];
      const double q = e <= eps_y ? E * e : sy + Et * (e - eps_y);
      EXPECT_NEAR(row.state.stress[c11], -100 - q, 1e-9 * (100 + q)) << e;
      EXPECT_NEAR(row.state.stress[c22], -100, 1e-8);
      EXPECT_NEAR(row.state.stress[c33], -100, 1e-8);
      for (unsigned int i = 5; i < 13; ++i)
        EXPECT_EQ(row.state.internal[i], i + 1.0);
    }
    // STATEV(1): eps_p = (q - sigma_y0)/H
    EXPECT_NEAR(rows.back().state.internal[0], Et * (0.01 - eps_y) / H, 1e-12);
  }
  {
    const auto p = point::standard_programme(point::TestType::simple_shear, -100, 0.6,
                                             {0.01}, 2.5e-4);
    const auto rows = point::run_strain_path(*law, p);
    const double tau_y = sy / std::sqrt(3.0), gamma_y = tau_y / G;
    const double Gt = G * H / (3 * G + H);
    for (const auto& row : rows)
    {
      const double g = row.strain[3];
      const double tau = g <= gamma_y ? G * g : tau_y + Gt * (g - gamma_y);
      EXPECT_NEAR(0.5 * (row.state.stress[c12] + row.state.stress[c21]), tau,
                  1e-9 * tau_y)
          << g;
      EXPECT_NEAR(row.state.stress[c22], -100, 1e-8);
    }
  }
}

TEST(UmatHost, PnewdtMakesTheDriverCutTheIncrement)
{
  // increments of 1e-3, a UMAT that accepts at most 6e-4: each one is done
  // in two halves, which the UMAT counts in STATEV(1)
  const auto law = umat({"Abaqus umat/Material name = CUT", elastic_props() + ", 6e-4",
                         "Abaqus umat/Void ratio state variable = 0"});
  const auto p = point::standard_programme(point::TestType::triaxial_compression, -100,
                                           0.6, {-0.01}, 1e-3);
  const auto rows = point::run_strain_path(*law, p);
  ASSERT_EQ(rows.size(), 11u);
  EXPECT_DOUBLE_EQ(rows.back().state.internal[0], 20.0);
  EXPECT_NEAR(rows.back().state.stress[c11], -100 - young * 0.01, 1e-8 * young * 0.01);
}

TEST(UmatHost, NonFiniteOutputStopsTheDriverNamingElementAndPoint)
{
  const auto law = umat({"Abaqus umat/Material name = NAN", elastic_props() + ", 1, 1"});
  const auto p = point::standard_programme(point::TestType::triaxial_compression, -100,
                                           0.6, {-0.01}, 1e-3);
  try
  {
    point::run_strain_path(*law, p);
    FAIL() << "no error";
  }
  catch (const point::StrainPathError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("element 1, point 1: the UMAT returned a non-finite"),
              std::string::npos)
        << what;
  }
}

// The project's laws through their own exported umat_ and the host give
// the native laws' response in the driver, to round-off: law (a), law (b)
// with the void ratio in STATEV(1), Wu's law (d); triaxial compression and
// simple shear.
TEST(UmatHost, ExportedUmatReproducesTheNativeLaws)
{
  struct Case
  {
    std::string native, props;
    std::vector<std::string> native_lines;
  };
  const std::vector<Case> cases = {
      {"micropolar hypoplastic", "1, 1, 200, 35, 10, 0.2", {}},
      {"micropolar hypoplastic void ratio",
       "2, 1, 200, 35, 10, 0.2, 0.6, 0.8, 0.5, 0.5",
       {"Micropolar hypoplastic void ratio/Critical void ratio = 0.8",
        "Micropolar hypoplastic void ratio/Minimum void ratio = 0.5",
        "Micropolar hypoplastic void ratio/a = 0.5"}},
      {"micropolar wu", "3, 1, 200, 35, 10, 0.2", {}}};
  for (const auto& c : cases)
  {
    auto lines = c.native_lines;
    lines.push_back("Initial void ratio = 0.65");
    const auto native = section(c.native, lines).law;
    const auto host =
        section("abaqus umat",
                {"Initial void ratio = 0.65", "Abaqus umat/Properties = " + c.props,
                 "Abaqus umat/Number of state variables = 5"})
            .law;
    for (const auto type :
         {point::TestType::triaxial_compression, point::TestType::simple_shear})
    {
      // (Wu's law stops following simple shear at gamma = 0.014 here)
      const bool shear = type == point::TestType::simple_shear;
      const auto p = point::standard_programme(type, -100, 0.65, {shear ? 0.012 : -0.05},
                                               shear ? 5e-4 : 1e-3);
      const auto a = point::run_strain_path(*native, p);
      const auto b = point::run_strain_path(*host, p);
      ASSERT_EQ(a.size(), b.size());
      double worst = 0;
      for (std::size_t k = 0; k < a.size(); ++k)
      {
        worst = std::max(worst, relative_difference(b[k].state, a[k].state));
        EXPECT_NEAR(b[k].state.void_ratio, a[k].state.void_ratio, 1e-14);
        EXPECT_NEAR(b[k].state.internal[0], a[k].state.void_ratio, 1e-14); // STATEV(1)
        for (unsigned int i = 0; i < point::n_controls; ++i)
          EXPECT_NEAR(b[k].strain[i], a[k].strain[i], 1e-13);
      }
      EXPECT_LT(worst, 1e-12) << c.native;
      // and the stress did change: the test is not trivially met
      EXPECT_GT(std::abs(a.back().state.stress[shear ? c12 : c11]), 50.0) << c.native;
    }
  }
}

TEST(UmatHost, BadEntriesAreRefusedNamingThem)
{
  const auto missing =
      section_error("abaqus umat", {"Abaqus umat/Library = /no/such.so"});
  EXPECT_NE(missing.find("Material/Abaqus umat/Library"), std::string::npos) << missing;
  EXPECT_NE(missing.find("/no/such.so"), std::string::npos) << missing;
  const auto symbol = section_error("abaqus umat", {"Abaqus umat/Library = " + test_umats,
                                                    "Abaqus umat/Symbol = UMAT"});
  EXPECT_NE(symbol.find("no symbol 'UMAT'"), std::string::npos) << symbol;
  EXPECT_NE(symbol.find("nm -D"), std::string::npos) << symbol;
  const auto count =
      section_error("abaqus umat", {"Abaqus umat/Number of state variables = 3",
                                    "Abaqus umat/Initial state variables = 1, 2"});
  EXPECT_NE(count.find("Material/Abaqus umat/Initial state variables"), std::string::npos)
      << count;
  const auto names =
      section_error("abaqus umat", {"Abaqus umat/Number of state variables = 2",
                                    "Abaqus umat/State variable names = a, a"});
  EXPECT_NE(names.find("unique"), std::string::npos) << names;
  const auto scale = section_error("abaqus umat", {"Abaqus umat/Stress scale = 0"});
  EXPECT_NE(scale.find("Material/Abaqus umat/Stress scale"), std::string::npos) << scale;
  const auto slot =
      section_error("abaqus umat", {"Abaqus umat/Void ratio state variable = 4"});
  EXPECT_NE(slot.find("Void ratio state variable"), std::string::npos) << slot;
  const auto g =
      section_error("abaqus umat", {"Abaqus umat/Micropolar shear modulus from = given"});
  EXPECT_NE(g.find("Micropolar shear modulus"), std::string::npos) << g;
}

namespace
{
abaqus::UmatFunction* exported_umat()
{
  void* h = dlopen(exported.c_str(), RTLD_NOW | RTLD_LOCAL);
  EXPECT_NE(h, nullptr) << dlerror();
  return h ? reinterpret_cast<abaqus::UmatFunction*>(dlsym(h, "umat_")) : nullptr;
}

/// One call of the exported umat_ as Abaqus makes it.
struct UmatCall
{
  std::vector<double> props = {1, 1, 200, 35, 10, 0.2};
  int ntens = 4, ndi = 3, nstatv = 5;
  std::array<double, 6> stress{{-100, -130, -90, 12, 0, 0}}, dstran{};
  std::array<double, 36> ddsdde{};
  std::vector<double> statev = std::vector<double>(5, 0.0);
  double pnewdt = 1e30;

  void run(abaqus::UmatFunction* f)
  {
    double sse = 0, spd = 0, scd = 0, rpl = 0, drpldt = 0, dtime = 1, temp = 0,
           celent = 1;
    double ddsddt[6], drplde[6], stran[6] = {}, time[2] = {}, predef = 0, coords[3] = {};
    double drot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, F[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const int nshr = ntens - ndi, nprops = props.size(), one = 1;
    const int jstep[4] = {1, 1, 0, 0};
    char cmname[80];
    std::fill(cmname, cmname + 80, ' ');
    double dummy = 0;
    f(stress.data(), statev.empty() ? &dummy : statev.data(), ddsdde.data(), &sse, &spd,
      &scd, &rpl, ddsddt, drplde, &drpldt, stran, dstran.data(), time, &dtime, &temp,
      &temp, &predef, &predef, cmname, &ndi, &nshr, &ntens, &nstatv, props.data(),
      &nprops, coords, drot, &pnewdt, &celent, F, F, &one, &one, &one, &one, jstep, &one,
      80);
  }
};
} // namespace

// DDSDDE is the derivative of the returned STRESS with respect to DSTRAN
// (engineering shear), column-major: against central differences.
TEST(ExportedUmat, DdsddeIsTheExactDerivativeOfTheDiscreteUpdate)
{
  auto* f = exported_umat();
  ASSERT_NE(f, nullptr);
  for (const std::vector<double>& props :
       {std::vector<double>{1, 1, 200, 35, 10, 0.2},
        std::vector<double>{2, 1, 200, 35, 10, 0.2, 0.6, 0.8, 0.5, 0.5},
        std::vector<double>{3, 1, 200, 35, 10, 0.2}})
  {
    UmatCall base;
    base.props = props;
    base.statev[0] = 0.62;
    base.dstran = {{-2e-4, 1e-4, 0, 3e-4, 0, 0}};
    UmatCall c = base;
    c.run(f);
    ASSERT_GT(c.pnewdt, 0.99);
    double worst = 0, largest = 0;
    for (int j = 0; j < 4; ++j)
    {
      const double h = 1e-8;
      UmatCall p = base, m = base;
      p.dstran[j] += h;
      m.dstran[j] -= h;
      p.run(f);
      m.run(f);
      for (int i = 0; i < 4; ++i)
      {
        const double fd = (p.stress[i] - m.stress[i]) / (2 * h);
        worst = std::max(worst, std::abs(c.ddsdde[i + 4 * j] - fd));
        largest = std::max(largest, std::abs(fd));
      }
    }
    EXPECT_LT(worst, 1e-6 * largest) << props[0];
    // non-symmetric: a transposed DDSDDE would be a different matrix
    EXPECT_GT(std::abs(c.ddsdde[0 + 4 * 1] - c.ddsdde[1 + 4 * 0]), 1e-3 * largest);
    EXPECT_GE(c.statev[1], 1.0); // substeps
    EXPECT_EQ(c.statev[2], 0.0); // success
  }
}

TEST(ExportedUmat, RefusesWhatItCannotDoWithPnewdtAndTheStressAsItCame)
{
  auto* f = exported_umat();
  ASSERT_NE(f, nullptr);
  UmatCall tension;
  tension.stress = {{10, 10, 10, 0, 0, 0}};
  tension.dstran[0] = -1e-4;
  tension.run(f);
  EXPECT_LE(tension.pnewdt, 0.25);
  EXPECT_EQ(tension.stress[0], 10.0);
  EXPECT_EQ(tension.statev[2], 2.0);
  UmatCall shear13;
  shear13.ntens = 6;
  shear13.dstran[4] = 1e-4;
  shear13.run(f);
  EXPECT_LE(shear13.pnewdt, 0.25);
  UmatCall plane_stress;
  plane_stress.ndi = 2;
  plane_stress.ntens = 3;
  plane_stress.run(f);
  EXPECT_LE(plane_stress.pnewdt, 0.25);
  UmatCall no_statev;
  no_statev.props = {2, 1, 200, 35, 10, 0.2, 0.6, 0.8, 0.5, 0.5};
  no_statev.nstatv = 0;
  no_statev.statev.clear();
  no_statev.dstran[0] = -1e-4;
  no_statev.run(f);
  EXPECT_LE(no_statev.pnewdt, 0.25);
  UmatCall fine;
  fine.nstatv = 0;
  fine.statev.clear();
  fine.dstran[0] = -1e-4;
  fine.run(f);
  EXPECT_GT(fine.pnewdt, 0.99);
  EXPECT_LT(fine.stress[0], -100.0);
}
