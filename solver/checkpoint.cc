// Checkpoint and restart: the mesh, the committed solution, the previous
// step's increment (the predictor) and the quadrature-point history through
// p4est's save/load with attached data; the scalars, the step controller and
// the output state in a rank-0 archive. A checkpoint is written into
// checkpoint.new/ and swapped in by two renames, so a kill at any moment
// leaves a complete checkpoint/ (or checkpoint.old/ during the swap).
#include "solver/cosserat_solver.h"

#include "common/input_error.h"
#include "common/run_directory.h"
#include "solver/binary_io.h"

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
// 2: the states carry the laws' internal variables; 3: as many as each
// law declares (material::serialize)
const char* magic = "cosserat checkpoint 3";

using CellStates = std::vector<std::vector<double>>;

void read_header(std::istream& in, CheckpointInfo& info)
{
  std::string m;
  binary::get(in, m);
  if (m.rfind("cosserat checkpoint ", 0) == 0 && m != magic)
    throw std::runtime_error("it was written in format " + m.substr(20) +
                             ", this version reads format " + std::string(magic + 20) +
                             ": start the run again");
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

std::string CosseratSolver::checkpoint_archive() const
{
  using binary::put;
  std::ostringstream out;
  put(out, std::string(magic));
  put(out, used_parameters_text);
  put(out, Utilities::MPI::n_mpi_processes(comm));
  put(out, progress.step);
  put(out, lambda_committed);
  put(out, committed_load);
  put(out, previous_dlambda);
  put(out, previous_path);
  put(out, last_path);
  put(out, have_previous);
  put(out, std::uint64_t(pvd_records.size()));
  for (const auto& [time, name] : pvd_records)
  {
    put(out, time);
    put(out, name);
  }
  put(out, progress.path_total);
  put(out, progress.response_text);
  put(out, progress.steps_text);
  put(out, progress.fields_current);
  put(out, progress.wall_time_before);
  put(out, progress.restarts);
  put(out, progress.peak_load);
  put(out, progress.peak_row);
  put(out, progress.last_row);
  std::ostringstream c;
  control->save(c);
  put(out, c.str());
  return out.str();
}

void CosseratSolver::read_checkpoint_archive(const std::string& folder)
{
  using binary::get;
  std::ifstream in(folder + "/state.bin", std::ios::binary);
  CheckpointInfo info;
  read_header(in, info);
  progress.step = info.step;
  lambda_committed = lambda_trial = info.lambda;
  get(in, committed_load);
  get(in, previous_dlambda);
  get(in, previous_path);
  get(in, last_path);
  get(in, have_previous);
  std::uint64_t n = 0;
  get(in, n);
  pvd_records.resize(n);
  for (auto& [time, name] : pvd_records)
  {
    get(in, time);
    get(in, name);
  }
  get(in, progress.path_total);
  get(in, progress.response_text);
  get(in, progress.steps_text);
  get(in, progress.fields_current);
  get(in, progress.wall_time_before);
  get(in, progress.restarts);
  get(in, progress.peak_load);
  get(in, progress.peak_row);
  get(in, progress.last_row);
  std::string c;
  get(in, c);
  std::istringstream cs(c);
  control = std::make_unique<StepController>(step_controller_settings(settings));
  control->load(cs);
}

void CosseratSolver::write_checkpoint()
{
  TimerOutput::Scope t(timer, "checkpoint");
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
      dof_handler);
  vectors.prepare_for_serialization(
      std::vector<const TrilinosWrappers::MPI::Vector*>{&committed, &previous});
  CellStates states(triangulation.n_active_cells());
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      auto& v = states[cell->active_cell_index()];
      for (const auto& p : history.get_data(cell))
        material::serialize(p->committed, v);
    }
  parallel::distributed::CellDataTransfer<2, 2, CellStates> cell_data(triangulation,
                                                                      true);
  cell_data.prepare_for_serialization(states);
  triangulation.save(next + "/mesh");

  if (root)
  {
    write_file_atomically(next + "/state.bin", checkpoint_archive());
    std::ostringstream info;
    info << "step " << progress.step << "\nload factor " << lambda_committed << "\n"
         << problem.progress_text(lambda_committed) << "\nranks "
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
      dof_handler);
  TrilinosWrappers::MPI::Vector u(locally_owned, comm), du(locally_owned, comm);
  std::vector<TrilinosWrappers::MPI::Vector*> out = {&u, &du};
  vectors.deserialize(out);
  committed = u;
  solution = u;
  previous_increment = du;

  parallel::distributed::CellDataTransfer<2, 2, CellStates> cell_data(triangulation,
                                                                      true);
  CellStates states(triangulation.n_active_cells());
  cell_data.deserialize(states);
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const auto& v = states[cell->active_cell_index()];
      auto data = history.get_data(cell);
      std::size_t k = 0;
      for (auto& p : data)
      {
        material::State s;
        AssertThrow(material::deserialize(v, k, s) &&
                        s.internal.size() == p->committed.internal.size(),
                    ExcMessage("the checkpoint's history does not fit the mesh and the "
                               "laws: " +
                               std::to_string(v.size()) + " values for " +
                               std::to_string(data.size()) + " quadrature points"));
        p->committed = s;
        p->trial = s;
        p->substeps = 0;
      }
      AssertThrow(k == v.size(), ExcMessage("the checkpoint's history does not fit the "
                                            "mesh: values left over"));
    }
}
} // namespace cosserat::solver
