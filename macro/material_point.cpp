#include "macro/material_point.h"

#include "micro/input_error.h"

namespace mhbs::macro
{
  void MaterialPoint::check_state(const ModelState &state, std::size_t reals, std::size_t integers) const
  {
    if (state.model != model_name())
      throw InputError("checkpoint", "a " + state.model + " state",
                       std::string("allowed: a state of the model of this point, ") + model_name());
    if (state.reals.size() != reals || state.integers.size() != integers)
      throw InputError("checkpoint",
                       "a " + state.model + " state of " + std::to_string(state.reals.size()) + "+" +
                           std::to_string(state.integers.size()) + " numbers",
                       "allowed: " + std::to_string(reals) + "+" + std::to_string(integers) + " numbers");
  }
} // namespace mhbs::macro
