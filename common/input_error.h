#pragma once
/**
 * @file
 * Errors in user input (parameter files, command lines), with a message
 * meant for the user: what is wrong, where, and what is allowed.
 */

#include <stdexcept>
#include <string>

namespace cosserat
{
/// Thrown for bad input; the programs print what() and exit with status 2.
class InputError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Throw an InputError for entry @p entry (e.g. "Material/Internal length")
/// holding @p value, which must satisfy @p allowed (e.g. "> 0").
[[noreturn]] void throw_bad_entry(const std::string& entry, const std::string& value,
                                  const std::string& allowed);

/// Check that @p x is finite and, if given, within the stated bounds;
/// otherwise throw_bad_entry. @p allowed describes the bound for the message.
void require_finite(const std::string& entry, double x);
void require_positive(const std::string& entry, double x);
} // namespace cosserat
