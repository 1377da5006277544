#include "common/exit_status.h"

#include "common/input_error.h"
#include "common/output_file.h"
#include "common/parameter_file.h"

#include <exception>
#include <new>

namespace cosserat
{
std::string exit_status_help()
{
  return "exit status:\n"
         "  0        the run ended normally\n"
         "  1        an internal error (please report it with run_info.txt)\n"
         "  2        bad input (parameters, data files, command line, output directory, "
         "memory): nothing was run\n"
         "  3        the run stopped (no convergence, an output that cannot be written, "
         "memory): the output holds the last complete step\n"
         "  130, 143 interrupted by SIGINT, SIGTERM (a checkpoint or the last complete "
         "step was written)\n";
}

int describe_current_exception(const std::string& program, bool running,
                               std::string& message)
{
  const std::string stopped = program + ": run stopped: ";
  const std::string refused = program + ": bad input: ";
  try
  {
    throw;
  }
  catch (const InputError& e)
  {
    message = refused + e.what();
    return exit_bad_input;
  }
  catch (const OutputError& e)
  {
    message = (running ? stopped : refused) + e.what();
    return running ? exit_run_stopped : exit_bad_input;
  }
  catch (const std::bad_alloc&)
  {
    message = (running ? stopped : refused) +
              "out of memory: an allocation failed (the memory available to the "
              "process, also under ulimit -v or a cgroup limit, is too small for this "
              "job): choose a coarser mesh or fewer particles, or run where more memory "
              "is available";
    return running ? exit_run_stopped : exit_bad_input;
  }
  catch (const std::exception& e)
  {
    message = program + ": error: " + deal_ii_message(e);
    return exit_internal_error;
  }
  catch (...)
  {
    message = program + ": error: an unknown exception";
    return exit_internal_error;
  }
}
} // namespace cosserat
