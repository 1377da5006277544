// Initial-state source 'constant': one void ratio everywhere
// (problems/initial_state.h). Its entry 'Value' is also the background of
// 'regions'.
#include "common/input_error.h"
#include "problems/initial_state.h"

#include <deal.II/base/patterns.h>

namespace cosserat::problems
{
namespace
{
class ConstantVoidRatio : public InitialStateSource
{
public:
  ConstantVoidRatio(double value, std::string origin)
      : value(value), origin(std::move(origin))
  {
  }
  InitialValues initial_state(const dealii::Point<2>&, unsigned int) const override
  {
    return {value};
  }
  std::vector<InitialValueSample> defining_values() const override
  {
    return {{dealii::Point<2>(), value, origin}};
  }
  bool sets_void_ratio_everywhere() const override { return true; }

private:
  double value;
  std::string origin;
};
} // namespace
} // namespace cosserat::problems

COSSERAT_REGISTER_INITIAL_STATE(
    constant,
    {"constant", "the Value below everywhere",
     [](dealii::ParameterHandler& prm)
     {
       prm.declare_entry("Value", "0.6", dealii::Patterns::Double(),
                         "Void ratio e0 [-], > 0: everywhere ('constant') or outside the "
                         "regions ('regions').");
     },
     [](dealii::ParameterHandler& prm, const cosserat::problems::InitialStateContext& c)
     {
       const std::string entry = c.section + "/Value";
       const double value = prm.get_double("Value");
       cosserat::require_positive(entry, value);
       return std::make_unique<cosserat::problems::ConstantVoidRatio>(
           value, "entry '" + entry + "'");
     }})
