#include "common/interrupt.h"

#include <unistd.h>

#include <csignal>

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
} // namespace cosserat
