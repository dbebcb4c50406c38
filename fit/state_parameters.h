// Parameters shared by several commands and material models: the state (section
// `state`), the constants of the macroscopic laws (section `laws`, the paper's
// preset by default, or a fitted surrogate.prm) and the bonded-sample fields.
#pragma once

#include "micro/bonded_sample.h"

#include "fit/macroscopic_laws.h"
#include "micro/parameter_set.h"

namespace mhbs::fit
{
  /// state/sigma_w, state/T, state/rho.
  void                declare_hydrate_state_parameters(ParameterSet &prm);
  micro::HydrateState read_hydrate_state(const ParameterSet &prm);
  /// The hydrate state plus state/S_MH and (unless a model derives it) state/sigma3.
  void            declare_state_parameters(ParameterSet &prm, bool with_sigma3 = true);
  fit::MacroState read_state(const ParameterSet &prm, bool with_sigma3 = true);

  void declare_law_constants(ParameterSet &prm);

  /// Where a command keeps the fields a biaxial sample and an RVE share.
  struct BondedSampleKeys
  {
    const char *particles, *seed, *porosity, *kn, *ks, *mu, *damping, *sigma_consolidation, *stiffness_factor;
  };
  inline constexpr BondedSampleKeys biaxial_sample_keys{
      "sample/particles", "sample/seed",     "sample/porosity",          "contact/kn",           "contact/ks",
      "contact/mu",       "contact/damping", "test/sigma_consolidation", "bond/stiffness_factor"};
  inline constexpr BondedSampleKeys rve_sample_keys{"rve/particles",
                                                    "rve/seed",
                                                    "rve/porosity",
                                                    "rve/kn",
                                                    "rve/ks",
                                                    "rve/mu",
                                                    "rve/damping",
                                                    "rve/sigma_consolidation",
                                                    "rve/bond_stiffness_factor"};
  /// The one reader of those shared fields (sample, grain contact, bonding pressure, bond stiffness factor).
  void read_bonded_sample(const ParameterSet &prm, const BondedSampleKeys &keys, micro::BondedSampleSpec &b);
  fit::MacroLawConstants read_law_constants(const ParameterSet &prm);
} // namespace mhbs::fit
