// "fields": nodal (u1, u2, omega) and cell averages of the quadrature-point
// quantities as pvtu pieces indexed by solution.pvd, every `Every` steps, at
// the initial state and at the last converged step.
#include "common/archive_io.h"
#include "common/collective_output.h"
#include "common/run_directory.h"
#include "postprocess/postprocessor.h"

#include <deal.II/base/patterns.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <sstream>

namespace cosserat::postprocess
{
using namespace dealii;

namespace
{
class Fields : public Postprocessor
{
public:
  void parse_parameters(ParameterHandler& prm) override
  {
    every = prm.get_integer("Every");
  }

  void resume(const SimulationView& view) override
  {
    // the fields of steps after the checkpoint that a killed run left: the
    // restarted run writes its own
    if (Utilities::MPI::this_mpi_process(view.mpi_communicator()) != 0)
      return;
    namespace fs = std::filesystem;
    const std::regex numbered("solution_([0-9]+)[.].*");
    std::error_code ec;
    for (const auto& item : fs::directory_iterator(view.output_directory(), ec))
    {
      std::smatch m;
      const std::string name = item.path().filename().string();
      if (std::regex_match(name, m, numbered) &&
          std::stoul(m[1].str()) > view.statistics().step)
        fs::remove(item.path(), ec);
    }
  }

  void execute(const SimulationView& view, Messages& messages) override
  {
    const unsigned int step = view.statistics().step;
    current = false;
    if (step == 0 || (every > 0 && step % every == 0))
      write(view, messages);
  }

  void finalize(const SimulationView& view, bool, Messages& messages) override
  {
    if (!current)
      write(view, messages);
  }

  std::vector<std::string> files() const override
  {
    return {"solution.pvd (open in ParaView; its time is the load factor)"};
  }

  void save(std::ostream& out) const override
  {
    using binary::put;
    put(out, std::uint64_t(records.size()));
    for (const auto& [time, name] : records)
    {
      put(out, time);
      put(out, name);
    }
    put(out, current);
    put(out, cell_fields);
  }

  void load(std::istream& in) override
  {
    using binary::get;
    std::uint64_t n = 0;
    get(in, n);
    records.resize(n);
    for (auto& [time, name] : records)
    {
      get(in, time);
      get(in, name);
    }
    get(in, current);
    get(in, cell_fields);
  }

private:
  void write(const SimulationView& view, const Messages& messages);

