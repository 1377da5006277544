// "response plot": response.png from response.csv with the problem's figure.
#include "common/plot.h"
#include "postprocess/postprocessor.h"

namespace cosserat::postprocess
{
namespace
{
class ResponsePlot : public Postprocessor
{
public:
  std::string execute(const RunOutput& run) const override
  {
    if (!run.plots_wanted)
      return "";
    const plot::Figure figure = run.problem.response_figure();
    if (figure.empty())
      return "";
    const std::string& d = run.directory;
    return plot::draw(figure, d + "/response.csv", d + "/response.png",
                      d + "/response.gp");
  }
  std::vector<std::string> files(const RunOutput& run) const override
  {
    if (!run.plots_wanted || run.problem.response_figure().empty())
      return {};
    return {"response.png"};
  }
};
} // namespace
} // namespace cosserat::postprocess

COSSERAT_REGISTER_POSTPROCESSOR(
    response_plot,
    {"response plot",
     "response.png from response.csv with the problem's figure "
     "(gnuplot; the script is kept as response.gp)",
     [] { return std::make_unique<cosserat::postprocess::ResponsePlot>(); }})
