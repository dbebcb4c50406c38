// Parameters shared by several commands: the state (section `state`) and the
// constants of the macroscopic laws (section `laws`, the paper's preset by default,
// or a fitted surrogate.prm).
#pragma once

#include "apps/parameter_set.h"
#include "fit/macroscopic_laws.h"

namespace mhbs::app
{
  /// state/sigma_w, state/T, state/rho.
  void                declare_hydrate_state_parameters(ParameterSet &prm);
  micro::HydrateState read_hydrate_state(const ParameterSet &prm);
  /// The hydrate state plus state/S_MH and (unless a model derives it) state/sigma3.
  void            declare_state_parameters(ParameterSet &prm, bool with_sigma3 = true);
  fit::MacroState read_state(const ParameterSet &prm, bool with_sigma3 = true);

  void                   declare_law_constants(ParameterSet &prm);
  fit::MacroLawConstants read_law_constants(const ParameterSet &prm);
} // namespace mhbs::app
