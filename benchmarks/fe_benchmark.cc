// Finite-element kernels on a biaxial mesh: one assembly with the material
// update and tangent at every quadrature point, and one linear solve with
// the direct solver and with GMRES + ML multigrid.
//   mpirun -np N fe_benchmark parameters/biaxial.prm [--set "Biaxial test/Mesh size=0.1"]
#include "apps/fe_command_line.h"
#include "common/parameter_file.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <iomanip>
#include <iostream>

int main(int argc, char** argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm comm = MPI_COMM_WORLD;
  const bool root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
  const unsigned int ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
  try
  {
    std::vector<std::string> args(argv + 1, argv + argc), overrides;
    std::string file;
    for (std::size_t i = 0; i < args.size(); ++i)
      if (args[i] == "--set" && i + 1 < args.size())
        overrides.push_back(args[++i]);
      else
        file = args[i];
    for (const std::string type : {"direct", "amg"})
    {
      dealii::ParameterHandler prm;
      cosserat::apps::declare_application_parameters(prm);
      auto o = overrides;
      o.push_back("Linear solver/Type=" + type);
      auto app = cosserat::apps::read_application(prm, file, o);
      cosserat::solver::CosseratSolver fe(comm, app.settings, *app.problem);
      fe.setup();
      if (type == std::string("direct"))
      {
        double best = 1e300;
        for (int r = 0; r < 3; ++r)
          best = std::min(best, fe.time_one_assembly());
        if (root)
          std::cout << "cells " << fe.n_cells() << ", DoFs " << fe.n_dofs() << ", ranks "
                    << ranks << "\n"
                    << "assembly with material update and tangent: "
                    << std::setprecision(4) << best << " s, "
                    << fe.n_cells() / best / ranks << " cells/s per core\n";
      }
      unsigned int iterations = 0;
      const double t = fe.time_one_solve(iterations);
      if (root)
        std::cout << "linear solve (" << type
                  << (type == std::string("direct")
                          ? ", " + app.settings.linear.direct_solver
                          : "")
                  << "): " << t << " s"
                  << (type == std::string("amg")
                          ? ", " + std::to_string(iterations) +
                                " GMRES iterations (including the multigrid setup)"
                          : "")
                  << "\n";
    }
  }
  catch (const std::exception& e)
  {
    if (root)
      std::cerr << "fe_benchmark: error: " << cosserat::deal_ii_message(e) << "\n";
    return 1;
  }
  return 0;
}
