// Checkpoint and restart: the mesh, the committed solution, the previous
// step's increment (the predictor) and the quadrature-point history through
// p4est's save/load with attached data; the scalars, the step controller and
// the output state in a rank-0 archive. A checkpoint is written into
// checkpoint.new/, read back into a manifest of the sizes and checksums of its
// files (common/file_manifest.h), and only then swapped in by two renames:
// checkpoint/ becomes checkpoint.previous/ and checkpoint.new/ becomes
// checkpoint/. A kill or a failed write at any moment leaves the earlier
// complete checkpoint in place; a restart verifies the manifest before it
// reads anything.
#include "solver/cosserat_solver.h"

#include "common/archive_io.h"
#include "common/collective_output.h"
#include "common/file_manifest.h"
#include "common/input_error.h"
#include "common/parameter_file.h"
#include "common/run_directory.h"

#include <deal.II/distributed/cell_data_transfer.h>
#include <deal.II/distributed/cell_data_transfer.templates.h>
#include <deal.II/distributed/solution_transfer.h>

#include <cmath>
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
// law declares (material::serialize); 4: a manifest of the files with their
// sizes and checksums; 5: the postprocessors and hooks keep their own state
// in the programme archive
const char* magic = "cosserat checkpoint 5";
const char* manifest_format = "cosserat checkpoint format 5";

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

namespace
{
/// The step of the checkpoint in @p folder from its info.txt, or "".
std::string step_of(const std::string& folder)
{
  std::ifstream in(folder + "/info.txt");
  std::string word, step;
  in >> word >> step;
  return word == "step" ? step : "";
}
} // namespace

CheckpointInfo read_checkpoint_info(const std::string& run_directory, bool previous)
{
  std::error_code ec;
  const std::string where = "--restart " + run_directory;
  if (!fs::is_directory(run_directory, ec))
    throw InputError(where + ": no such directory");
  const std::string current = run_directory + "/" + checkpoint_folders::current,
                    next = run_directory + "/" + checkpoint_folders::next,
                    earlier = run_directory + "/" + checkpoint_folders::previous;
  std::string folder = previous ? earlier : current;
  // a kill between the two renames of a swap leaves no checkpoint/, but a
  // complete checkpoint.new/ (its manifest is written last)
  if (!previous && !fs::exists(current, ec))
    folder = check_manifest(next, manifest_format).empty() ? next : earlier;
  if (!fs::exists(folder + "/state.bin", ec) && !fs::exists(folder + "/" + manifest_file))
    throw InputError(
        where + (previous ? ": the directory holds no earlier checkpoint (no " +
                                std::string(checkpoint_folders::previous) + "/)"
                          : std::string(": the directory holds no checkpoint (no "
                                        "checkpoint/state.bin); checkpoints are written "
                                        "every 'Output/Checkpoint every steps' steps or "
                                        "'Output/Checkpoint every minutes', and on "
                                        "SIGINT/SIGTERM")));
  // every file is checked before any is used
  const std::string problem = check_manifest(folder, manifest_format);
  if (!problem.empty())
  {
    std::string hint;
    if (!previous && folder != earlier &&
        check_manifest(earlier, manifest_format).empty())
      hint = "; the earlier checkpoint " + earlier + " (step " + step_of(earlier) +
             ") is intact: add --previous-checkpoint to continue from it";
    throw InputError(where + ": the checkpoint cannot be used: " + problem + hint);
  }
  CheckpointInfo info;
  info.folder = folder;
  std::ifstream in(folder + "/state.bin", std::ios::binary);
  try
  {
    read_header(in, info);
  }
  catch (const std::exception& e)
  {
    throw InputError(where + ": cannot read " + folder + "/state.bin (" + e.what() + ")");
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
  current_step_ = info.step;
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
                                      unsigned int step, const std::string& programme)
{
  TimerOutput::Scope t(timer, "checkpoint");
  programme_archive = programme;
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  const std::string dir = settings.output.directory;
  const std::string next = dir + "/" + checkpoint_folders::next,
                    current = dir + "/" + checkpoint_folders::current,
                    earlier = dir + "/" + checkpoint_folders::previous;
  // p4est aborts the process when it cannot write its file: make sure first
  // that the files fit (disk space, file-size limit)
  collective_output(
      comm,
      [&]()
      {
        if (!root)
          return;
        std::error_code ec;
        fs::remove_all(next, ec);
        fs::create_directories(next, ec);
        if (ec)
          throw OutputError("cannot create '" + next + "': " + ec.message());
        const double cells = triangulation_.n_global_active_cells();
        const double q = std::pow(fe.degree + 1, 2);
        // doubles per point: stresses, void ratio, accumulated strain, count
        // and the largest number of internal variables of the laws in use
        std::size_t n_internal = 0;
        for (const auto& law : settings.laws)
          n_internal = std::max(n_internal, law->internal_variables().size());
        const double state_size = material::n_generalized + 3 + n_internal;
        const double largest = cells * std::max(2.0 * fe.n_dofs_per_cell() * 8 + 64,
                                                q * state_size * 8 + 64);
        try
        {
          check_room(next, std::uint64_t(1.25 * largest + 65536),
                     std::uint64_t(2.5 * largest + 1e6), "the checkpoint");
        }
        catch (...)
        {
          fs::remove_all(next, ec); // the earlier checkpoint stays
          throw;
        }
      });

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
        material::serialize(p->committed, v);
    }
  parallel::distributed::CellDataTransfer<2, 2, CellStates> cell_data(triangulation_,
                                                                      true);
  cell_data.prepare_for_serialization(states);
  std::string failure;
  try
  {
    triangulation_.save(next + "/mesh");
  }
  catch (const std::exception& e)
  {
    failure =
        "cannot write the checkpoint's mesh into '" + next + "': " + deal_ii_message(e);
  }
  MPI_Barrier(comm);
  if (root && failure.empty())
    try
    {
      write_file_atomically(next + "/state.bin",
                            checkpoint_archive(used_parameters, step));
      std::ostringstream info;
      info << "step " << step << "\nload factor " << lambda_committed << "\n"
           << problem_.progress_text(lambda_committed) << "\nranks "
           << Utilities::MPI::n_mpi_processes(comm) << "\n";
      write_file_atomically(next + "/info.txt", info.str());
      // what is on disk now, read back: the manifest is the last file, so a
      // folder with a manifest is complete
      write_manifest(next, manifest_format);
      const std::string check = check_manifest(next, manifest_format);
      if (!check.empty())
        throw OutputError("the checkpoint read back differs: " + check);
      std::error_code ec;
      fs::remove_all(earlier, ec);
      if (fs::exists(current))
        rename_durably(current, earlier);
      rename_durably(next, current);
    }
    catch (const std::exception& e)
    {
      failure = e.what();
    }
  if (root && !failure.empty())
  {
    std::error_code ec;
    fs::remove_all(next, ec); // the earlier checkpoint stays
  }
  throw_if_any_failed(comm, failure);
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
