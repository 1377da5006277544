// Field output: nodal (u1, u2, omega) and cell averages of the
// quadrature-point quantities, as pvtu pieces indexed by one pvd file.
#include "solver/cosserat_solver.h"

#include "common/run_directory.h"
#include "solver/collective_output.h"

#include <algorithm>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/data_out.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace cosserat::solver
{
using namespace dealii;

void CosseratSolver::write_fields(unsigned int step, double lambda)
{
  TimerOutput::Scope t(timer, "output");
  const std::string dir = settings.output.directory;
  DataOut<2> data_out;
  data_out.attach_dof_handler(dof_handler);
  std::vector<std::string> names = {"displacement", "displacement", "omega"};
  std::vector<DataComponentInterpretation::DataComponentInterpretation> kind = {
      DataComponentInterpretation::component_is_part_of_vector,
      DataComponentInterpretation::component_is_part_of_vector,
      DataComponentInterpretation::component_is_scalar};
  data_out.add_data_vector(committed, names, DataOut<2>::type_dof_data, kind);

  // cell averages of the quadrature-point quantities
  const unsigned int n_cells = triangulation.n_active_cells();
  enum Field
  {
    void_ratio = material::n_generalized,
    deviatoric_strain,
    continuum_rotation,
    relative_rotation,
    rank_field,
    n_fixed_fields
  };
  std::vector<std::string> cell_names(material::stress_component_names().begin(),
                                      material::stress_component_names().end());
  for (const char* name : {"void_ratio", "accumulated_deviatoric_strain",
                           "continuum_rotation", "relative_rotation", "mpi_rank"})
    cell_names.push_back(name);
  // the laws' own internal variables, one field per name over all materials
  // (zero in cells whose law does not have it)
  std::vector<std::vector<unsigned int>> internal_field(settings.laws.size());
  for (unsigned int m = 0; m < settings.laws.size(); ++m)
    for (const auto& v : settings.laws[m]->internal_variables())
    {
      const auto at = std::find(cell_names.begin(), cell_names.end(), v.name);
      internal_field[m].push_back(at - cell_names.begin());
      if (at == cell_names.end())
        cell_names.push_back(v.name);
    }
  const unsigned int n_fields = cell_names.size();
  std::vector<Vector<float>> cell_data(n_fields, Vector<float>(n_cells));
  const QGauss<2> quadrature(fe.degree + 1);
  FEValues<2> fe_values(fe, quadrature, update_values | update_gradients);
  std::vector<std::vector<Tensor<1, 2>>> grads(quadrature.size(),
                                               std::vector<Tensor<1, 2>>(3));
  std::vector<Vector<double>> values(quadrature.size(), Vector<double>(3));
  const float rank = Utilities::MPI::this_mpi_process(comm);
  for (const auto& cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
    {
      const unsigned int index = cell->active_cell_index();
      fe_values.reinit(cell);
      fe_values.get_function_gradients(committed, grads);
      fe_values.get_function_values(committed, values);
      const auto data = history.get_data(cell);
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
                      auto records = pvd_records;
                      records.emplace_back(lambda, base + ".pvtu");
                      std::ostringstream pvd;
                      DataOutBase::write_pvd_record(pvd, records);
                      write_file_atomically(dir + "/solution.pvd", pvd.str());
                    });
  pvd_records.emplace_back(lambda, base + ".pvtu");
  write_profile(step);
}

void CosseratSolver::write_profile(unsigned int step)
{
  const problems::ProfileRequest request = problem.profile();
  if (!request.enabled)
    return;
  const auto rows = profile(request.boundary, request.coordinate);
  const bool root = Utilities::MPI::this_mpi_process(comm) == 0;
  const std::string dir = settings.output.directory;
  std::ostringstream name;
  name << "profile_" << std::setw(5) << std::setfill('0') << step << ".csv";
  std::ostringstream text;
  text << (request.coordinate == 0 ? "x" : "y") << ",u1,u2,omega\n"
       << std::setprecision(12);
  for (const auto& r : rows)
    text << r[0] << "," << r[1] << "," << r[2] << "," << r[3] << "\n";
  // profile.csv is always the latest complete profile
  collective_output(
      comm,
      [&]()
      {
        for (const std::string& file : {name.str(), std::string("profile.csv")})
          if (root)
            write_file_atomically(dir + "/" + file, text.str());
      });
}
} // namespace cosserat::solver
