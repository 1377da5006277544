#pragma once
/**
 * @file
 * Reading numeric CSV tables: a header line naming the columns, then one
 * line of comma-separated numbers per row. Blank lines and lines starting
 * with '#' are skipped anywhere. Every message names the file and the line.
 */

#include <string>
#include <vector>

namespace cosserat
{
/// The columns asked for, as read.
struct CsvTable
{
  std::string path;
  /// One row per data line: the values of the requested columns, in the
  /// order of the request.
  std::vector<std::vector<double>> rows;
  /// The line number of each row in the file (1-based).
  std::vector<unsigned int> lines;
  /// "file 'PATH', line N" of row @p r.
  std::string origin(std::size_t r) const;
};

/// Read the columns @p columns of the CSV file @p path. Each requested
/// column is a list of accepted names ({"e", "void_ratio"}): the first name
/// the header holds is taken. Throws InputError naming the file and the line
/// for a missing header or column, a field that is not a finite number, or a
/// file without data.
CsvTable read_csv_table(const std::string& path,
                        const std::vector<std::vector<std::string>>& columns);
} // namespace cosserat
