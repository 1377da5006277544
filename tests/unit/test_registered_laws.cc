// Every registered law, built from its default parameters through the
// registry, through the same checks: the consistent tangent against central
// differences of the discrete update, a zero increment, objectivity under an
// in-plane rotation, and the declared internal variables. A new law is
// covered by registering it; nothing here names a law.
#include "material/law_registry.h"
#include "material/material_parameters.h"
#include "tests/testing/random_states.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

using namespace cosserat;
using namespace cosserat::material;

namespace
{
std::shared_ptr<const MaterialLaw> make_law(const LawEntry& entry)
{
  dealii::ParameterHandler prm;
  const std::string sub = law_subsection(entry.name);
  prm.enter_subsection(sub);
  entry.declare_parameters(prm);
  prm.leave_subsection();
  CommonLawParameters common;
  common.internal_length = 1.0;
  common.section = "Material";
  prm.enter_subsection(sub);
  auto law = entry.create(prm, common);
  prm.leave_subsection();
  return law;
}

std::vector<std::string> law_names()
{
  std::vector<std::string> names;
  for (const auto& e : registered_laws())
    names.push_back(e.name);
  return names;
}

/// A state inside the law's void-ratio range.
State admissible_state(const MaterialLaw& law, std::mt19937& rng)
{
  State s = cosserat::testing::random_state(rng, law.internal_length());
  const auto [e_min, e_c] = law.void_ratio_limits();
  if (std::isfinite(e_c))
    s.void_ratio =
        e_min + (0.3 + 0.4 * std::uniform_real_distribution<>(0, 1)(rng)) * (e_c - e_min);
  law.initialize_state(s);
  return s;
}

/// In-plane rotation by angle a of the generalized quantities: T and E as
/// second-order tensors (T33 unchanged), M3i and k_i as vectors.
std::array<double, n_generalized> rotate(const std::array<double, n_generalized>& y,
                                         double a)
{
  const double c = std::cos(a), s = std::sin(a);
  const double Q[2][2] = {{c, -s}, {s, c}};
  const double T[2][2] = {{y[c11], y[c12]}, {y[c21], y[c22]}};
  double R[2][2] = {};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l)
          R[i][j] += Q[i][k] * T[k][l] * Q[j][l];
  std::array<double, n_generalized> r = y;
  r[c11] = R[0][0];
  r[c12] = R[0][1];
  r[c21] = R[1][0];
  r[c22] = R[1][1];
  r[c31] = c * y[c31] - s * y[c32];
  r[c32] = s * y[c31] + c * y[c32];
  return r;
}

StrainIncrement rotate(const StrainIncrement& d, double a)
{
  std::array<double, n_generalized> y;
  for (unsigned int i = 0; i < n_generalized; ++i)
    y[i] = d[i];
  y = rotate(y, a);
  StrainIncrement r;
  for (unsigned int i = 0; i < n_generalized; ++i)
    r[i] = y[i];
  return r;
}

std::vector<InternalVariable> vars_of(const MaterialLaw& law)
{
  return law.internal_variables();
}

double norm(const std::array<double, n_generalized>& y, double l)
{
  double s = 0;
  for (unsigned int i = 0; i < n_generalized; ++i)
    s += (i < n_stress ? 1.0 : 1.0 / (l * l)) * y[i] * y[i];
  return std::sqrt(s);
}

/// A law with an internal variable, registered only in this test: linear
/// elasticity (lambda = 0, mu = mu_c = 1000 kPa) that accumulates
/// l*|dk| in "accumulated_curvature". It shows that a law with its own
/// state needs nothing outside its files, and puts the hosts' handling of
/// State::internal under the same checks.
class CurvatureCountingLaw : public MaterialLaw
{
public:
  IntegrationResult integrate(const State& start, const StrainIncrement& d, State& end,
                              Tangent* tangent) const noexcept override
  {
    end = start;
    if (start.internal.size() != 1)
    {
      IntegrationResult r;
      r.status = Status::failure;
      r.message = "the state does not hold the accumulated curvature";
      r.step_factor = 0.25;
      return r;
    }
    const double mu = 1000;
    for (unsigned int i = 0; i < n_stress; ++i)
      end.stress[i] += 2 * mu * d.strain[i];
    for (unsigned int i = 0; i < n_couple; ++i)
      end.couple_stress[i] += 2 * mu * d.curvature[i];
    end.void_ratio = updated_void_ratio(start.void_ratio, d);
    end.accumulated_deviatoric_strain += equivalent_deviatoric_strain(d);
    end.internal[0] += std::hypot(d.curvature[0], d.curvature[1]);
    if (tangent)
    {
      *tangent = Tangent{};
      for (unsigned int i = 0; i < n_generalized; ++i)
        (*tangent)(i, i) = 2 * mu;
    }
    return {};
  }
  std::string name() const override { return "test curvature counting"; }
  double internal_length() const override { return 1.0; }
  std::vector<InternalVariable> internal_variables() const override
  {
    return {{"accumulated_curvature", "1/mm", "sum of |dk| over the increments", 0.0}};
  }
};

