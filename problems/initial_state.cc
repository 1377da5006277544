#include "problems/initial_state.h"

#include "common/input_error.h"
#include "common/void_ratio_range.h"

#include <deal.II/base/patterns.h>

#include <algorithm>
#include <sstream>

namespace cosserat::problems
{
namespace
{
const std::string section = "Void ratio field";
} // namespace

Registry<InitialStateEntry>& initial_state_registry()
{
  static Registry<InitialStateEntry> entries;
  return entries;
}

bool register_initial_state(InitialStateEntry entry)
{
  return initial_state_registry().add(std::move(entry));
}

void declare_initial_state_parameters(dealii::ParameterHandler& prm)
{
  const auto& registry = initial_state_registry();
  prm.enter_subsection(section);
  prm.declare_entry("Type", "material", dealii::Patterns::Selection(registry.selection()),
                    "Source of the initial void ratio e0:" + registry.descriptions());
  prm.declare_entry("Margin", "0.1", dealii::Patterns::Double(),
                    "Relative margin above the critical void ratio: e0 must lie in "
                    "(e_min, e_c (1 + Margin)) of the law at each point [-], >= 0.");
  for (const auto& e : registry.entries())
    if (e.declare_parameters)
      e.declare_parameters(prm);
  prm.leave_subsection();
}

InitialStateChoice parse_initial_state_parameters(dealii::ParameterHandler& prm,
                                                  const std::string& base_directory)
{
  prm.enter_subsection(section);
  InitialStateChoice choice;
  try
  {
    choice.margin = prm.get_double("Margin");
    require_finite(section + "/Margin", choice.margin);
    if (choice.margin < 0)
      throw_bad_entry(section + "/Margin", prm.get("Margin"), ">= 0");
    const std::string type = prm.get("Type");
    const InitialStateEntry* entry = initial_state_registry().find(type);
    if (!entry) // the Selection pattern makes this unreachable from files
      throw_bad_entry(section + "/Type", type,
                      "one of " + initial_state_registry().selection());
    choice.source = entry->create(prm, {section, base_directory});
  }
  catch (...)
  {
    prm.leave_subsection();
    throw;
  }
  prm.leave_subsection();
  return choice;
}

InitialState::InitialState(std::vector<MaterialDefaults> materials,
                           std::shared_ptr<const InitialStateSource> source,
                           double margin)
    : materials_(std::move(materials)), source_(std::move(source)), margin_(margin)
{
}

material::State InitialState::at(const Problem& problem, const dealii::Point<2>& x,
                                 unsigned int material_id) const
{
  material::State s = problem.initial_state(x, material_id);
  const InitialValues v =
      source_ ? source_->initial_state(x, material_id) : InitialValues();
  s.void_ratio = v.void_ratio ? *v.void_ratio : materials_.at(material_id).void_ratio;
  return s;
}

void InitialState::check(
    const std::function<unsigned int(const dealii::Point<2>&)>& material_id) const
{
  auto material_at = [&](const dealii::Point<2>& x) -> const MaterialDefaults&
  { return materials_.at(std::min<std::size_t>(material_id(x), materials_.size() - 1)); };
  if (source_)
    for (const auto& s : source_->defining_values())
    {
      const MaterialDefaults& m = material_at(s.location);
      std::ostringstream place;
      place << "(x, y) = (" << s.location[0] << ", " << s.location[1] << ") mm";
      check_void_ratio(s.value, m.void_ratio_limits, margin_, s.origin, place.str(),
                       m.section);
    }
  // the materials' own constants, wherever the source leaves them in use
  if (!source_ || !source_->sets_void_ratio_everywhere())
    for (const auto& m : materials_)
      check_void_ratio(m.void_ratio, m.void_ratio_limits, margin_,
                       "entry '" + m.section + "/Initial void ratio'", "", m.section);
}
} // namespace cosserat::problems
