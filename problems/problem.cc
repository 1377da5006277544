#include "problems/problem.h"

namespace cosserat::problems
{
Registry<ProblemEntry>& problem_registry()
{
  static Registry<ProblemEntry> entries;
  return entries;
}

const std::vector<ProblemEntry>& registered_problems()
{
  return problem_registry().entries();
}

bool register_problem(ProblemEntry entry)
{
  return problem_registry().add(std::move(entry));
}

std::string problem_selection()
{
  return problem_registry().selection();
}
} // namespace cosserat::problems