COSSERAT_REGISTER_LAW(
    curvature_counting,
    {"test curvature counting",
     "Test-only law with one internal variable (accumulated curvature).",
     [](dealii::ParameterHandler&) {},
     [](dealii::ParameterHandler&,
        const CommonLawParameters&) -> std::unique_ptr<MaterialLaw>
     { return std::make_unique<CurvatureCountingLaw>(); },
     nullptr, nullptr})

TEST(RegisteredLaws, ALawWithItsOwnStateIsRegisteredFromItsOwnFile)
{
  const LawEntry* e = find_law("test curvature counting");
  ASSERT_NE(e, nullptr);
  const auto law = make_law(*e);
  const auto vars = law->internal_variables();
  ASSERT_EQ(vars.size(), 1u);
  EXPECT_EQ(vars[0].name, "accumulated_curvature");
  State s, end;
  s.stress = {{-100, -100, -100, 0, 0}};
  StrainIncrement d;
  d.curvature = {{3e-3, 4e-3}};
  // a host that does not initialise the state is refused, not overrun
  EXPECT_FALSE(law->integrate(s, d, end, nullptr).ok());
  law->initialize_state(s);
  ASSERT_EQ(s.internal.size(), 1u);
  ASSERT_TRUE(law->integrate(s, d, end, nullptr).ok());
  ASSERT_EQ(end.internal.size(), 1u);
  EXPECT_NEAR(end.internal[0], 5e-3, 1e-15);
  EXPECT_NE(law_selection().find("test curvature counting"), std::string::npos);
}

// Checkpoints store each state with the count of its internal values, so
// laws with none and with many (a UMAT's NSTATV) share one stream.
TEST(RegisteredLaws, StatesWithAnyNumberOfInternalValuesSerializeAndComeBack)
{
  State a, b;
  a.stress = {{-1, -2, -3, 4, 5}};
  a.couple_stress = {{6, 7}};
  a.void_ratio = 0.61;
  a.accumulated_deviatoric_strain = 0.02;
  for (int i = 0; i < 13; ++i)
    a.internal.push_back(0.5 * i);
  b.stress = {{-8, -9, -10, 0, 0}};
  std::vector<double> v;
  serialize(a, v);
  serialize(b, v);
  EXPECT_EQ(v.size(), 2 * (n_generalized + 3) + 13u);
  std::size_t k = 0;
  State x, y;
  ASSERT_TRUE(deserialize(v, k, x));
  ASSERT_TRUE(deserialize(v, k, y));
  EXPECT_EQ(k, v.size());
  EXPECT_EQ(x.generalized(), a.generalized());
  EXPECT_EQ(x.void_ratio, a.void_ratio);
  EXPECT_EQ(x.accumulated_deviatoric_strain, a.accumulated_deviatoric_strain);
  EXPECT_EQ(x.internal, a.internal);
  EXPECT_EQ(y.generalized(), b.generalized());
  EXPECT_TRUE(y.internal.empty());
  // a stream that ends early, or a count that is not a whole number, is refused
  std::vector<double> cut(v.begin(), v.begin() + 15);
  k = 0;
  EXPECT_FALSE(deserialize(cut, k, x));
  EXPECT_EQ(k, 0u);
  v[n_generalized + 2] = 2.5;
  EXPECT_FALSE(deserialize(v, k, x));
}

class RegisteredLaw : public ::testing::TestWithParam<std::string>
{
protected:
  void SetUp() override
  {
    law = make_law(*find_law(GetParam()));
    ASSERT_TRUE(law);
  }
  std::shared_ptr<const MaterialLaw> law;
};
} // namespace

TEST(RegisteredLaws, AtLeastTheShippedLawsWithUniqueNamesAndDescriptions)
{
  const auto names = law_names();
  ASSERT_GE(names.size(), 5u); // the four shipped laws and the test law here
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (const auto& e : registered_laws())
  {
    EXPECT_GT(e.description.size(), 20u) << e.name;
    EXPECT_NE(law_selection().find(e.name), std::string::npos);
  }
}

