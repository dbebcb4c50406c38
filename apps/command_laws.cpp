// `mhbs hydrate` (Eq 5 and stability) and `mhbs surrogate` (Eqs 12/14/16 and the
// σw-only forms 8/10a/10b) at one state.
#include "apps/command_laws.h"

#include "fit/state_parameters.h"
#include "micro/hydrate_properties.h"

namespace mhbs::app
{
  void declare_hydrate(ParameterSet &prm) { fit::declare_hydrate_state_parameters(prm); }

  nlohmann::json run_hydrate(const ParameterSet &prm, RunContext &)
  {
    const micro::HydrateState s = fit::read_hydrate_state(prm);
    const auto                h = micro::checked_hydrate_properties(s);
    return {{"sigma_w", s.sigma_w},
            {"T", s.T},
            {"rho", s.rho},
            {"E_MH", h.E},
            {"sigma_c", h.sigma_c},
            {"sigma_t", h.sigma_t},
            {"P_eq", micro::phase_equilibrium_pressure(s.T)},
            {"units", {{"E_MH", "Pa"}, {"sigma_c", "Pa"}, {"sigma_t", "Pa"}, {"P_eq", "Pa"}}}};
  }

  void declare_surrogate(ParameterSet &prm)
  {
    fit::declare_state_parameters(prm);
    fit::declare_law_constants(prm);
  }

  nlohmann::json run_surrogate(const ParameterSet &prm, RunContext &)
  {
    const fit::MacroState        s = fit::read_state(prm);
    const fit::MacroLawConstants k = fit::read_law_constants(prm);
    const auto                   m = fit::surrogate_parameters(s, k);
    return {{"E50", m.E50},
            {"c", m.c},
            {"phi", m.phi},
            {"E50_eq8", fit::checked_law(fit::law("eq8"), s, k)},
            {"c_eq10a", fit::checked_law(fit::law("eq10a"), s, k)},
            {"phi_eq10b", fit::checked_law(fit::law("eq10b"), s, k)},
            {"state",
             {{"sigma_w", s.hydrate.sigma_w},
              {"T", s.hydrate.T},
              {"rho", s.hydrate.rho},
              {"S_MH", s.S_MH},
              {"sigma3", s.sigma3}}},
            {"units", {{"E50", "Pa"}, {"c", "Pa"}, {"phi", "deg"}}}};
  }
} // namespace mhbs::app
