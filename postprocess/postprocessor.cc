#include "postprocess/postprocessor.h"

#include "common/archive_io.h"
#include "common/collective_output.h"
#include "common/input_error.h"

#include <deal.II/base/patterns.h>

#include <algorithm>
#include <sstream>

namespace cosserat::postprocess
{
namespace
{
const char* default_list =
    "fields, localization monitor, profile, response table, steps table";
} // namespace

Registry<PostprocessorEntry>& postprocessor_registry()
{
  static Registry<PostprocessorEntry> entries;
  return entries;
}

bool register_postprocessor(PostprocessorEntry entry)
{
  return postprocessor_registry().add(std::move(entry));
}

void PostprocessorSet::declare_parameters(dealii::ParameterHandler& prm)
{
  prm.enter_subsection("Postprocess");
  prm.declare_entry(
      "List of postprocessors", default_list,
      dealii::Patterns::MultipleSelection(postprocessor_registry().selection()),
      "Outputs made after every converged step, a comma-separated list. Available:" +
          postprocessor_registry().descriptions());
  for (const auto& e : postprocessor_registry().entries())
    if (e.declare_parameters)
    {
      prm.enter_subsection(e.name);
      e.declare_parameters(prm);
      prm.leave_subsection();
    }
  prm.leave_subsection();
}

void PostprocessorSet::parse_parameters(dealii::ParameterHandler& prm)
{
  prm.enter_subsection("Postprocess");
  std::vector<std::string> names;
  std::istringstream list(prm.get("List of postprocessors"));
  std::string name;
  while (std::getline(list, name, ','))
  {
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    if (!name.empty() && std::find(names.begin(), names.end(), name) == names.end())
      names.push_back(name);
  }
  members.clear();
  // the order of the registry (by name), whatever the order of the list
  std::vector<const PostprocessorEntry*> order;
  for (const bool last : {false, true})
    for (const auto& e : postprocessor_registry().entries())
      if (e.after_others == last &&
          std::find(names.begin(), names.end(), e.name) != names.end())
        order.push_back(&e);
  for (const PostprocessorEntry* entry : order)
  {
    const PostprocessorEntry& e = *entry;
    auto p = e.create();
    // only a declared subsection is entered: entering creates it, and the
    // used parameters (and a checkpoint's) would name one that is not declared
    if (e.declare_parameters)
    {
      prm.enter_subsection(e.name);
      try
      {
        p->parse_parameters(prm);
      }
      catch (...)
      {
        prm.leave_subsection();
        prm.leave_subsection();
        throw;
      }
      prm.leave_subsection();
    }
    members.emplace_back(e.name, std::move(p));
  }
  prm.leave_subsection();
}

void PostprocessorSet::select(const std::vector<std::string>& names)
{
  dealii::ParameterHandler prm;
  declare_parameters(prm);
  std::string list;
  for (const auto& n : names)
    list += (list.empty() ? "" : ", ") + n;
  prm.enter_subsection("Postprocess");
  prm.set("List of postprocessors", list);
  prm.leave_subsection();
  parse_parameters(prm);
}

void PostprocessorSet::initialize(const SimulationView& view)
{
  for (auto& [name, p] : members)
    p->initialize(view);
}

void PostprocessorSet::resume(const SimulationView& view)
{
  for (auto& [name, p] : members)
    p->resume(view);
}

void PostprocessorSet::execute(const SimulationView& view, Messages& messages)
{
  // a failed write on any rank stops every rank at the same point
  for (auto& [name, p] : members)
    collective_output(view.mpi_communicator(), [&]() { p->execute(view, messages); });
}

void PostprocessorSet::finalize(const SimulationView& view, bool interrupted,
                                Messages& messages)
{
  // a failed write on any rank stops every rank at the same point
  for (auto& [name, p] : members)
    collective_output(view.mpi_communicator(),
                      [&]() { p->finalize(view, interrupted, messages); });
}

std::vector<std::string> PostprocessorSet::summary() const
{
  std::vector<std::string> lines;
  for (const auto& [name, p] : members)
    for (auto& l : p->summary())
      lines.push_back(std::move(l));
  return lines;
}

std::vector<std::string> PostprocessorSet::files() const
{
  std::vector<std::string> all;
  for (const auto& [name, p] : members)
    for (auto& f : p->files())
      all.push_back(std::move(f));
  return all;
}

std::vector<std::string> PostprocessorSet::names() const
{
  std::vector<std::string> n;
  for (const auto& m : members)
    n.push_back(m.first);
  return n;
}

void PostprocessorSet::save(std::ostream& out) const
{
  binary::put(out, std::uint64_t(members.size()));
  for (const auto& [name, p] : members)
  {
    std::ostringstream s;
    p->save(s);
    binary::put(out, name);
    binary::put(out, s.str());
  }
}

void PostprocessorSet::load(std::istream& in)
{
  std::uint64_t n = 0;
  binary::get(in, n);
  if (n != members.size())
    throw std::runtime_error("the checkpoint has " + std::to_string(n) +
                             " postprocessors, the run " +
                             std::to_string(members.size()));
  for (auto& [name, p] : members)
  {
    std::string saved, blob;
    binary::get(in, saved);
    binary::get(in, blob);
    if (saved != name)
      throw std::runtime_error("the checkpoint's postprocessor '" + saved +
                               "' is not this run's '" + name + "'");
    std::istringstream s(blob);
    p->load(s);
  }
}
} // namespace cosserat::postprocess
