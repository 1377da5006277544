// Parameter files: the law registry, material sections and their errors.
#include "common/input_error.h"
#include "common/parameter_file.h"
#include "material/hypoplastic_law.h"
#include "material/law_registry.h"
#include "material/material_parameters.h"
#include "point/strain_path_parameters.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>

using namespace cosserat;

namespace
{
/// Parse a material section from text; returns the error text or "".
std::string material_error(const std::string& body)
{
  dealii::ParameterHandler prm;
  prm.enter_subsection("Material");
  material::declare_material_section(prm);
  prm.leave_subsection();
  const std::string file = ::testing::TempDir() + "/material_test.prm";
  std::ofstream(file) << "subsection Material\n" << body << "\nend\n";
  try
  {
    parse_parameter_file(prm, file);
    prm.enter_subsection("Material");
    material::parse_material_section(prm, "Material");
    prm.leave_subsection();
  }
  catch (const InputError& e)
  {
    return e.what();
  }
  return "";
}
} // namespace

TEST(Registry, HoldsTheShippedLawsInNameOrder)
{
  EXPECT_NE(material::find_law("micropolar hypoplastic"), nullptr);
  EXPECT_NE(material::find_law("micropolar hypoplastic void ratio"), nullptr);
  EXPECT_NE(material::find_law("micropolar elastic"), nullptr);
  EXPECT_NE(material::find_law("abaqus umat"), nullptr);
  EXPECT_EQ(material::find_law("hypoplastic"), nullptr);
  // the Selection lists every registered law, sorted, whatever the link
  // order of the files that register them
  std::string expected;
  std::string previous;
  for (const auto& e : material::registered_laws())
  {
    EXPECT_LT(previous, e.name);
    previous = e.name;
    expected += (expected.empty() ? "" : "|") + e.name;
  }
  EXPECT_EQ(material::law_selection(), expected);
  EXPECT_EQ(material::law_selection().rfind(
                "abaqus umat|micropolar elastic|micropolar hypoplastic|", 0),
            0u);
}

TEST(MaterialSection, CalibratesFromTriaxialQuantitiesOrTakesConstants)
{
  for (const std::string given : {"triaxial", "constants"})
  {
    dealii::ParameterHandler prm;
    material::declare_material_section(prm);
    prm.set("Internal length", "0.5");
    prm.enter_subsection("Micropolar hypoplastic");
    if (given == "constants")
    {
      prm.set("Constants given as", "C1 to C4");
      prm.set("C1", "-55.5555555556");
      prm.set("C2", "-142.5528122");
      prm.set("C3", "-523.6729712");
      prm.set("C4", "-151.0087999");
    }
    prm.leave_subsection();
    const auto m = material::parse_material_section(prm, "Material");
    const auto* law =
        dynamic_cast<const material::MicropolarHypoplasticLaw*>(m.law.get());
    ASSERT_NE(law, nullptr);
    EXPECT_NEAR(law->constants().C3, -523.6729712, 1e-6);
    EXPECT_EQ(law->internal_length(), 0.5);
  }
}

TEST(MaterialSection, RefusesBadValuesNamingTheEntry)
{
  EXPECT_NE(material_error("set Internal length = 0").find("Material/Internal length"),
            std::string::npos);
  EXPECT_NE(material_error("set Internal length = -1").find("> 0"), std::string::npos);
  EXPECT_NE(material_error("set Internal length = nan").find("Internal length"),
            std::string::npos);
  EXPECT_NE(material_error("set Internal length = inf").find("Internal length"),
            std::string::npos);
  const auto typo = material_error("set Law = micropolar hypoplastik");
  EXPECT_NE(typo.find("micropolar hypoplastik"), std::string::npos) << typo;
  EXPECT_NE(typo.find("material_test.prm"), std::string::npos) << typo;
  EXPECT_NE(
      material_error("subsection Micropolar hypoplastic\nset Friction angle = 95\nend")
          .find("friction angle"),
      std::string::npos);
  EXPECT_NE(
      material_error("subsection Micropolar hypoplastic\nset Constants given as = C1 to "
                     "C4\nset C1 = 5\nend")
          .find("Material/Micropolar hypoplastic/C1"),
      std::string::npos);
  EXPECT_NE(
      material_error("set Law = micropolar elastic\nsubsection Micropolar elastic\nset "
                     "Shear modulus = 0\nend")
          .find("Shear modulus"),
      std::string::npos);
  EXPECT_NE(material_error("set Unknown entry = 3").find("Unknown entry"),
            std::string::npos);
  EXPECT_EQ(material_error("set Internal length = 0.3"), "");
}

