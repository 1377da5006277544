#include "material/law_registry.h"

#include "common/input_error.h"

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
std::array<double, 4> read_constants_c1_to_c4(dealii::ParameterHandler& prm,
                                              const std::string& where)
{
  const std::array<const char*, 4> names{{"C1", "C2", "C3", "C4"}};
  std::array<double, 4> c;
  for (unsigned int i = 0; i < 4; ++i)
  {
    c[i] = prm.get_double(names[i]);
    require_finite(where + "/" + names[i], c[i]);
  }
  if (!(c[0] < 0))
    throw_bad_entry(where + "/C1", prm.get("C1"),
                    "negative (C1 tr T is the stiffness; compression is negative)");
  return c;
}
} // namespace cosserat::material