TEST_P(RegisteredLaw, BuildsFromItsDefaultsUnderItsName)
{
  EXPECT_EQ(law->name(), GetParam());
  EXPECT_GT(law->internal_length(), 0.0);
  const auto vars = law->internal_variables();
  State s;
  law->initialize_state(s);
  ASSERT_EQ(s.internal.size(), vars.size());
  std::set<std::string> names;
  for (const auto& v : vars)
  {
    EXPECT_FALSE(v.name.empty());
    EXPECT_EQ(v.name.find(' '), std::string::npos) << v.name;
    EXPECT_FALSE(v.unit.empty()) << v.name;
    EXPECT_TRUE(names.insert(v.name).second) << v.name;
  }
}

TEST_P(RegisteredLaw, ZeroIncrementLeavesTheStateUnchanged)
{
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial)
  {
    const State s = admissible_state(*law, rng);
    State end;
    const auto r = law->integrate(s, StrainIncrement{}, end, nullptr);
    ASSERT_TRUE(r.ok()) << r.message;
    for (unsigned int i = 0; i < n_generalized; ++i)
      EXPECT_DOUBLE_EQ(end.generalized()[i], s.generalized()[i]) << i;
    EXPECT_DOUBLE_EQ(end.void_ratio, s.void_ratio);
    ASSERT_EQ(end.internal.size(), s.internal.size());
    for (unsigned int i = 0; i < s.internal.size(); ++i)
      EXPECT_DOUBLE_EQ(end.internal[i], s.internal[i]) << vars_of(*law)[i].name;
  }
}

// The tangent is the exact derivative of the discrete update; with the
// substep count frozen the update is smooth, so central differences of it
// must agree to their own truncation error.
TEST_P(RegisteredLaw, TangentMatchesCentralDifferencesOfTheUpdate)
{
  std::mt19937 rng(5);
  const double l = law->internal_length();
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial)
  {
    const State s = admissible_state(*law, rng);
    const StrainIncrement d = cosserat::testing::random_increment(rng, 2e-3, l, true);
    State end;
    Tangent K;
    const auto r = law->integrate_with_substeps(s, d, end, &K, 0);
    ASSERT_TRUE(r.ok()) << r.message;
    const unsigned int n = r.n_substeps;
    const double scale = norm(s.generalized(), l) + 1e-12;
    for (unsigned int j = 0; j < n_generalized; ++j)
    {
      const double h = 1e-7 * (j < n_stress ? 1.0 : 1.0 / l);
      StrainIncrement dp = d, dm = d;
      dp[j] += h;
      dm[j] -= h;
      State ep, em;
      ASSERT_TRUE(law->integrate_with_substeps(s, dp, ep, nullptr, n).ok());
      ASSERT_TRUE(law->integrate_with_substeps(s, dm, em, nullptr, n).ok());
      const auto yp = ep.generalized(), ym = em.generalized();
      for (unsigned int i = 0; i < n_generalized; ++i)
      {
        const double fd = (yp[i] - ym[i]) / (2 * h);
        // each entry relative to the stress scale per unit strain
        const double w = (i < n_stress ? 1.0 : 1.0 / l) * (j < n_stress ? 1.0 : l);
        worst = std::max(worst, w * std::abs(K(i, j) - fd) / scale);
      }
    }
  }
  EXPECT_LT(worst, 1e-5) << GetParam();
}

TEST_P(RegisteredLaw, ResponseIsObjectiveUnderAnInPlaneRotation)
{
  std::mt19937 rng(23);
  const double l = law->internal_length();
  for (int trial = 0; trial < 20; ++trial)
  {
    const State s = admissible_state(*law, rng);
    const StrainIncrement d = cosserat::testing::random_increment(rng, 5e-3, l, true);
    const double a = std::uniform_real_distribution<>(-3.0, 3.0)(rng);
    State sr = s;
    sr.set_generalized(rotate(s.generalized(), a));
    State end, end_r;
    ASSERT_TRUE(law->integrate(s, d, end, nullptr).ok());
    ASSERT_TRUE(law->integrate(sr, rotate(d, a), end_r, nullptr).ok());
    const auto expected = rotate(end.generalized(), a);
    const auto got = end_r.generalized();
    std::array<double, n_generalized> diff;
    for (unsigned int i = 0; i < n_generalized; ++i)
      diff[i] = got[i] - expected[i];
    EXPECT_LT(norm(diff, l), 1e-9 * norm(expected, l)) << "trial " << trial;
    EXPECT_NEAR(end_r.void_ratio, end.void_ratio, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryLaw, RegisteredLaw, ::testing::ValuesIn(law_names()),
                         [](const ::testing::TestParamInfo<std::string>& info)
                         {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c)))
                               c = '_';
                           return n;
                         });
