#include "problems/problem.h"

namespace cosserat::problems
{
namespace
{
std::vector<ProblemEntry>& registry()
{
  static std::vector<ProblemEntry> entries;
  return entries;
}
} // namespace

const std::vector<ProblemEntry>& registered_problems()
{
  return registry();
}

bool register_problem(ProblemEntry entry)
{
  registry().push_back(std::move(entry));
  return true;
}

std::string problem_selection()
{
  std::string s;
  for (const auto& e : registry())
    s += (s.empty() ? "" : "|") + e.name;
  return s;
}
} // namespace cosserat::problems
