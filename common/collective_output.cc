#include "common/collective_output.h"

#include "common/output_file.h"
#include "common/parameter_file.h"

#include <deal.II/base/mpi.h>

namespace cosserat
{
void throw_if_any_failed(MPI_Comm comm, const std::string& failure)
{
  const unsigned int rank = dealii::Utilities::MPI::this_mpi_process(comm);
  const unsigned int n = dealii::Utilities::MPI::n_mpi_processes(comm);
  const unsigned int first =
      dealii::Utilities::MPI::min(failure.empty() ? n : rank, comm);
  if (first == n)
    return;
  throw OutputError(dealii::Utilities::MPI::broadcast(comm, failure, first));
}

void collective_output(MPI_Comm comm, const std::function<void()>& write)
{
  std::string failure;
  try
  {
    write();
  }
  catch (const std::exception& e)
  {
    failure = deal_ii_message(e);
    if (failure.empty())
      failure = "an output could not be written";
  }
  throw_if_any_failed(comm, failure);
}
} // namespace cosserat