  unsigned int every = 5;
  std::vector<std::pair<double, std::string>> records;
  bool current = true;
  /// Names of the extra cell fields, kept so that every snapshot of a run
  /// has the same arrays (zero where a postprocessor gave none).
  std::vector<std::string> cell_fields;
};

void Fields::write(const SimulationView& view, const Messages& messages)
{
  const MPI_Comm comm = view.mpi_communicator();
  const auto& dof_handler = view.dof_handler();
  const auto& solution = view.solution();
  const unsigned int step = view.statistics().step;
  const double lambda = view.statistics().lambda;
  const std::string& dir = view.output_directory();
  DataOut<2> data_out;
  data_out.attach_dof_handler(dof_handler);
  std::vector<std::string> names = {"displacement", "displacement", "omega"};
  std::vector<DataComponentInterpretation::DataComponentInterpretation> kind = {
      DataComponentInterpretation::component_is_part_of_vector,
      DataComponentInterpretation::component_is_part_of_vector,
      DataComponentInterpretation::component_is_scalar};
  data_out.add_data_vector(solution, names, DataOut<2>::type_dof_data, kind);

  // cell averages of the quadrature-point quantities
  const unsigned int n_cells = view.triangulation().n_active_cells();
  enum Field
  {
    void_ratio = material::n_generalized,
    deviatoric_strain,
    continuum_rotation,
    relative_rotation,
    rank_field,
    level_field,
    n_fixed_fields
  };
  std::vector<std::string> cell_names(material::stress_component_names().begin(),
                                      material::stress_component_names().end());
  for (const char* name :
       {"void_ratio", "accumulated_deviatoric_strain", "continuum_rotation",
        "relative_rotation", "mpi_rank", "refinement_level"})
    cell_names.push_back(name);
  // the laws' own internal variables, one field per name over all materials
  // (zero in cells whose law does not have it)
  std::vector<std::vector<unsigned int>> internal_field(view.n_materials());
  for (unsigned int m = 0; m < view.n_materials(); ++m)
    for (const auto& v : view.law(m).internal_variables())
    {
      const auto at = std::find(cell_names.begin(), cell_names.end(), v.name);
      internal_field[m].push_back(at - cell_names.begin());
      if (at == cell_names.end())
        cell_names.push_back(v.name);
    }
  // the other postprocessors' fields of this step, and those of earlier steps
  for (const auto& f : messages.cell_fields)
    if (std::find(cell_fields.begin(), cell_fields.end(), f.first) == cell_fields.end())
      cell_fields.push_back(f.first);
  const unsigned int n_own = cell_names.size();
  for (const auto& name : cell_fields)
    cell_names.push_back(name);
  const unsigned int n_fields = cell_names.size();
  std::vector<Vector<float>> cell_data(n_fields, Vector<float>(n_cells));
  for (unsigned int k = 0; k < cell_fields.size(); ++k)
    for (const auto& f : messages.cell_fields)
      if (f.first == cell_fields[k] && f.second.size() == n_cells)
        cell_data[n_own + k] = f.second;

  const Quadrature<2>& quadrature = view.quadrature();
  FEValues<2> fe_values(dof_handler.get_fe(), quadrature,
                        update_values | update_gradients);
  std::vector<std::vector<Tensor<1, 2>>> grads(quadrature.size(),
                                               std::vector<Tensor<1, 2>>(3));
  std::vector<Vector<double>> values(quadrature.size(), Vector<double>(3));
  const float rank = Utilities::MPI::this_mpi_process(comm);
  for (const auto& cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const unsigned int index = cell->active_cell_index();
      fe_values.reinit(cell);
      fe_values.get_function_gradients(solution, grads);
      fe_values.get_function_values(solution, values);
      const auto data = view.point_history(cell);
      const double inv = 1.0 / data.size();
      for (unsigned int q = 0; q < data.size(); ++q)
      {
        const material::State& s = data[q]->committed;
        for (unsigned int i = 0; i < material::n_stress; ++i)
          cell_data[i][index] += inv * s.stress[i];
        for (unsigned int i = 0; i < material::n_couple; ++i)
          cell_data[material::n_stress + i][index] += inv * s.couple_stress[i];
        cell_data[void_ratio][index] += inv * s.void_ratio;
        cell_data[deviatoric_strain][index] += inv * s.accumulated_deviatoric_strain;
        const double continuum = 0.5 * (grads[q][1][0] - grads[q][0][1]);
        cell_data[continuum_rotation][index] += inv * continuum;
        cell_data[relative_rotation][index] += inv * (values[q][2] - continuum);
      }
      cell_data[rank_field][index] = rank;
      cell_data[level_field][index] = cell->level();
      const auto& fields = internal_field[cell->material_id()];
      for (unsigned int q = 0; q < data.size(); ++q)
        for (unsigned int k = 0; k < fields.size(); ++k)
          cell_data[fields[k]][index] += inv * data[q]->committed.internal[k];
    }
  for (unsigned int i = 0; i < n_fields; ++i)
    data_out.add_data_vector(cell_data[i], cell_names[i], DataOut<2>::type_cell_data);
  data_out.build_patches();
  // Every piece is complete (temporary name, rename) before rank 0 names it
  // in the pvtu, and the pvtu before the pvd names it.
  const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
  const std::string base = "solution_" + Utilities::int_to_string(step, 5);
  auto piece_name = [&](unsigned int r)
  {
    return base + "." +
           Utilities::int_to_string(r, Utilities::needed_digits(n_ranks - 1)) + ".vtu";
  };
  // a failed write on any rank stops every rank (collective_output)
  collective_output(comm,
                    [&]()
                    {
                      std::ostringstream piece;
                      data_out.write_vtu(piece);
                      write_file_atomically(
                          dir + "/" + piece_name(Utilities::MPI::this_mpi_process(comm)),
                          piece.str());
                    });
  collective_output(comm,
                    [&]()
                    {
                      if (Utilities::MPI::this_mpi_process(comm) != 0)
                        return;
                      std::vector<std::string> pieces;
                      for (unsigned int r = 0; r < n_ranks; ++r)
                        pieces.push_back(piece_name(r));
                      std::ostringstream pvtu;
                      data_out.write_pvtu_record(pvtu, pieces);
                      write_file_atomically(dir + "/" + base + ".pvtu", pvtu.str());
                      // the pvd time axis is the load factor
                      auto all = records;
                      all.emplace_back(lambda, base + ".pvtu");
                      std::ostringstream pvd;
                      DataOutBase::write_pvd_record(pvd, all);
                      write_file_atomically(dir + "/solution.pvd", pvd.str());
                    });
  records.emplace_back(lambda, base + ".pvtu");
  current = true;
}
} // namespace
} // namespace cosserat::postprocess

COSSERAT_REGISTER_POSTPROCESSOR(
    fields,
    {"fields",
     "solution.pvd with pvtu/vtu pieces: displacement and omega at the nodes, cell "
     "averages of the stresses, couple stresses, void ratio, accumulated deviatoric "
     "strain, continuum and relative rotation, the laws' internal variables, the MPI "
     "rank, the refinement level and the other postprocessors' cell fields; at the "
     "initial state, every 'Every' steps and at the last converged step",
     [](dealii::ParameterHandler& prm)
     {
       prm.declare_entry("Every", "5", dealii::Patterns::Integer(0),
                         "Write the fields every this many converged steps [-] (0: only "
                         "the initial and the last); the last converged step is always "
                         "written.");
     },
     [] { return std::make_unique<cosserat::postprocess::Fields>(); }, true})
