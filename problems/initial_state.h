#pragma once
/**
 * @file
 * The initial state of a finite-element run, put together in one place
 * (InitialState): the stress from the problem (Problem::initial_state), the
 * void ratio from an initial-state source, and what the source leaves unset
 * from the material sections' own 'Initial void ratio'.
 *
 * The sources form a plugin family (common/registry.h), chosen by
 * "Void ratio field/Type" and registered at the end of their own files, like
 * ASPECT's initial compositions (seed section 6.3, Figs. 6.9-6.12):
 *  - `material` (initial_state_material.cc): nothing; each material section's
 *    constant;
 *  - `constant` (initial_state_constant.cc): one value everywhere;
 *  - `regions` (initial_state_regions.cc): rectangles and inclined layers on
 *    a background value;
 *  - `file` (initial_state_file.cc): a CSV table x,y,e on a complete
 *    rectilinear grid (bilinear, Functions::InterpolatedTensorProductGridData,
 *    the nearest grid value outside), scattered CSV points, VTU points or VTU
 *    cell centres (nearest sample or inverse distance weighting).
 *
 * Every void ratio that is used is checked against the law at its place
 * (common/void_ratio_range.h), the source's values and the materials'
 * constants alike. The void ratio then evolves by eq. 4.32 in every law.
 */

#include "common/registry.h"
#include "material/material_point.h"
#include "problems/problem.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cosserat::problems
{
/// One value of the initial state as read, with the place it came from.
struct InitialValueSample
{
  dealii::Point<2> location;
  double value;
  std::string origin; ///< e.g. "file 'map.csv', line 12"
};

/// What a source sets at one point; what it leaves unset comes from the
/// material sections.
struct InitialValues
{
  std::optional<double> void_ratio;
};

/// An initial-state source: one plugin of the family.
class InitialStateSource
{
public:
  virtual ~InitialStateSource() = default;
  /// The values at @p x in a cell of material @p material_id.
  virtual InitialValues initial_state(const dealii::Point<2>& x,
                                      unsigned int material_id) const = 0;
  /// The values that define the source, each with its origin. Every value
  /// initial_state() returns is a convex combination of them, so checking
  /// them checks the source.
  virtual std::vector<InitialValueSample> defining_values() const = 0;
  /// Whether initial_state() sets the void ratio at every point.
  virtual bool sets_void_ratio_everywhere() const = 0;
};

/// What a plugin's create() is given besides its entries.
struct InitialStateContext
{
  std::string section;        ///< "Void ratio field", for messages
  std::string base_directory; ///< of the parameter file, for relative names
};

/// One registered source.
struct InitialStateEntry
{
  std::string name;
  std::string description;
  /// Declare the plugin's own entries (inside the subsection); may be empty.
  std::function<void(dealii::ParameterHandler&)> declare_parameters;
  /// Parse them (inside the subsection) and build the source; throws
  /// InputError naming the entry, the file and the line.
  std::function<std::unique_ptr<InitialStateSource>(dealii::ParameterHandler&,
                                                    const InitialStateContext&)>
      create;
};
Registry<InitialStateEntry>& initial_state_registry();
bool register_initial_state(InitialStateEntry entry);

/// The subsection "Void ratio field": Type (the registered names), Margin,
/// and every plugin's entries.
void declare_initial_state_parameters(dealii::ParameterHandler& prm);

/// The source and the margin chosen in the subsection.
struct InitialStateChoice
{
  std::shared_ptr<const InitialStateSource> source;
  /// Upper margin: e0 may reach e_c (1 + margin).
  double margin = 0.1;
};
/// Read the subsection; relative file names are taken relative to
/// @p base_directory. Throws InputError.
InitialStateChoice parse_initial_state_parameters(dealii::ParameterHandler& prm,
                                                  const std::string& base_directory);

/// What a material section gives the initial state.
struct MaterialDefaults
{
  std::string section;                                     ///< e.g. "Material normal"
  double void_ratio = 0.6;                                 ///< its 'Initial void ratio'
  std::pair<double, double> void_ratio_limits{0.0, 1e300}; ///< (e_min, e_c) of its law
};

/// The one place where the initial state is put together and checked.
class InitialState
{
public:
  InitialState() = default;
  /// @p materials by material id; @p source may be null (the materials only).
  InitialState(std::vector<MaterialDefaults> materials,
               std::shared_ptr<const InitialStateSource> source, double margin);

  /// The state at @p x in a cell of material @p material_id: the problem's
  /// state there, with the void ratio of the source or else of the material.
  material::State at(const Problem& problem, const dealii::Point<2>& x,
                     unsigned int material_id) const;

  /// Refuse every void ratio that is used and lies outside the range of the
  /// law at its place (the source's defining values, the materials'
  /// constants where the source leaves points unset), naming the value, the
  /// point, its origin and the material section. @p material_id gives the
  /// material at a point (Problem::material_id). Throws InputError.
  void
  check(const std::function<unsigned int(const dealii::Point<2>&)>& material_id) const;

  const std::vector<MaterialDefaults>& materials() const { return materials_; }
  const InitialStateSource* source() const { return source_.get(); }

private:
  std::vector<MaterialDefaults> materials_;
  std::shared_ptr<const InitialStateSource> source_;
  double margin_ = 0.1;
};
} // namespace cosserat::problems

#define COSSERAT_REGISTER_INITIAL_STATE(identifier, ...)                                 \
  namespace                                                                              \
  {                                                                                      \
  const bool registered_initial_state_##identifier =                                     \
      ::cosserat::problems::register_initial_state(__VA_ARGS__);                         \
  }
