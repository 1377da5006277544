#pragma once
/**
 * @file
 * SIGINT and SIGTERM as a request to stop at the next safe point: the
 * programs finish or discard the current step, write the last converged state
 * and a checkpoint, print "interrupted at step N", and exit with 128 + the
 * signal number (130 for SIGINT, 143 for SIGTERM).
 */

#include <string>

namespace cosserat
{
/// Install the handlers (idempotent). A second signal of the same kind while
/// the first is being handled ends the process at once with the same status.
void install_interrupt_handlers();

/// The signal received since install_interrupt_handlers(), or 0.
int interrupt_signal();

/// 128 + @p signal, the shell's convention for a process ended by a signal.
inline int interrupt_exit_status(int signal)
{
  return 128 + signal;
}

/// "SIGINT", "SIGTERM" or "signal N".
const char* interrupt_name(int signal);

/// Whether the process was started by an MPI launcher (mpirun, srun). The
/// first call decides, and must come before MPI_Init (which sets the same
/// environment for a process started alone).
bool under_mpi_launcher();

/// interrupt_name(), and for SIGTERM under an MPI launcher the note that
/// mpirun passes a Ctrl-C on to the ranks as SIGTERM.
std::string interrupt_description(int signal);
} // namespace cosserat
