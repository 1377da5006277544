#include "common/parameter_file.h"

#include "common/run_directory.h"

#include "common/input_error.h"

#include <deal.II/base/exceptions.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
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

namespace
{
/// Length of the valid UTF-8 sequence at @p i, 0 if there is none.
std::size_t utf8_length(const std::string& t, std::size_t i)
{
  const auto c = static_cast<unsigned char>(t[i]);
  std::size_t n = c < 0x80           ? 1
                  : (c >> 5) == 0x6  ? 2
                  : (c >> 4) == 0xe  ? 3
                  : (c >> 3) == 0x1e ? 4
                                     : 0;
  if (n == 0 || i + n > t.size())
    return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(t[i + k]) >> 6) != 0x2)
      return 0;
  return n;
}

std::string collapse_spaces(const std::string& s)
{
  std::istringstream words(s);
  std::string word, out;
  while (words >> word)
    out += (out.empty() ? "" : " ") + word;
  return out;
}

/// Call @p f(line, key, is_entry) for every 'subsection' (key: its path
/// "A/B") and 'set' statement (key: "A/B/Entry") of a parameter file's text.
void for_each_statement(
    const std::string& text,
    const std::function<void(unsigned int, const std::string&, bool)>& f)
{
  std::istringstream in(text);
  std::string raw;
  std::vector<std::string> path;
  unsigned int line = 0;
  while (std::getline(in, raw))
  {
    ++line;
    const auto hash = raw.find('#');
    const std::string t =
        collapse_spaces(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (t.rfind("subsection ", 0) == 0)
    {
      path.push_back(t.substr(11));
      std::string sub;
      for (const auto& p : path)
        sub += (sub.empty() ? "" : "/") + p;
      f(line, sub, false);
    }
    else if (t == "end" && !path.empty())
      path.pop_back();
    else if (t.rfind("set ", 0) == 0)
    {
      const auto eq = t.find('=');
      std::string key;
      for (const auto& p : path)
        key += p + "/";
      key += collapse_spaces(
          t.substr(4, eq == std::string::npos ? std::string::npos : eq - 4));
      f(line, key, true);
    }
  }
}
} // namespace

const std::vector<RenamedParameter>& renamed_parameters()
{
  // every "confining" entry is a pressure, positive, in the program's unit
  static const std::vector<RenamedParameter> renamed = {
      {"Element test", "Strain path", "the subsection of cosserat-point's loading path"},
      {"Strain path/Confining stress", "Strain path/Confining pressure",
       "a pressure, positive: 100 where 'Confining stress' was -100 [kPa]"},
      {"Loading/Confining stress", "Loading/Confining pressure",
       "the same positive value [kPa]"}};
  return renamed;
}

std::string renamed_parameter_message(const std::string& path)
{
  for (const auto& r : renamed_parameters())
    if (path == r.old_path || path.rfind(r.old_path + "/", 0) == 0)
    {
      // an entry of a renamed subsection may itself be renamed there
      std::string now = r.new_path + path.substr(r.old_path.size());
      std::string note = r.note;
      for (const auto& inner : renamed_parameters())
        if (now == inner.old_path)
        {
          now = inner.new_path;
          note += "; " + inner.note;
        }
      return "'" + path + "' was renamed: write '" + now + "' (" + note + ")";
    }
  return "";
}

