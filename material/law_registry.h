#pragma once
/**
 * @file
 * Registry of the material laws (common/registry.h). Each law registers, at
 * the end of its own material/<name>_registration.cc, a name, a description
 * and the declaration of its parameters; the names form the
 * Patterns::Selection of the "Law" entry, so a typo fails when the file is
 * read.
 */

#include "common/registry.h"
#include "material/material_point.h"

#include <deal.II/base/parameter_handler.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cosserat::material
{
/// Parameters every law shares.
struct CommonLawParameters
{
  double internal_length = 1.0; ///< l [mm]
  IntegrationControls controls;
  /// Path of the material section, for messages, e.g. "Material soft".
  std::string section;
  /// Folder of the parameter file, for relative paths in a law's entries
  /// (empty: the working directory).
  std::string input_directory;
};

/// A line a law's registration adds to the programs' start-up report.
struct LawSummary
{
  std::string text;     ///< empty: nothing to report
  bool warning = false; ///< whether the line is a warning
};

/// One registered law.
struct LawEntry
{
  std::string name;
  std::string description;
  /// Declare the law's own entries (called inside the law's subsection).
  std::function<void(dealii::ParameterHandler&)> declare_parameters;
  /// Parse the entries (inside the law's subsection) and build the law;
  /// throws InputError naming the entry on bad values.
  std::function<std::unique_ptr<MaterialLaw>(dealii::ParameterHandler&,
                                             const CommonLawParameters&)>
      create;
  /// Optional: warnings about legal but doubtful input, given the entries
  /// (inside the law's subsection), the law built from them and the path of
  /// the subsection for the messages.
  std::function<std::vector<std::string>(dealii::ParameterHandler&, const MaterialLaw&,
                                         const std::string&)>
      warnings;
  /// Optional: a one-line summary of the law built from the entries (inside
  /// the law's subsection) for the start-up report, e.g. the admissibility
  /// of the hypoplastic constants.
  std::function<LawSummary(dealii::ParameterHandler&, const MaterialLaw&)> summary;
};

/// The registry of the laws (common/registry.h).
Registry<LawEntry>& law_registry();

/// All registered laws, sorted by name.
const std::vector<LawEntry>& registered_laws();

/// Register a law; returns true so it can initialise a static.
bool register_law(LawEntry entry);

/// "name1|name2|..." for Patterns::Selection.
std::string law_selection();

/// Subsection holding the parameters of law @p name ("Micropolar hypoplastic"
/// for "micropolar hypoplastic").
std::string law_subsection(const std::string& name);

/// Find a law by name (nullptr if unknown).
const LawEntry* find_law(const std::string& name);

/// For a law's registration: the entries C1..C4 of its subsection @p where,
/// each finite and C1 < 0 (C1 tr T is the stiffness); throws InputError
/// naming the entry otherwise.
std::array<double, 4> read_constants_c1_to_c4(dealii::ParameterHandler& prm,
                                              const std::string& where);

/// For a law's registration: the four test quantities ("Stiffness ratio",
/// "Friction angle", "Dilatancy angle", "Initial Poisson ratio") of its
/// subsection, as entered (TriaxialQuantities or BiaxialQuantities).
template <class Quantities>
Quantities read_test_quantities(dealii::ParameterHandler& prm)
{
  Quantities q;
  q.stiffness_ratio = prm.get_double("Stiffness ratio");
  q.friction_angle = prm.get_double("Friction angle");
  q.dilatancy_angle = prm.get_double("Dilatancy angle");
  q.poisson_ratio = prm.get_double("Initial Poisson ratio");
  return q;
}

} // namespace cosserat::material

/// Register a law at static-initialisation time.
#define COSSERAT_REGISTER_LAW(identifier, ...)                                           \
  namespace                                                                              \
  {                                                                                      \
  const bool registered_##identifier = ::cosserat::material::register_law(__VA_ARGS__);  \
  }
