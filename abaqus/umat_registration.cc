// Registration of the Abaqus UMAT host (umat_law.h): its entries in the
// subsection "Abaqus umat" of a material section. The default library is
// the project's own libcosserat_abaqus.so, whose umat_ is the hypoplastic
// law without couple stresses (docs/abaqus.md).
#include "abaqus/entry_lists.h"
#include "abaqus/umat_law.h"
#include "common/input_error.h"
#include "material/law_registry.h"

#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <cmath>
#include <set>
#include <stdexcept>

#ifndef COSSERAT_ABAQUS_LIBRARY
#define COSSERAT_ABAQUS_LIBRARY ""
#endif

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace cosserat::abaqus
{
namespace
{
void declare_umat(ParameterHandler& prm)
{
  prm.declare_entry(
      "Library", "", Patterns::Anything(),
      "Shared library holding the UMAT (e.g. built with gfortran -shared -fPIC); "
      "absolute or relative to the parameter file's folder. Empty: the project's own "
      "libcosserat_abaqus.so (the hypoplastic laws without couple stresses, "
      "docs/abaqus.md).");
  prm.declare_entry("Symbol", "umat_", Patterns::Anything(),
                    "Symbol of the subroutine in the library: SUBROUTINE UMAT compiled "
                    "by gfortran is 'umat_'.");
  prm.declare_entry("Material name", "COSSERAT", Patterns::Anything(),
                    "CMNAME passed to the UMAT (CHARACTER*80, blank padded), at most "
                    "80 characters.");
  prm.declare_entry("Components", "4", Patterns::Selection("4|6"),
                    "NTENS: 4 = plane strain as Abaqus passes it (NDI = 3, NSHR = 1: "
                    "11, 22, 33, 12); 6 = as MOOSE passes it (11, 22, 33, 12, 13, 23, "
                    "with zero 13 and 23 strains). Shears are engineering strains.");
  prm.declare_entry("Properties", "1, 1, 200, 35, 10, 0.2",
                    Patterns::List(Patterns::Double(), 0, 100000),
                    "PROPS(1..NPROPS), comma-separated, in the UMAT's units. The "
                    "default drives the project's own umat_ (law (a) calibrated from "
                    "E_i/|sigma_c| = 200, phi = 35, psi = 10 deg, nu_i = 0.2).");
  prm.declare_entry("Number of state variables", "1", Patterns::Integer(0, 100000),
                    "NSTATV [-], >= 0 (the project's own umat_ writes up to 5: "
                    "docs/abaqus.md).");
  prm.declare_entry("Initial state variables", "",
                    Patterns::List(Patterns::Double(), 0, 100000),
                    "Initial STATEV(1..NSTATV), comma-separated; empty: all zero; "
                    "otherwise exactly NSTATV values.");
  prm.declare_entry(
      "State variable names", "", Patterns::List(Patterns::Anything(), 0, 100000),
      "Names of STATEV(1..NSTATV) in the VTU output, the point CSV and checkpoints, "
      "comma-separated, snake_case, unique; empty: statev_1, statev_2, ...");
  prm.declare_entry("Void ratio state variable", "1", Patterns::Integer(0, 100000),
                    "1-based STATEV slot of the UMAT's void ratio: initialised from the "
                    "host's initial void ratio (or void-ratio field) and reported as "
                    "the void ratio; 0: none, the host follows eq. 4.32 [-].");
  prm.declare_entry("Stress scale", "1", Patterns::Double(),
                    "UMAT stress unit per kPa, > 0: 1 for a UMAT in kPa, 0.001 for MPa, "
                    "1000 for Pa. Stresses, DDSDDE and energies are converted; PROPS "
                    "are passed as given.");
  prm.declare_entry("Micropolar shear modulus from", "DDSDDE",
                    Patterns::Selection("DDSDDE|given"),
                    "Shear modulus G of the micropolar terms (skew stress and couple "
                    "stresses, docs/theory.md): DDSDDE(4,4) of the previous increment, "
                    "or the value below.");
  prm.declare_entry("Micropolar shear modulus", "0", Patterns::Double(),
                    "G [kPa], > 0, used when 'Micropolar shear modulus from' is given.");
  prm.declare_entry("Cosserat shear modulus ratio", "0.5", Patterns::Double(),
                    "mu_c / G of the skew stress T12 - T21 = 2 mu_c (E12 - E21) and of "
                    "the couple stresses m = l^2 (G + mu_c) k [-], >= 0.");
}

std::unique_ptr<material::MaterialLaw>
create_umat(ParameterHandler& prm, const material::CommonLawParameters& common)
{
  const std::string where = common.section + "/Abaqus umat";
  UmatSettings s;
  s.internal_length = common.internal_length;
  s.library =
      library_path(prm.get("Library"), COSSERAT_ABAQUS_LIBRARY, common.input_directory);
  s.symbol = prm.get("Symbol");
  if (s.symbol.empty())
    throw_bad_entry(where + "/Symbol", "''", "a symbol name, e.g. umat_");
  s.material_name = prm.get("Material name");
  if (s.material_name.size() > cmname_length)
    throw_bad_entry(where + "/Material name", s.material_name, "at most 80 characters");
  s.ntens = prm.get_integer("Components");
  s.props = number_list(prm.get("Properties"), where + "/Properties");
  const auto n = static_cast<std::size_t>(prm.get_integer("Number of state variables"));
  s.initial_statev =
      number_list(prm.get("Initial state variables"), where + "/Initial state variables");
  if (s.initial_statev.empty())
    s.initial_statev.assign(n, 0.0);
  if (s.initial_statev.size() != n)
    throw_bad_entry(
        where + "/Initial state variables", prm.get("Initial state variables"),
        "empty or exactly 'Number of state variables' = " + std::to_string(n) +
            " values, not " + std::to_string(s.initial_statev.size()));
  s.statev_names = dealii::Utilities::split_string_list(prm.get("State variable names"));
  if (s.statev_names.empty())
    for (std::size_t i = 0; i < n; ++i)
      s.statev_names.push_back("statev_" + std::to_string(i + 1));
  if (s.statev_names.size() != n)
    throw_bad_entry(where + "/State variable names", prm.get("State variable names"),
                    "empty or exactly " + std::to_string(n) + " names");
  std::set<std::string> seen;
  for (const auto& name : s.statev_names)
  {
    if (name.empty() || name.find_first_of(" \t") != std::string::npos ||
        name.rfind("umat_", 0) == 0)
      throw_bad_entry(where + "/State variable names", name,
                      "names without blanks, not starting with 'umat_' (the host's own)");
    if (!seen.insert(name).second)
      throw_bad_entry(where + "/State variable names", name, "unique names");
  }
  s.void_ratio_statev = prm.get_integer("Void ratio state variable");
  if (s.void_ratio_statev > static_cast<int>(n))
    throw_bad_entry(where + "/Void ratio state variable",
                    prm.get("Void ratio state variable"),
                    "0 or a slot of STATEV, at most " + std::to_string(n));
  s.stress_scale = prm.get_double("Stress scale");
  require_positive(where + "/Stress scale", s.stress_scale);
  s.shear_modulus_source = prm.get("Micropolar shear modulus from") == "given"
                               ? ShearModulusSource::given
                               : ShearModulusSource::ddsdde;
  s.shear_modulus = prm.get_double("Micropolar shear modulus");
  if (s.shear_modulus_source == ShearModulusSource::given)
    require_positive(where + "/Micropolar shear modulus", s.shear_modulus);
  s.cosserat_ratio = prm.get_double("Cosserat shear modulus ratio");
  require_finite(where + "/Cosserat shear modulus ratio", s.cosserat_ratio);
  if (s.cosserat_ratio < 0)
    throw_bad_entry(where + "/Cosserat shear modulus ratio",
                    prm.get("Cosserat shear modulus ratio"), ">= 0");
  try
  {
    return std::make_unique<UmatLaw>(s);
  }
  catch (const std::exception& e)
  {
    throw InputError("in entry '" + where + "/Library': " + e.what());
  }
}
} // namespace
} // namespace cosserat::abaqus

COSSERAT_REGISTER_LAW(abaqus_umat,
                      {"abaqus umat",
                       "An Abaqus UMAT from a shared library for the non-polar stress, "
                       "with elastic micropolar terms (docs/abaqus.md).",
                       cosserat::abaqus::declare_umat, cosserat::abaqus::create_umat,
                       nullptr, nullptr})
