#include "solver/solver_resources.h"

#include "common/exit_status.h"

#include <regex>

namespace cosserat::solver
{
bool is_out_of_memory(const std::string& message)
{
  // Amesos passes MUMPS' INFOG(1) on as the error number of the call
  static const std::regex mumps_allocation("error (number|code)[^0-9-]*-13\\b",
                                           std::regex::icase);
  return std::regex_search(message, mumps_allocation) ||
         message.find("bad_alloc") != std::string::npos;
}

void throw_if_out_of_memory(const std::string& solver, const std::string& message)
{
  if (is_out_of_memory(message))
    throw ResourceError(
        "the direct solver " + solver +
        " could not allocate the memory of its factors (MUMPS INFOG(1) = -13: " +
        message +
        "): the job needs more memory than the process may use (the machine's, a "
        "cgroup's or ulimit -v): choose a larger mesh size, run on more ranks or where "
        "more memory is available, or use 'Linear solver/Type = amg'");
}
} // namespace cosserat::solver
