#include "common/text.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace cosserat
{
std::string trim(const std::string& s)
{
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos)
    return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& s, char separator)
{
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, separator))
    out.push_back(trim(item));
  return out;
}

bool parse_number(const std::string& text, double& x)
{
  const std::string t = trim(text);
  if (t.empty())
    return false;
  char* end = nullptr;
  x = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(x);
}
} // namespace cosserat
