#include "common/input_error.h"

#include <cmath>
#include <sstream>

namespace cosserat
{
void throw_bad_entry(const std::string& entry, const std::string& value,
                     const std::string& allowed)
{
  throw InputError("entry '" + entry + "' = " + value + " is not allowed: it must be " +
                   allowed);
}

namespace
{
std::string to_string(double x)
{
  std::ostringstream s;
  s << x;
  return s.str();
}
} // namespace

void require_finite(const std::string& entry, double x)
{
  if (!std::isfinite(x))
    throw_bad_entry(entry, to_string(x), "a finite number");
}

void require_positive(const std::string& entry, double x)
{
  if (!std::isfinite(x) || !(x > 0))
    throw_bad_entry(entry, to_string(x), "a finite number > 0");
}
} // namespace cosserat
