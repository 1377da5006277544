#include "solver/tie_constraints.h"

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values_extractors.h>

namespace cosserat::solver
{
using namespace dealii;

IndexSet tied_dofs(const DoFHandler<2>& dof_handler, const FESystem<2>& fe,
                   const problems::TieCondition& tie)
{
  return DoFTools::extract_boundary_dofs(
      dof_handler, fe.component_mask(FEValuesExtractors::Scalar(tie.component)),
      {tie.boundary_id});
}

types::global_dof_index tie_master(const DoFHandler<2>& dof_handler,
                                   const FESystem<2>& fe,
                                   const problems::TieCondition& tie, MPI_Comm comm)
{
  const IndexSet dofs = tied_dofs(dof_handler, fe, tie);
  const types::global_dof_index first =
      dofs.n_elements() ? *dofs.begin() : numbers::invalid_dof_index;
  return Utilities::MPI::min(first, comm);
}

void add_tie_masters(const DoFHandler<2>& dof_handler, const FESystem<2>& fe,
                     const std::vector<problems::TieCondition>& ties, MPI_Comm comm,
                     IndexSet& locally_relevant)
{
  for (const auto& tie : ties)
  {
    const auto master = tie_master(dof_handler, fe, tie, comm);
    if (master != numbers::invalid_dof_index)
      locally_relevant.add_index(master);
  }
  locally_relevant.compress();
}
} // namespace cosserat::solver
