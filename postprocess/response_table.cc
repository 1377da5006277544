// "response table": response.csv, one row of the problem's named measures
// per converged step, response.png at the end, and the summary's rows at the
// peak of the generalized load and at the last step.
#include "common/archive_io.h"
#include "common/plot.h"
#include "common/run_directory.h"
#include "postprocess/postprocessor.h"

#include <deal.II/base/mpi.h>

#include <iomanip>
#include <sstream>

namespace cosserat::postprocess
{
namespace
{
class ResponseTable : public Postprocessor
{
public:
  void initialize(const SimulationView& view) override
  {
    std::ostringstream header;
    header << "step";
    for (const auto& m : view.problem().measures())
      header << "," << m.name;
    header << ",control,path_measure\n";
    text = header.str();
  }

  void resume(const SimulationView& view) override { write(view); }

  void execute(const SimulationView& view, Messages&) override
  {
    const StepStatistics& s = view.statistics();
    std::vector<double> row = {double(s.step)};
    for (const double v : view.problem().measure(view.response()))
      row.push_back(v);
    std::ostringstream line;
    line << std::setprecision(10);
    for (std::size_t i = 0; i < row.size(); ++i)
      line << (i ? "," : "") << row[i];
    line << "," << (s.path_control ? 1 : 0) << "," << s.path_total << "\n";
    text += line.str();
    last_row = row;
    last_lambda = s.lambda;
    if (s.generalized_load > peak_load)
    {
      peak_load = s.generalized_load;
      peak_row = row;
      peak_lambda = s.lambda;
    }
    names = {"step"};
    for (const auto& m : view.problem().measures())
      names.push_back(m.name);
    peak_text = view.problem().progress_text(peak_lambda);
    write(view);
  }

  void finalize(const SimulationView& view, bool interrupted, Messages& messages) override
  {
    figure = false;
    if (interrupted || !view.plots_wanted() ||
        dealii::Utilities::MPI::this_mpi_process(view.mpi_communicator()) != 0)
      return;
    const plot::Figure f = view.problem().response_figure();
    if (f.empty())
      return;
    const std::string& d = view.output_directory();
    const std::string m =
        plot::draw(f, d + "/response.csv", d + "/response.png", d + "/response.gp");
    figure = true;
    if (!m.empty())
      messages.notes.push_back("response table: " + m);
  }

  std::vector<std::string> summary() const override
  {
    return {"peak of the generalized load at load " + number(peak_lambda) + " (" +
                peak_text + "): " + named(peak_row),
            "last step: " + named(last_row)};
  }

  std::vector<std::string> files() const override
  {
    if (figure)
      return {"response.csv", "response.png"};
    return {"response.csv"};
  }

  void save(std::ostream& out) const override
  {
    using binary::put;
    put(out, text);
    put(out, peak_load);
    put(out, peak_lambda);
    put(out, last_lambda);
    put(out, peak_row);
    put(out, last_row);
    put(out, names);
    put(out, peak_text);
  }

  void load(std::istream& in) override
  {
    using binary::get;
    get(in, text);
    get(in, peak_load);
    get(in, peak_lambda);
    get(in, last_lambda);
    get(in, peak_row);
    get(in, last_row);
    get(in, names);
    get(in, peak_text);
  }

private:
  void write(const SimulationView& view) const
  {
    if (dealii::Utilities::MPI::this_mpi_process(view.mpi_communicator()) == 0)
      write_file_atomically(view.output_directory() + "/response.csv", text);
  }

  static std::string number(double x)
  {
    std::ostringstream s;
    s << std::setprecision(6) << x;
    return s.str();
  }

  /// "name = value, ..." of a row.
  std::string named(const std::vector<double>& row) const
  {
    std::ostringstream s;
    s << std::setprecision(6);
    for (std::size_t i = 0; i < row.size() && i < names.size(); ++i)
      s << (i ? ", " : "") << names[i] << " = " << row[i];
    return s.str();
  }

  std::string text;
  double peak_load = -1e300, peak_lambda = 0, last_lambda = 0;
  std::vector<double> peak_row, last_row;
  std::vector<std::string> names;
  std::string peak_text;
  bool figure = false;
};
} // namespace
} // namespace cosserat::postprocess

COSSERAT_REGISTER_POSTPROCESSOR(
    response_table,
    {"response table",
     "response.csv, a row of the problem's named measures per converged step (with "
     "the kind of control and the accumulated path measure), and response.png at the "
     "end (gnuplot; the script is kept as response.gp)",
     nullptr, [] { return std::make_unique<cosserat::postprocess::ResponseTable>(); }})
