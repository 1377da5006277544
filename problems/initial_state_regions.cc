// Initial-state source 'regions': rectangles and inclined layers, each with
// its own void ratio, on the background 'Value' (problems/initial_state.h;
// the loose layer of seed section 6.3).
#include "common/input_error.h"
#include "common/text.h"
#include "problems/initial_state.h"

#include <deal.II/base/patterns.h>

#include <cmath>
#include <sstream>

namespace cosserat::problems
{
namespace
{
struct Region
{
  bool layer = false;
  double a[4] = {0, 0, 0, 0}; ///< rectangle x0 y0 x1 y1, or layer points x1 y1 x2 y2
  double thickness = 0;
  double value = 0;
  bool contains(const dealii::Point<2>& x) const
  {
    if (!layer)
      return x[0] >= a[0] && x[0] <= a[2] && x[1] >= a[1] && x[1] <= a[3];
    const double dx = a[2] - a[0], dy = a[3] - a[1];
    const double distance =
        std::abs(dy * (x[0] - a[0]) - dx * (x[1] - a[1])) / std::hypot(dx, dy);
    return distance <= 0.5 * thickness;
  }
};

/// Region @p k of the entry, from its text 'rectangle x0 y0 x1 y1 e' or
/// 'layer x1 y1 x2 y2 t e'; throws InputError naming @p origin.
Region parse_region(const std::string& item, const std::string& origin)
{
  std::istringstream in(item);
  std::string word;
  in >> word;
  std::vector<double> numbers;
  std::string token;
  bool ok = true;
  while (in >> token)
  {
    double x = 0;
    ok = ok && parse_number(token, x);
    numbers.push_back(x);
  }
  Region r;
  if (word == "rectangle" && ok && numbers.size() == 5)
  {
    std::copy(numbers.begin(), numbers.begin() + 4, r.a);
    r.value = numbers[4];
    if (!(r.a[2] > r.a[0] && r.a[3] > r.a[1]))
      throw InputError(origin + ": the corners must satisfy x1 > x0 and y1 > y0");
  }
  else if (word == "layer" && ok && numbers.size() == 6)
  {
    r.layer = true;
    std::copy(numbers.begin(), numbers.begin() + 4, r.a);
    r.thickness = numbers[4];
    r.value = numbers[5];
    if (std::hypot(r.a[2] - r.a[0], r.a[3] - r.a[1]) <= 0 || !(r.thickness > 0))
      throw InputError(origin +
                       ": a layer needs two distinct points and a thickness > 0");
  }
  else
    throw InputError(origin +
                     ": expected 'rectangle x0 y0 x1 y1 e' or 'layer x1 y1 x2 y2 "
                     "thickness e' with finite numbers");
  if (!(r.value > 0))
    throw InputError(origin + ": the void ratio must be > 0");
  return r;
}

class Regions : public InitialStateSource
{
public:
  Regions(double background, std::vector<Region> regions,
          std::vector<InitialValueSample> samples)
      : background(background), regions(std::move(regions)), samples(std::move(samples))
  {
  }
  InitialValues initial_state(const dealii::Point<2>& x, unsigned int) const override
  {
    double e = background;
    for (const auto& r : regions) // later regions on top of earlier ones
      if (r.contains(x))
        e = r.value;
    return {e};
  }
  std::vector<InitialValueSample> defining_values() const override { return samples; }
  bool sets_void_ratio_everywhere() const override { return true; }

private:
  double background;
  std::vector<Region> regions;
  std::vector<InitialValueSample> samples;
};
} // namespace
} // namespace cosserat::problems

COSSERAT_REGISTER_INITIAL_STATE(
    regions,
    {"regions", "the Value below with the Regions on top",
     [](dealii::ParameterHandler& prm)
     {
       prm.declare_entry(
           "Regions", "", dealii::Patterns::Anything(),
           "Regions with their own e0, separated by ';', later ones on top of earlier "
           "ones: 'rectangle x0 y0 x1 y1 e' (corners [mm]) or 'layer x1 y1 x2 y2 t e' "
           "(the "
           "points within t/2 of the straight line through (x1, y1) and (x2, y2) [mm]). "
           "Example: 'layer 0 60 39.5 80 6 0.72'.");
     },
     [](dealii::ParameterHandler& prm, const cosserat::problems::InitialStateContext& c)
     {
       using namespace cosserat;
       using namespace cosserat::problems;
       const std::string s = c.section + "/";
       const double background = prm.get_double("Value");
       require_positive(s + "Value", background);
       std::vector<Region> regions;
       std::vector<InitialValueSample> samples = {
           {dealii::Point<2>(), background, "entry '" + s + "Value'"}};
       unsigned int k = 0;
       for (const auto& item : split(prm.get("Regions"), ';'))
       {
         if (item.empty())
           continue;
         ++k;
         const std::string origin =
             "entry '" + s + "Regions', region " + std::to_string(k) + " '" + item + "'";
         const Region r = parse_region(item, origin);
         samples.push_back(
             {dealii::Point<2>(0.5 * (r.a[0] + r.a[2]), 0.5 * (r.a[1] + r.a[3])), r.value,
              origin});
         regions.push_back(r);
       }
       if (regions.empty())
         throw_bad_entry(
             s + "Regions", prm.get("Regions"),
             "at least one 'rectangle ...' or 'layer ...' when Type = regions");
       return std::make_unique<Regions>(background, std::move(regions),
                                        std::move(samples));
     }})
