#pragma once
/**
 * @file
 * One exit-status list and one message style for cosserat, cosserat-point
 * and cosserat-dem:
 *
 *   PROGRAM: bad input: ...     exit 2, nothing was run or written
 *   PROGRAM: run stopped: ...   exit 3, the output holds what was complete
 *   PROGRAM: error: ...         exit 1, an internal error
 *   PROGRAM: warning: ...       legal but doubtful input, the run goes on
 *   PROGRAM: note: ...          information (e.g. a stale lock taken over)
 *   PROGRAM: interrupted ...    exit 130 / 143 after SIGINT / SIGTERM
 */

#include <string>

namespace cosserat
{
/// The exit statuses.
enum ExitStatus : int
{
  exit_done = 0,
  exit_internal_error = 1,
  exit_bad_input = 2,
  exit_run_stopped = 3
};

/// The list of the exit statuses for --help (several lines, each indented
/// by two spaces, ending in a newline).
std::string exit_status_help();

/// The message for the exception in flight, as "PROGRAM: kind: text", and
/// its exit status: InputError -> bad input (2); OutputError and
/// std::bad_alloc -> bad input (2) before the run started writing results,
/// run stopped (3) after; anything else an internal error (1). Call in a
/// catch block.
int describe_current_exception(const std::string& program, bool running,
                               std::string& message);
} // namespace cosserat
