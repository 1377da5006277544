#include "common/csv_table.h"

#include "common/input_error.h"
#include "common/text.h"

#include <algorithm>
#include <fstream>

namespace cosserat
{
std::string CsvTable::origin(std::size_t r) const
{
  return "file '" + path + "', line " + std::to_string(lines.at(r));
}

namespace
{
std::string names_text(const std::vector<std::vector<std::string>>& columns)
{
  std::string s;
  for (std::size_t c = 0; c < columns.size(); ++c)
  {
    s += (c == 0 ? "" : c + 1 == columns.size() ? " and " : ", ") + columns[c][0];
    if (columns[c].size() > 1)
    {
      s += " (or";
      for (std::size_t k = 1; k < columns[c].size(); ++k)
        s += " " + columns[c][k];
      s += ")";
    }
  }
  return s;
}
} // namespace

CsvTable read_csv_table(const std::string& path,
                        const std::vector<std::vector<std::string>>& columns)
{
  CsvTable table;
  table.path = path;
  std::ifstream in(path);
  const std::string where = "file '" + path + "'";
  if (!in)
    throw InputError(where + " cannot be read");
  std::vector<int> index; // of each requested column in the file
  std::string line;
  unsigned int number = 0;
  while (std::getline(in, line))
  {
    ++number;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#')
      continue;
    const auto fields = split(t, ',');
    if (index.empty())
    {
      for (const auto& names : columns)
      {
        int found = -1;
        for (const auto& name : names)
        {
          const auto it = std::find(fields.begin(), fields.end(), name);
          if (it != fields.end())
          {
            found = int(it - fields.begin());
            break;
          }
        }
        if (found < 0)
          throw InputError(where + ", line " + std::to_string(number) +
                           ": the header must name the columns " + names_text(columns) +
                           ", separated by commas; found '" + t.substr(0, 80) + "'");
        index.push_back(found);
      }
      continue;
    }
    std::vector<double> row(columns.size());
    bool ok = true;
    for (std::size_t c = 0; c < columns.size() && ok; ++c)
      ok =
          std::size_t(index[c]) < fields.size() && parse_number(fields[index[c]], row[c]);
    if (!ok)
      throw InputError(where + ", line " + std::to_string(number) +
                       ": expected finite numbers in columns " + names_text(columns) +
                       ", found '" + t.substr(0, 80) + "'");
    table.rows.push_back(row);
    table.lines.push_back(number);
  }
  if (index.empty())
    throw InputError(where + ": empty (expected a header naming " + names_text(columns) +
                     " and one line per row)");
  if (table.rows.empty())
    throw InputError(where + ": a header but no data lines");
  return table;
}
} // namespace cosserat
