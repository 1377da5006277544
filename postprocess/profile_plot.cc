// "profile plot": profile.png from profile.csv for problems that ask for a
// profile along a boundary.
#include "common/plot.h"
#include "postprocess/postprocessor.h"

namespace cosserat::postprocess
{
namespace
{
class ProfilePlot : public Postprocessor
{
public:
  std::string execute(const RunOutput& run) const override
  {
    if (!wanted(run))
      return "";
    const std::string& d = run.directory;
    return plot::draw(run.problem.profile_figure(), d + "/profile.csv",
                      d + "/profile.png", d + "/profile.gp");
  }
  std::vector<std::string> files(const RunOutput& run) const override
  {
    return wanted(run) ? std::vector<std::string>{"profile.png"}
                       : std::vector<std::string>{};
  }

private:
  static bool wanted(const RunOutput& run)
  {
    return run.plots_wanted && run.problem.profile().enabled &&
           !run.problem.profile_figure().empty();
  }
};
} // namespace
} // namespace cosserat::postprocess

COSSERAT_REGISTER_POSTPROCESSOR(
    profile_plot, {"profile plot",
                   "profile.png from profile.csv when the problem writes a "
                   "profile (gnuplot; the script is kept as profile.gp)",
                   [] { return std::make_unique<cosserat::postprocess::ProfilePlot>(); }})