void check_text_and_duplicates(const std::string& text, const std::string& file)
{
  // binary data: name the line and the byte, never echo it
  unsigned int line = 1;
  for (std::size_t i = 0; i < text.size();)
  {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n')
      ++line;
    const std::size_t n = utf8_length(text, i);
    if (n == 0 || (c < 0x20 && c != '\n' && c != '\t' && c != '\r') || c == 0x7f)
    {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      throw InputError("parameter file '" + file + "' line " + std::to_string(line) +
                       " holds the byte " + hex +
                       ", which is not text: give a text .prm file (see --parameters)");
    }
    i += n;
  }
  // the old name of a renamed subsection or entry; an entry set twice in the
  // same subsection
  std::map<std::string, unsigned int> first_line;
  for_each_statement(
      text,
      [&](unsigned int at, const std::string& key, bool entry)
      {
        const std::string where =
            "parameter file '" + file + "' line " + std::to_string(at);
        const std::string renamed = renamed_parameter_message(key);
        if (!renamed.empty())
          throw InputError(where + ": " + renamed);
        if (!entry)
          return;
        const auto [it, inserted] = first_line.emplace(key, at);
        if (!inserted)
          throw InputError(where + ": entry '" + key + "' is set again (first on line " +
                           std::to_string(it->second) + "): set each entry once");
      });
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
  check_text_and_duplicates(text.str(), file);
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

std::vector<std::pair<std::string, std::string>>
flatten_parameters(const dealii::ParameterHandler& prm)
{
  std::ostringstream text;
  prm.print_parameters(text, dealii::ParameterHandler::ShortPRM);
  std::vector<std::pair<std::string, std::string>> out;
  std::vector<std::string> path;
  std::istringstream in(text.str());
  std::string line;
  auto trim = [](const std::string& s)
  {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  while (std::getline(in, line))
  {
    const std::string t = trim(line);
    if (t.rfind("subsection ", 0) == 0)
      path.push_back(trim(t.substr(11)));
    else if (t == "end" && !path.empty())
      path.pop_back();
    else if (t.rfind("set ", 0) == 0)
    {
      const auto eq = t.find('=');
      std::string name;
      for (const auto& p : path)
        name += p + "/";
      name += trim(t.substr(4, eq == std::string::npos ? std::string::npos : eq - 4));
      out.emplace_back(name, eq == std::string::npos ? "" : trim(t.substr(eq + 1)));
    }
  }
  return out;
}

std::string parameter_value(const dealii::ParameterHandler& prm, const std::string& path)
{
  for (const auto& [name, value] : flatten_parameters(prm))
    if (name == path)
      return value;
  throw std::runtime_error("no such entry");
}

std::string parameters_outside_output(const dealii::ParameterHandler& prm)
{
  std::string s;
  for (const auto& [name, value] : flatten_parameters(prm))
    if (name.rfind("Output/", 0) != 0)
      s += name + " = " + value + "\n";
  return s;
}

std::string first_parameter_difference(const std::string& then, const std::string& now)
{
  auto entries = [](const std::string& text)
  {
    std::vector<std::pair<std::string, std::string>> v;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
    {
      const auto eq = line.find(" = ");
      v.emplace_back(line.substr(0, eq),
                     eq == std::string::npos ? "" : line.substr(eq + 3));
    }
    return v;
  };
  const auto a = entries(then), b = entries(now);
  std::map<std::string, std::string> old(a.begin(), a.end());
  for (const auto& [name, value] : b)
  {
    const auto it = old.find(name);
    if (it == old.end())
      return "entry '" + name + "' = " + value + " is not in the checkpointed run";
    if (it->second != value)
      return "entry '" + name + "' = " + value + " differs from the checkpointed run's " +
             it->second;
  }
  if (a.size() != b.size())
    return "the checkpointed run has entries this program does not know";
  return "";
}

void apply_overrides(dealii::ParameterHandler& prm,
                     const std::vector<std::string>& overrides)
{
  const auto declared = flatten_parameters(prm);
  for (const auto& o : overrides)
  {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("override '" + o +
                       "' is malformed: it must read \"Subsection/Entry=value\"");
    const std::string path = o.substr(0, eq);
    const std::string value = o.substr(eq + 1);
    const std::string renamed = renamed_parameter_message(path);
    if (!renamed.empty())
      throw InputError("override '" + o + "' is not valid: " + renamed);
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
    for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      if (!prm.subsection_path_exists(
              std::vector<std::string>(parts.begin(), parts.begin() + i + 1)))
      {
        std::string sub;
        for (std::size_t k = 0; k <= i; ++k)
          sub += (k ? "/" : "") + parts[k];
        throw InputError("override '" + o + "' is not valid: there is no subsection '" +
                         sub + "' (see --parameters for the subsections)");
      }
    unsigned int entered = 0;
    try
    {
      for (std::size_t i = 0; i + 1 < parts.size(); ++i)
      {
        prm.enter_subsection(parts[i]);
        ++entered;
      }
      // get() of an unknown entry only asserts in debug builds: look it up
      if (std::none_of(declared.begin(), declared.end(),
                       [&](const auto& d) { return d.first == path; }))
        throw InputError("You can't ask for entry <" + parts.back() +
                         "> you have not yet declared (see --parameters)");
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
  const std::string o = args[++i];
  const std::string path = o.substr(0, o.find('='));
  for (const auto& earlier : overrides)
    if (earlier.substr(0, earlier.find('=')) == path)
      throw InputError("--set gives '" + path + "' twice (\"" + earlier + "\" and \"" +
                       o + "\"): give it once");
  overrides.push_back(o);
  return true;
}

std::string name_entry_origins(const std::string& message,
                               const dealii::ParameterHandler& prm,
                               const std::string& file,
                               const std::vector<std::string>& overrides)
{
  std::map<std::string, std::string> origin;
  for (const auto& [name, value] : flatten_parameters(prm))
    origin[name] = "default";
  {
    // the lines of the file that set entries
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    for_each_statement(text.str(),
                       [&](unsigned int line, const std::string& key, bool entry)
                       {
                         if (entry)
                           origin[key] = file + ", line " + std::to_string(line);
                       });
  }
  for (const auto& o : overrides)
    origin[o.substr(0, o.find('='))] = "--set \"" + o + "\"";

  std::string out;
  bool named = false;
  std::map<std::string, bool> done;
  std::size_t i = 0;
  while (i < message.size())
  {
    const auto a = message.find('\'', i);
    const auto b = a == std::string::npos ? a : message.find('\'', a + 1);
    if (b == std::string::npos)
    {
      out += message.substr(i);
      break;
    }
    const std::string name = message.substr(a + 1, b - a - 1);
    const auto it = origin.find(name);
    std::size_t stop = b + 1;
    if (it == origin.end() || done[name])
    {
      out += message.substr(i, stop - i);
      i = stop;
      continue;
    }
    // after " = value" when the message gives the value
    if (message.compare(stop, 3, " = ") == 0)
    {
      const auto space = message.find_first_of(" ,;:", stop + 3);
      stop = space == std::string::npos ? message.size() : space;
    }
    out += message.substr(i, stop - i) + " (" + it->second + ")";
    done[name] = named = true;
    i = stop;
  }
  return named ? out : "in parameter file '" + file + "': " + message;
}

void write_used_parameters(const dealii::ParameterHandler& prm, const std::string& path)
{
  std::ostringstream out;
  prm.print_parameters(out, dealii::ParameterHandler::PRM);
  try
  {
    write_file_atomically(path, out.str());
  }
  catch (const std::exception& e)
  {
    throw InputError("cannot write '" + path + "': " + e.what());
  }
}
} // namespace cosserat
