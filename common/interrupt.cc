#include "common/interrupt.h"

#include "common/output_file.h"

#include <unistd.h>

#include <csignal>
#include <cstdlib>

namespace cosserat
{
namespace
{
volatile std::sig_atomic_t received = 0;

extern "C" void on_signal(int signal)
{
  if (received == signal)
    _exit(128 + signal); // asked twice: the user means it
  received = signal;
}
} // namespace

void install_interrupt_handlers()
{
  struct sigaction action = {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  // a file-size limit fails the write (reported) instead of killing the run
  ignore_file_size_signal();
}

int interrupt_signal()
{
  return received;
}

const char* interrupt_name(int signal)
{
  switch (signal)
  {
  case SIGINT:
    return "SIGINT";
  case SIGTERM:
    return "SIGTERM";
  default:
    return "a signal";
  }
}

bool under_mpi_launcher()
{
  // the first call decides: MPI_Init of a process started without a
  // launcher (a singleton) sets the same variables
  static const bool launched = []()
  {
    for (const char* name :
         {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "SLURM_STEP_ID"})
      if (std::getenv(name))
        return true;
    return false;
  }();
  return launched;
}

std::string interrupt_description(int signal)
{
  std::string text = interrupt_name(signal);
  if (signal == SIGTERM && under_mpi_launcher())
    text += " (under mpirun this is also how a Ctrl-C reaches the ranks)";
  return text;
}
} // namespace cosserat
