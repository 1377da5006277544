#include "dem/app/run_log.h"

#include "common/interrupt.h"
#include "common/version.h"

#include <sstream>

namespace cosserat::dem
{
Log& run_log()
{
  static Log log;
  return log;
}

std::string to_string_stream(const std::function<void(std::ostream&)>& f)
{
  std::ostringstream s;
  f(s);
  return s.str();
}

std::string interrupted_message(int sig, std::uint64_t step, const std::string& strain,
                                const std::string& where)
{
  std::ostringstream s;
  s << "cosserat-dem: interrupted at step " << step << " (" << strain << ") by "
    << interrupt_name(sig) << where;
  return s.str();
}

std::string csv_origin()
{
  return version_text("cosserat-dem");
}
} // namespace cosserat::dem
