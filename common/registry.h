#pragma once
/**
 * @file
 * One registry for every plugin family (material laws, boundary-value
 * problems, postprocessors), modelled on ASPECT's: each plugin registers an
 * entry with a name and a description at the end of its own file, at
 * static-initialisation time; the names form the Patterns::Selection of the
 * entry that chooses the plugin, so a typo fails when the file is read.
 *
 * The entries are kept sorted by name, so listings and selections do not
 * depend on the link order of the registering files. Each family owns one
 * Registry object, defined in one source file of the library that holds the
 * family (a function-local static there), never in a header.
 */

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace cosserat
{
/// The entries of one plugin family. @p Entry has at least `std::string name`
/// and `std::string description`.
template <class Entry>
class Registry
{
public:
  /// Add @p entry; a second entry of the same name is a programming error.
  bool add(Entry entry)
  {
    if (find(entry.name))
      throw std::logic_error("two plugins are registered under the name '" + entry.name +
                             "'");
    const auto at =
        std::lower_bound(entries_.begin(), entries_.end(), entry,
                         [](const Entry& a, const Entry& b) { return a.name < b.name; });
    entries_.insert(at, std::move(entry));
    return true;
  }

  /// All entries, sorted by name.
  const std::vector<Entry>& entries() const { return entries_; }

  /// The entry named @p name, or nullptr.
  const Entry* find(const std::string& name) const
  {
    for (const auto& e : entries_)
      if (e.name == name)
        return &e;
    return nullptr;
  }

  /// "name1|name2|..." for Patterns::Selection and Patterns::MultipleSelection.
  std::string selection() const
  {
    std::string s;
    for (const auto& e : entries_)
      s += (s.empty() ? "" : "|") + e.name;
    return s;
  }

  /// " 'name1': description1. 'name2': ..." for help texts.
  std::string descriptions() const
  {
    std::string s;
    for (const auto& e : entries_)
      s += " '" + e.name + "': " + e.description + ".";
    return s;
  }

private:
  std::vector<Entry> entries_;
};
} // namespace cosserat
