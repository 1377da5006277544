#include "material/law_registry.h"

#include <cctype>

namespace cosserat::material
{
Registry<LawEntry>& law_registry()
{
  static Registry<LawEntry> laws;
  return laws;
}

const std::vector<LawEntry>& registered_laws()
{
  return law_registry().entries();
}

bool register_law(LawEntry entry)
{
  return law_registry().add(std::move(entry));
}

std::string law_selection()
{
  return law_registry().selection();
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
  return law_registry().find(name);
}
} // namespace cosserat::material
