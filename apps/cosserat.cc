// cosserat: finite-element simulations of the 2D micropolar continuum.
//   cosserat parameters/biaxial.prm [--set "Subsection/Entry=value"]...
//   mpirun -np N cosserat parameters/biaxial.prm
//   cosserat --version
#include "apps/fe_command_line.h"
#include "common/exit_status.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "common/output_file.h"
#include "common/version.h"

#include <deal.II/base/mpi.h>

#include <iostream>
#include <string>

int main(int argc, char** argv)
{
  // a file-size limit fails a write (reported) instead of killing the run
  cosserat::ignore_file_size_signal();
  cosserat::under_mpi_launcher(); // decided before MPI_Init sets its variables
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  if (argc == 2 && std::string(argv[1]) == "--version")
  {
    if (root)
      std::cout << cosserat::version_text("cosserat") << "\n";
    return 0;
  }
  bool running = false;
  try
  {
    return cosserat::apps::run_application(
        MPI_COMM_WORLD, std::vector<std::string>(argv + 1, argv + argc), running,
        argv[0]);
  }
  catch (...)
  {
    std::string message;
    const int status = cosserat::describe_current_exception("cosserat", running, message);
    // bad input and failed outputs are found by every rank alike; anything
    // else (an allocation, an internal error) may hit one rank only, and the
    // others would wait for it for ever: end them all
    bool collective = false;
    try
    {
      throw;
    }
    catch (const cosserat::InputError&)
    {
      collective = true;
    }
    catch (const cosserat::OutputError&)
    {
      collective = true;
    }
    catch (...)
    {
    }
    if (collective || dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) == 1)
    {
      if (root)
        std::cerr << message << std::endl;
      return status;
    }
    std::cerr << message << " (on MPI rank "
              << dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD)
              << "; the other ranks are stopped)" << std::endl;
    MPI_Abort(MPI_COMM_WORLD, status);
    return status;
  }
}