TEST(MixedStages, ReadsTheStagesAndRefusesBadOnesNamingThem)
{
  const auto stages =
      point::parse_mixed_stages("eps11=-0.05 sig22=-100 n=50; eps11=-0.01 n=10");
  ASSERT_EQ(stages.size(), 2u);
  EXPECT_EQ(stages[0].n_increments, 50u);
  EXPECT_TRUE(stages[0].stress_controlled[1]);
  EXPECT_FALSE(stages[0].stress_controlled[0]);
  EXPECT_DOUBLE_EQ(stages[0].target[0], -0.05);
  EXPECT_TRUE(std::isnan(stages[1].target[2])); // held
  auto error = [](const std::string& t)
  {
    try
    {
      point::parse_mixed_stages(t);
    }
    catch (const InputError& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("eps12=0.1").find("unknown component 'eps12'"), std::string::npos);
  EXPECT_NE(error("eps11=abc").find("not a number"), std::string::npos);
  EXPECT_NE(error("eps11=-0.1 sig11=-100").find("given twice"), std::string::npos);
  EXPECT_NE(error("n=0").find("whole number"), std::string::npos);
}

TEST(Overrides, SetEntriesAndRefuseUnknownOnes)
{
  dealii::ParameterHandler prm;
  point::StrainPathParameters::declare_parameters(prm);
  apply_overrides(prm,
                  {"Material/Internal length=0.25", "Strain path/Targets=-0.1, -0.05"});
  prm.enter_subsection("Material");
  EXPECT_EQ(prm.get_double("Internal length"), 0.25);
  prm.leave_subsection();
  EXPECT_THROW(apply_overrides(prm, {"Material/Internal lenght=0.25"}), InputError);
  EXPECT_THROW(apply_overrides(prm, {"Material/Internal length=abc"}), InputError);
  EXPECT_THROW(apply_overrides(prm, {"Material"}), InputError);
  EXPECT_THROW(apply_overrides(prm, {"Nowhere/Internal length=1"}), InputError);
}

namespace
{
/// The message of the InputError @p f throws, or "".
std::string input_error(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const InputError& e)
  {
    return e.what();
  }
  return "";
}
} // namespace

TEST(RenamedParameters, TheOldNamesAreRefusedWithAMessageNamingTheNewOnes)
{
  dealii::ParameterHandler prm;
  point::StrainPathParameters::declare_parameters(prm);
  const std::string file = ::testing::TempDir() + "/renamed.prm";
  auto parse = [&](const std::string& text)
  {
    std::ofstream(file) << text;
    return input_error([&] { parse_parameter_file(prm, file); });
  };
  std::string m = parse("subsection Element test\n  set Targets = -0.1\nend\n");
  EXPECT_NE(m.find("line 1: 'Element test' was renamed: write 'Strain path'"),
            std::string::npos)
      << m;
  m = parse(
      "subsection Strain path\n  set Targets = -0.1\n  set Confining stress = -100\n"
      "end\n");
  EXPECT_NE(m.find("line 3: 'Strain path/Confining stress' was renamed: write "
                   "'Strain path/Confining pressure'"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("positive"), std::string::npos) << m;
  // the DEM's entry of the same meaning
  m = parse("subsection Loading\n  set Confining stress = 6000\nend\n");
  EXPECT_NE(m.find("write 'Loading/Confining pressure'"), std::string::npos) << m;
  m = input_error([&] { apply_overrides(prm, {"Element test/Confining stress=-100"}); });
  EXPECT_NE(m.find("write 'Strain path/Confining pressure'"), std::string::npos) << m;
  EXPECT_EQ(parse("subsection Strain path\n  set Confining pressure = 100\nend\n"), "");
}

TEST(EntryOrigins, AValueIsNamedWithItsLineInTheFileItsSetOrTheDefault)
{
  dealii::ParameterHandler prm;
  point::StrainPathParameters::declare_parameters(prm);
  const std::string file = ::testing::TempDir() + "/origins.prm";
  std::ofstream(file)
      << "# a comment\nsubsection Strain path\n  set Targets = 0.2\nend\n";
  const std::vector<std::string> overrides = {"Strain path/Maximum increment=0.1"};
  const std::string m = name_entry_origins(
      "entry 'Strain path/Targets' = 0.2 is not allowed with 'Strain path/Maximum "
      "increment' = 0.1 and 'Strain path/Test type'",
      prm, file, overrides);
  EXPECT_NE(m.find("'Strain path/Targets' = 0.2 (" + file + ", line 3)"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("'Strain path/Maximum increment' = 0.1 (--set \"Strain path/Maximum "
                   "increment=0.1\")"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("'Strain path/Test type' (default)"), std::string::npos) << m;
  EXPECT_EQ(name_entry_origins("nothing named", prm, file, {}),
            "in parameter file '" + file + "': nothing named");
}
