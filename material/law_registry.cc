#include "material/law_registry.h"

#include <cctype>

namespace cosserat::material
{
namespace
{
std::vector<LawEntry>& registry()
{
  static std::vector<LawEntry> laws;
  return laws;
}
} // namespace

const std::vector<LawEntry>& registered_laws()
{
  return registry();
}

bool register_law(LawEntry entry)
{
  registry().push_back(std::move(entry));
  return true;
}

std::string law_selection()
{
  std::string s;
  for (const auto& e : registry())
    s += (s.empty() ? "" : "|") + e.name;
  return s;
}

std::string law_subsection(const std::string& name)
{
  std::string s = name;
  if (!s.empty())
    s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

const LawEntry* find_law(const std::string& name)
{
  for (const auto& e : registry())
    if (e.name == name)
      return &e;
  return nullptr;
}
} // namespace cosserat::material
