// Checkpoint and restart: the mesh, the committed solution, the previous
// step's increment (the predictor) and the quadrature-point history through
// p4est's save/load with attached data; the scalars, the step controller and
// the output state in a rank-0 archive. A checkpoint is written into
// checkpoint.new/ and swapped in by two renames, so a kill at any moment
// leaves a complete checkpoint/ (or checkpoint.old/ during the swap).
#include "solver/cosserat_solver.h"

#include "common/input_error.h"
#include "common/run_directory.h"
#include "common/binary_io.h"

#include <deal.II/distributed/cell_data_transfer.h>
#include <deal.II/distributed/cell_data_transfer.templates.h>
#include <deal.II/distributed/solution_transfer.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace cosserat::solver
{
using namespace dealii;
namespace fs = std::filesystem;

namespace
{
// 3: the postprocessors and hooks keep their own state in the programme
// archive
const char* magic = "cosserat checkpoint 3";
/// Doubles per quadrature point in the attached history data.
constexpr unsigned int state_size = material::State::n_values;

using CellStates = std::vector<std::vector<double>>;

void read_header(std::istream& in, CheckpointInfo& info)
{
  std::string m;
  binary::get(in, m);
  if (m != magic)
    throw std::runtime_error("it is not a cosserat checkpoint");
  binary::get(in, info.parameters);
  binary::get(in, info.n_ranks);
  binary::get(in, info.step);
  binary::get(in, info.lambda);
}
} // namespace

CheckpointInfo read_checkpoint_info(const std::string& run_directory)
{
  std::error_code ec;
  std::string folder = run_directory + "/checkpoint";
  if (!fs::exists(folder + "/state.bin", ec) &&
      fs::exists(run_directory + "/checkpoint.old/state.bin", ec))
    folder = run_directory + "/checkpoint.old";
  if (!fs::is_directory(run_directory, ec))
    throw InputError("--restart " + run_directory + ": no such directory");
  if (!fs::exists(folder + "/state.bin", ec))
    throw InputError("--restart " + run_directory +
                     ": the directory holds no checkpoint (no checkpoint/state.bin); "
                     "checkpoints are written every 'Output/Checkpoint every steps' "
                     "steps or 'Output/Checkpoint every minutes', and on SIGINT/SIGTERM");
  CheckpointInfo info;
  info.folder = folder;
  std::ifstream in(folder + "/state.bin", std::ios::binary);
  try
  {
    read_header(in, info);
  }
  catch (const std::exception& e)
  {
    throw InputError("--restart " + run_directory + ": cannot read " + folder +
                     "/state.bin (" + e.what() + ")");
  }
  return info;
}

std::string CosseratSolver::checkpoint_archive(const std::string& used_parameters,
                                               unsigned int step) const
{
  using binary::put;
  std::ostringstream out;
  put(out, std::string(magic));
  put(out, used_parameters);
  put(out, Utilities::MPI::n_mpi_processes(comm));
  put(out, step);
  put(out, lambda_committed);
  put(out, committed_load);
  put(out, previous_dlambda);
  put(out, previous_path);
  put(out, last_path);
  put(out, have_previous);
  put(out, assemblies);
  put(out, linear_solves);
  put(out, refinements);
  put(out, programme_archive);
  return out.str();
}

void CosseratSolver::read_checkpoint_archive(const std::string& folder)
{
  using binary::get;
  std::ifstream in(folder + "/state.bin", std::ios::binary);
  CheckpointInfo info;
  read_header(in, info);
  lambda_committed = lambda_trial = info.lambda;
  get(in, committed_load);
  get(in, previous_dlambda);
  get(in, previous_path);
  get(in, last_path);
  get(in, have_previous);
  get(in, assemblies);
  get(in, linear_solves);
  get(in, refinements);
  get(in, programme_archive);
}

void CosseratSolver::write_checkpoint(const std::string& used_parameters,
                                      unsigned int step,
                                      const std::string& programme)
{
  TimerOutput::Scope t(timer, "checkpoint");
  programme_archive = programme;
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  const std::string dir = settings.output.directory;
  const std::string next = dir + "/checkpoint.new", current = dir + "/checkpoint",
                    old = dir + "/checkpoint.old";
  if (root)
  {
    fs::remove_all(next);
    fs::create_directories(next);
  }
  MPI_Barrier(comm);

  // the order of the attached data is the order of deserialize_checkpoint()
  TrilinosWrappers::MPI::Vector previous(locally_owned, locally_relevant, comm);
  previous = previous_increment;
  parallel::distributed::SolutionTransfer<2, TrilinosWrappers::MPI::Vector> vectors(
      dof_handler_);
  vectors.prepare_for_serialization(
      std::vector<const TrilinosWrappers::MPI::Vector*>{&committed, &previous});
  CellStates states(triangulation_.n_active_cells());
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      auto& v = states[cell->active_cell_index()];
      for (const auto& p : history.get_data(cell))
      {
        const material::State& s = p->committed;
        v.insert(v.end(), s.stress.begin(), s.stress.end());
        v.insert(v.end(), s.couple_stress.begin(), s.couple_stress.end());
        v.push_back(s.void_ratio);
        v.push_back(s.accumulated_deviatoric_strain);
        v.insert(v.end(), s.internal.begin(), s.internal.end());
      }
    }
  parallel::distributed::CellDataTransfer<2, 2, CellStates> cell_data(triangulation_,
                                                                      true);
  cell_data.prepare_for_serialization(states);
  triangulation_.save(next + "/mesh");

  if (root)
  {
    write_file_atomically(next + "/state.bin", checkpoint_archive(used_parameters, step));
    std::ostringstream info;
    info << "step " << step << "\nload factor " << lambda_committed << "\n"
         << problem_.progress_text(lambda_committed) << "\nranks "
         << Utilities::MPI::n_mpi_processes(comm) << "\n";
    write_file_atomically(next + "/info.txt", info.str());
    std::error_code ec;
    fs::remove_all(old, ec);
    if (fs::exists(current))
      fs::rename(current, old);
    fs::rename(next, current);
    fs::remove_all(old, ec);
  }
  MPI_Barrier(comm);
}

void CosseratSolver::deserialize_checkpoint()
{
  parallel::distributed::SolutionTransfer<2, TrilinosWrappers::MPI::Vector> vectors(
      dof_handler_);
  TrilinosWrappers::MPI::Vector u(locally_owned, comm), du(locally_owned, comm);
  std::vector<TrilinosWrappers::MPI::Vector*> out = {&u, &du};
  vectors.deserialize(out);
  committed = u;
  solution_ = u;
  previous_increment = du;

  parallel::distributed::CellDataTransfer<2, 2, CellStates> cell_data(triangulation_,
                                                                      true);
  CellStates states(triangulation_.n_active_cells());
  cell_data.deserialize(states);
  for (const auto& cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const auto& v = states[cell->active_cell_index()];
      auto data = history.get_data(cell);
      AssertThrow(v.size() == data.size() * state_size,
                  ExcMessage("the checkpoint's history does not fit the mesh: " +
                             std::to_string(v.size()) + " values for " +
                             std::to_string(data.size()) + " quadrature points"));
      std::size_t k = 0;
      for (auto& p : data)
      {
        material::State s;
        for (auto& x : s.stress)
          x = v[k++];
        for (auto& x : s.couple_stress)
          x = v[k++];
        s.void_ratio = v[k++];
        s.accumulated_deviatoric_strain = v[k++];
        for (auto& x : s.internal)
          x = v[k++];
        p->committed = s;
        p->trial = s;
        p->substeps = 0;
      }
    }
}
} // namespace cosserat::solver
