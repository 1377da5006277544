#pragma once
/**
 * @file
 * Ties (problems/problem.h, TieCondition): every DoF of one component on a
 * boundary follows one master DoF, e.g. the nodes of a rigid plate. The
 * master is the smallest such DoF over all ranks; it is coupled to DoFs of
 * every rank that holds part of the boundary, so it must be a ghost on all
 * of them (its row of the sparsity pattern, its value in distribute()).
 */

#include "problems/problem.h"

#include <deal.II/base/index_set.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>

#include <mpi.h>

#include <vector>

namespace cosserat::solver
{
/// The DoFs of the component of @p tie on its boundary that this rank sees
/// (locally relevant).
dealii::IndexSet tied_dofs(const dealii::DoFHandler<2>& dof_handler,
                           const dealii::FESystem<2>& fe,
                           const problems::TieCondition& tie);

/// The master DoF of @p tie (collective).
dealii::types::global_dof_index tie_master(const dealii::DoFHandler<2>& dof_handler,
                                           const dealii::FESystem<2>& fe,
                                           const problems::TieCondition& tie,
                                           MPI_Comm comm);

/// Add the master DoF of every tie to @p locally_relevant (collective).
void add_tie_masters(const dealii::DoFHandler<2>& dof_handler,
                     const dealii::FESystem<2>& fe,
                     const std::vector<problems::TieCondition>& ties, MPI_Comm comm,
                     dealii::IndexSet& locally_relevant);
} // namespace cosserat::solver
