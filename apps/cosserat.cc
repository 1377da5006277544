// cosserat: finite-element simulations of the 2D micropolar continuum.
//   cosserat parameters/biaxial.prm [--set "Subsection/Entry=value"]...
//   mpirun -np N cosserat parameters/biaxial.prm
//   cosserat --version
#include "apps/fe_command_line.h"
#include "common/input_error.h"
#include "common/parameter_file.h"
#include "common/version.h"

#include <deal.II/base/mpi.h>

#include <iostream>
#include <string>

int main(int argc, char** argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  if (argc == 2 && std::string(argv[1]) == "--version")
  {
    if (root)
      std::cout << cosserat::version_text("cosserat") << "\n";
    return 0;
  }
  try
  {
    return cosserat::apps::run_application(
        MPI_COMM_WORLD, std::vector<std::string>(argv + 1, argv + argc));
  }
  catch (const cosserat::InputError& e)
  {
    if (root)
      std::cerr << "cosserat: error: " << e.what() << "\n";
    return 2;
  }
  catch (const std::exception& e)
  {
    if (root)
      std::cerr << "cosserat: error: " << cosserat::deal_ii_message(e) << "\n";
    return 1;
  }
}
