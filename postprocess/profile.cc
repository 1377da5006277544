// "profile": nodal values along the boundary the problem names, written with
// every field output as profile_NNNNN.csv and as profile.csv (the latest),
// profile.png at the end. Does nothing for problems without a profile.
#include "common/archive_io.h"
#include "common/plot.h"
#include "common/run_directory.h"
#include "postprocess/field_queries.h"
#include "postprocess/postprocessor.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/patterns.h>

#include <filesystem>
#include <iomanip>
#include <regex>
#include <sstream>

namespace cosserat::postprocess
{
namespace
{
class Profile : public Postprocessor
{
public:
  void parse_parameters(dealii::ParameterHandler& prm) override
  {
    every = prm.get_integer("Every");
  }

  void resume(const SimulationView& view) override
  {
    if (!view.problem().profile().enabled ||
        dealii::Utilities::MPI::this_mpi_process(view.mpi_communicator()) != 0)
      return;
    namespace fs = std::filesystem;
    const std::regex numbered("profile_([0-9]+)[.]csv");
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

  void execute(const SimulationView& view, Messages&) override
  {
    const unsigned int step = view.statistics().step;
    current = false;
    if (step == 0 || (every > 0 && step % every == 0))
      write(view);
  }

  void finalize(const SimulationView& view, bool interrupted, Messages& messages) override
  {
    if (!view.problem().profile().enabled)
      return;
    if (!current)
      write(view);
    figure = false;
    const plot::Figure f = view.problem().profile_figure();
    if (interrupted || !view.plots_wanted() || f.empty() ||
        dealii::Utilities::MPI::this_mpi_process(view.mpi_communicator()) != 0)
      return;
    const std::string& d = view.output_directory();
    const std::string m =
        plot::draw(f, d + "/profile.csv", d + "/profile.png", d + "/profile.gp");
    figure = true;
    if (!m.empty())
      messages.notes.push_back("profile: " + m);
  }

  std::vector<std::string> files() const override
  {
    if (!enabled)
      return {};
    if (figure)
      return {"profile.csv", "profile.png"};
    return {"profile.csv"};
  }

  void save(std::ostream& out) const override { binary::put(out, current); }
  void load(std::istream& in) override { binary::get(in, current); }

private:
  void write(const SimulationView& view)
  {
    current = true;
    const problems::ProfileRequest request = view.problem().profile();
    enabled = request.enabled;
    if (!request.enabled)
      return;
    const auto rows = boundary_profile(view, request.boundary, request.coordinate);
    if (dealii::Utilities::MPI::this_mpi_process(view.mpi_communicator()) != 0)
      return;
    std::ostringstream name;
    name << "profile_" << std::setw(5) << std::setfill('0') << view.statistics().step
         << ".csv";
    std::ostringstream text;
    text << (request.coordinate == 0 ? "x" : "y") << ",u1,u2,omega\n"
         << std::setprecision(12);
    for (const auto& r : rows)
      text << r[0] << "," << r[1] << "," << r[2] << "," << r[3] << "\n";
    // profile.csv is always the latest complete profile
    for (const std::string& file : {name.str(), std::string("profile.csv")})
      write_file_atomically(view.output_directory() + "/" + file, text.str());
  }

  unsigned int every = 5;
  bool current = true, enabled = false, figure = false;
};
} // namespace
} // namespace cosserat::postprocess

COSSERAT_REGISTER_POSTPROCESSOR(
    profile,
    {"profile",
     "for problems that ask for one (periodic shear): the nodal (u1, u2, omega) along "
     "a boundary as profile_NNNNN.csv at the initial state, every 'Every' steps and at "
     "the last step, profile.csv (the latest) and profile.png (gnuplot)",
     [](dealii::ParameterHandler& prm)
     {
       prm.declare_entry("Every", "5", dealii::Patterns::Integer(0),
                         "Write a profile every this many converged steps [-] (0: only "
                         "the initial and the last).");
     },
     [] { return std::make_unique<cosserat::postprocess::Profile>(); }})
