// Initial-state source 'material': sets nothing, so every cell takes its
// material section's 'Initial void ratio' (problems/initial_state.h).
#include "problems/initial_state.h"

namespace cosserat::problems
{
namespace
{
class MaterialConstants : public InitialStateSource
{
public:
  InitialValues initial_state(const dealii::Point<2>&, unsigned int) const override
  {
    return {};
  }
  std::vector<InitialValueSample> defining_values() const override { return {}; }
  bool sets_void_ratio_everywhere() const override { return false; }
};
} // namespace
} // namespace cosserat::problems

COSSERAT_REGISTER_INITIAL_STATE(
    material,
    {"material", "each material section's 'Initial void ratio'", nullptr,
     [](dealii::ParameterHandler&, const cosserat::problems::InitialStateContext&)
     { return std::make_unique<cosserat::problems::MaterialConstants>(); }})
