#pragma once
/**
 * @file
 * Reading deal.II parameter files with user-readable errors, command-line
 * overrides, and writing back the parameters used.
 */

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <utility>
#include <vector>

namespace cosserat
{
/// A subsection or entry that was renamed: its old name is refused with a
/// message naming the new one (and @p note, e.g. a change of sign).
struct RenamedParameter
{
  std::string old_path; ///< "Subsection" or "Subsection/Entry"
  std::string new_path;
  std::string note;
};

/// The renamed subsections and entries of the three programs.
const std::vector<RenamedParameter>& renamed_parameters();

/// If @p path ("Subsection/Sub/Entry", or a subsection path) or one of its
/// subsections is a renamed one, the message naming the new name; else "".
std::string renamed_parameter_message(const std::string& path);

/**
 * Parse @p file into @p prm (whose entries are declared). Unknown or
 * malformed entries, unknown subsections, a missing file, a directory and a
 * file without any statement (empty or comments only) raise an InputError
 * naming the file, the line and the entry.
 */
void parse_parameter_file(dealii::ParameterHandler& prm, const std::string& file);

/// Refuse text that is not a parameter file (control bytes, invalid UTF-8),
/// an entry set twice in the same subsection and the old name of a renamed
/// subsection or entry; the InputError names the line. Called by
/// parse_parameter_file.
void check_text_and_duplicates(const std::string& text, const std::string& file);

/// Whether @p text holds a line other than blanks and '#' comments.
bool has_statements(const std::string& text);

/// Apply overrides of the form "Subsection/Sub/Entry=value"; a bad path or
/// value raises an InputError naming the override.
void apply_overrides(dealii::ParameterHandler& prm,
                     const std::vector<std::string>& overrides);

/// If args[i] is "--set", append the next argument to @p overrides, advance
/// @p i past it and return true; an InputError if the value is missing or
/// the entry was already given by an earlier --set.
bool take_override(const std::vector<std::string>& args, std::size_t& i,
                   std::vector<std::string>& overrides);

/// Every entry of @p prm as ("Subsection/Sub/Entry", value), in the handler's
/// order (from its ShortPRM listing).
std::vector<std::pair<std::string, std::string>>
flatten_parameters(const dealii::ParameterHandler& prm);

/// The value of entry @p path ("Subsection/Sub/Entry"); std::runtime_error
/// if there is no such entry. (ParameterHandler::get() only asserts in debug
/// builds and returns "" in release builds.)
std::string parameter_value(const dealii::ParameterHandler& prm, const std::string& path);

/// The entries a restart must keep: all but the Output subsection, one
/// "Subsection/Entry = value" line each.
std::string parameters_outside_output(const dealii::ParameterHandler& prm);

/// The first entry in which @p now differs from @p then (texts of
/// parameters_outside_output), as a message, or "".
std::string first_parameter_difference(const std::string& then, const std::string& now);

/// @p message (of an InputError about entries of @p prm) with the origin of
/// every entry it names: after "'Subsection/Entry'" (and its " = value") it
/// inserts "(--set \"...\")", "(FILE, line N)" or "(default)". A message
/// that names no entry gets the prefix "in parameter file 'FILE': ".
std::string name_entry_origins(const std::string& message,
                               const dealii::ParameterHandler& prm,
                               const std::string& file,
                               const std::vector<std::string>& overrides);

/// Write the parameters in @p prm to @p path in .prm format, atomically
/// (write_file_atomically); an InputError if it cannot be written.
void write_used_parameters(const dealii::ParameterHandler& prm, const std::string& path);

/// The message of @p e for the user: for a deal.II exception the text of
/// its print_info() on one line (no file, line or backtrace banner), for
/// any other exception what().
std::string deal_ii_message(const std::exception& e);
} // namespace cosserat
