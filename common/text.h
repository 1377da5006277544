#pragma once
/**
 * @file
 * Small helpers for reading text input: trimming, splitting, numbers.
 */

#include <string>
#include <vector>

namespace cosserat
{
/// @p s without leading and trailing blanks (space, tab, CR, LF).
std::string trim(const std::string& s);

/// The fields of @p s separated by @p separator, each trimmed.
std::vector<std::string> split(const std::string& s, char separator);

/// Whether the whole of @p text (trimmed) is a finite number; then @p x holds it.
bool parse_number(const std::string& text, double& x);
} // namespace cosserat
