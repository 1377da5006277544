// Finite-element kernels on a biaxial mesh: one assembly with the material
// update and tangent at every quadrature point, and one linear solve with
// the direct solver and with GMRES + ML multigrid.
//   mpirun -np N fe_benchmark parameters/biaxial.prm [--set "Biaxial test/Mesh size=0.1"]
//       [--threads T]   (T threads per rank in the assembly)
#include "apps/fe_command_line.h"
#include "common/parameter_file.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/utilities.h>

#include <chrono>

#include <iomanip>
#include <iostream>

namespace
{
double seconds(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Wall time of one assembly of the residual, tangent and load direction.
double time_one_assembly(cosserat::solver::CosseratSolver& fe, MPI_Comm comm)
{
  MPI_Barrier(comm);
  const auto t0 = std::chrono::steady_clock::now();
  fe.evaluate();
  MPI_Barrier(comm);
  return seconds(t0);
}

/// Wall time of the linear solve of a step's first Newton iteration (one
/// right-hand side, with the factorization or the multigrid setup).
double time_one_solve(cosserat::solver::CosseratSolver& fe, MPI_Comm comm,
                      unsigned int& iterations)
{
  fe.evaluate();
  MPI_Barrier(comm);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = fe.solve(false);
  MPI_Barrier(comm);
  iterations = r.iterations;
  return seconds(t0);
}
} // namespace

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
      else if (args[i] == "--threads" && i + 1 < args.size())
        dealii::MultithreadInfo::set_thread_limit(std::stoul(args[++i]));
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
          best = std::min(best, time_one_assembly(fe, comm));
        if (root)
          std::cout << "cells " << fe.n_cells() << ", DoFs " << fe.n_dofs() << ", ranks "
                    << ranks << ", threads per rank "
                    << dealii::MultithreadInfo::n_threads() << "\n"
                    << "assembly with material update and tangent: "
                    << std::setprecision(4) << best << " s, "
                    << fe.n_cells() / best / ranks << " cells/s per rank\n";
      }
      unsigned int iterations = 0;
      const double t = time_one_solve(fe, comm, iterations);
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
