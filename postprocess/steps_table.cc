// "steps table": steps.csv, the solver's statistics of every converged step,
// the same for every run of the same input on the same number of ranks, and
// timings.csv, the wall time of every step.
#include "common/archive_io.h"
#include "common/run_directory.h"
#include "postprocess/postprocessor.h"

#include <deal.II/base/mpi.h>

#include <iomanip>
#include <sstream>

namespace cosserat::postprocess
{
namespace
{
class StepsTable : public Postprocessor
{
public:
  void initialize(const SimulationView&) override
  {
    text = "step,lambda,control,increment,newton_iterations,line_search_halvings,"
           "linear_iterations,force_residual,moment_residual,cutbacks,"
           "failed_iterations,unreliable_points\n";
    timings = "step,wall_time\n";
  }

  void resume(const SimulationView& view) override { write(view); }

  void execute(const SimulationView& view, Messages&) override
  {
    const StepStatistics& s = view.statistics();
    if (s.step == 0)
    {
      write(view);
      return;
    }
    std::ostringstream line;
    line << std::setprecision(8) << s.step << "," << s.lambda << ","
         << (s.path_control ? "arc_length" : "displacement") << "," << s.increment << ","
         << s.newton_iterations << "," << s.line_search_halvings << ","
         << s.linear_iterations << "," << s.force_residual << "," << s.moment_residual
         << "," << s.cutbacks << "," << s.failed_iterations << "," << s.unreliable_points
         << "\n";
    text += line.str();
    std::ostringstream time;
    time << s.step << "," << std::setprecision(4) << s.wall_time << "\n";
    timings += time.str();
    write(view);
  }

  std::vector<std::string> files() const override { return {"steps.csv", "timings.csv"}; }

  void save(std::ostream& out) const override
  {
    binary::put(out, text);
    binary::put(out, timings);
  }
  void load(std::istream& in) override
  {
    binary::get(in, text);
    binary::get(in, timings);
  }

private:
  void write(const SimulationView& view) const
  {
    if (dealii::Utilities::MPI::this_mpi_process(view.mpi_communicator()) != 0)
      return;
    write_file_atomically(view.output_directory() + "/steps.csv", text);
    write_file_atomically(view.output_directory() + "/timings.csv", timings);
  }

  std::string text, timings;
};
} // namespace
} // namespace cosserat::postprocess

COSSERAT_REGISTER_POSTPROCESSOR(
    steps_table,
    {"steps table",
     "steps.csv, per converged step: load factor, kind of control, increment, Newton "
     "and Krylov iterations, line-search halvings, residuals, cutbacks and the Newton "
     "iterations of the failed attempts, unreliable material points; and timings.csv, "
     "the wall time of every step with its failed attempts",
     nullptr, [] { return std::make_unique<cosserat::postprocess::StepsTable>(); }})
