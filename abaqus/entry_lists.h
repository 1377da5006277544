#pragma once
/**
 * @file
 * Helpers of the Abaqus entries: number lists (PROPS, STATEV) and the path
 * of a user library.
 */

#include "common/input_error.h"

#include <deal.II/base/utilities.h>

#include <filesystem>

#include <string>
#include <vector>

namespace cosserat::abaqus
{
/// The numbers of @p text, separated by commas; InputError naming @p entry
/// ("Section/Entry") if one is not finite (the entry's Pattern has checked
/// that they are numbers).
inline std::vector<double> number_list(const std::string& text, const std::string& entry)
{
  std::vector<double> v;
  for (const auto& w : dealii::Utilities::split_string_list(text))
  {
    const double x = dealii::Utilities::string_to_double(w);
    require_finite(entry, x);
    v.push_back(x);
  }
  return v;
}

/// The library of an entry's @p value: empty means @p own (the project's
/// libcosserat_abaqus.so); a relative path is taken from @p input_directory
/// (the parameter file's folder) unless that is empty.
inline std::string library_path(const std::string& value, const std::string& own,
                                const std::string& input_directory)
{
  if (value.empty())
    return own;
  if (std::filesystem::path(value).is_relative() && !input_directory.empty())
    return (std::filesystem::path(input_directory) / value).string();
  return value;
}
} // namespace cosserat::abaqus
