#include "common/void_ratio_range.h"

#include "common/input_error.h"

#include <cmath>
#include <sstream>

namespace cosserat
{
void check_void_ratio(double e, const std::pair<double, double>& limits, double margin,
                      const std::string& origin, const std::string& place,
                      const std::string& material)
{
  const auto [low, high] = limits;
  const double top = std::isfinite(high) ? high * (1.0 + margin) : high;
  if (e > low && e < top)
    return;
  std::ostringstream m;
  m << origin << ": the void ratio " << e << (place.empty() ? "" : " at " + place)
    << " lies outside the range (" << low << ", " << top << ") allowed by '" << material
    << "'";
  if (std::isfinite(high))
    m << " (above e_min = " << low << " and below e_c (1 + Margin) = " << high
      << " x (1 + " << margin << "))";
  else
    m << " (a void ratio must be > 0)";
  throw InputError(m.str());
}
} // namespace cosserat
