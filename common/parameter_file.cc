#include "common/parameter_file.h"

#include "common/input_error.h"

#include <deal.II/base/exceptions.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace cosserat
{
std::string deal_ii_message(const std::exception& e)
{
  if (const auto* d = dynamic_cast<const dealii::ExceptionBase*>(&e))
  {
    std::ostringstream s;
    d->print_info(s);
    std::string text = s.str();
    // deal.II's texts span lines; keep them on one readable paragraph
    std::string out;
    bool space = false;
    for (char c : text)
    {
      if (c == '\n' || c == '\t' || c == ' ')
      {
        space = !out.empty();
        continue;
      }
      if (space)
        out += ' ';
      space = false;
      out += c;
    }
    return out;
  }
  return e.what();
}

bool has_statements(const std::string& text)
{
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    const auto b = line.find_first_not_of(" \t\r");
    if (b != std::string::npos && line[b] != '#')
      return true;
  }
  return false;
}

void parse_parameter_file(dealii::ParameterHandler& prm, const std::string& file)
{
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw InputError("parameter file '" + file +
                     "' is a directory: give a .prm file (see --parameters)");
  std::ifstream in(file);
  if (!in)
    throw InputError("cannot open parameter file '" + file + "'");
  std::stringstream text;
  text << in.rdbuf();
  if (!has_statements(text.str()))
    throw InputError("parameter file '" + file +
                     "' is empty (no 'set' or 'subsection' line): write the entries to "
                     "change, or start from the listing of --parameters");
  try
  {
    prm.parse_input(text, file, "", false);
  }
  catch (const std::exception& e)
  {
    throw InputError("in parameter file '" + file + "': " + deal_ii_message(e));
  }
}

void apply_overrides(dealii::ParameterHandler& prm,
                     const std::vector<std::string>& overrides)
{
  for (const auto& o : overrides)
  {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("override '" + o +
                       "' is malformed: it must read \"Subsection/Entry=value\"");
    const std::string path = o.substr(0, eq);
    const std::string value = o.substr(eq + 1);
    std::vector<std::string> parts;
    std::size_t begin = 0;
    while (true)
    {
      const auto slash = path.find('/', begin);
      parts.push_back(path.substr(begin, slash - begin));
      if (slash == std::string::npos)
        break;
      begin = slash + 1;
    }
    unsigned int entered = 0;
    try
    {
      for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      {
        prm.enter_subsection(parts[i]);
        ++entered;
      }
      // ParameterHandler::set() does not reject unknown entries: check first
      prm.get(parts.back());
      prm.set(parts.back(), value);
    }
    catch (const std::exception& e)
    {
      for (; entered > 0; --entered)
        prm.leave_subsection();
      throw InputError("override '" + o + "' is not valid: " + deal_ii_message(e));
    }
    for (; entered > 0; --entered)
      prm.leave_subsection();
  }
}

bool take_override(const std::vector<std::string>& args, std::size_t& i,
                   std::vector<std::string>& overrides)
{
  if (args[i] != "--set")
    return false;
  if (i + 1 >= args.size())
    throw InputError("--set needs an argument \"Subsection/Entry=value\"");
  overrides.push_back(args[++i]);
  return true;
}

void write_used_parameters(const dealii::ParameterHandler& prm, const std::string& path)
{
  std::ofstream out(path);
  prm.print_parameters(out, dealii::ParameterHandler::PRM);
  if (!out)
    throw InputError("cannot write '" + path + "'");
}
} // namespace cosserat
