#include "apps/state_parameters.h"

namespace mhbs::app
{
  void declare_hydrate_state_parameters(ParameterSet &prm)
  {
    prm.declare_real("state/sigma_w", 10e6, "Pa", RealRange::positive(),
                     "pore-water pressure (backpressure) sigma_w; must exceed P_eq(T)");
    prm.declare_real("state/T", 1.0, "degC", RealRange::open(-273.15, 100.0), "temperature (T/T0 with T0 = 1 degC)");
    prm.declare_real("state/rho", 900.0, "kg/m^3", RealRange::positive(), "hydrate density");
  }

  void declare_state_parameters(ParameterSet &prm, bool with_sigma3)
  {
    declare_hydrate_state_parameters(prm);
    prm.declare_real("state/S_MH", 0.4, "-", RealRange::open(0.0, 1.0), "hydrate saturation; must exceed S_MH0");
    if (with_sigma3)
      prm.declare_real("state/sigma3", 1e6, "Pa", RealRange::non_negative(), "effective confining pressure sigma3'");
  }

  micro::HydrateState read_hydrate_state(const ParameterSet &prm)
  {
    micro::HydrateState h;
    h.sigma_w = prm.real("state/sigma_w");
    h.T       = prm.real("state/T");
    h.rho     = prm.real("state/rho");
    return h;
  }

  fit::MacroState read_state(const ParameterSet &prm, bool with_sigma3)
  {
    fit::MacroState s;
    s.hydrate = read_hydrate_state(prm);
    s.S_MH    = prm.real("state/S_MH");
    s.sigma3  = with_sigma3 ? prm.real("state/sigma3") : 0.0;
    return s;
  }

  namespace
  {
    // One table for declaring and reading: the name, a pointer to the member, the doc.
    struct LawConstant
    {
      const char *name;
      double fit::MacroLawConstants::*member;
      const char                     *doc;
    };
    const LawConstant law_constants[] = {
        {"S_MH0", &fit::MacroLawConstants::S_MH0, "threshold saturation of bonding"},
        {"A1", &fit::MacroLawConstants::A1, "Eq 8"},
        {"A2", &fit::MacroLawConstants::A2, "Eq 8"},
        {"A3", &fit::MacroLawConstants::A3, "Eq 8"},
        {"A4", &fit::MacroLawConstants::A4, "Eq 8"},
        {"B1", &fit::MacroLawConstants::B1, "Eq 10a"},
        {"B2", &fit::MacroLawConstants::B2, "Eq 10a"},
        {"B3", &fit::MacroLawConstants::B3, "Eq 10a"},
        {"C0", &fit::MacroLawConstants::C0, "Eq 10b [deg]"},
        {"C1", &fit::MacroLawConstants::C1, "Eq 10b [deg] (+0.14: the printed sign is a misprint)"},
        {"C2", &fit::MacroLawConstants::C2, "Eq 10b"},
        {"a1", &fit::MacroLawConstants::a1, "Eq 12"},
        {"a2", &fit::MacroLawConstants::a2, "Eq 12"},
        {"a3", &fit::MacroLawConstants::a3, "Eq 12"},
        {"b1", &fit::MacroLawConstants::b1, "Eq 14"},
        {"b2", &fit::MacroLawConstants::b2, "Eq 14"},
        {"phi_host", &fit::MacroLawConstants::phi_host, "Eq 16, host-sand friction angle [deg]"},
        {"c1", &fit::MacroLawConstants::c1, "Eq 16 [deg]"},
        {"c2", &fit::MacroLawConstants::c2, "Eq 16"},
    };
  } // namespace

  void declare_law_constants(ParameterSet &prm)
  {
    const fit::MacroLawConstants paper;
    for (const auto &c : law_constants)
      prm.declare_real(std::string("laws/") + c.name, paper.*c.member, "-",
                       c.member == &fit::MacroLawConstants::S_MH0 ? RealRange::closed(0.0, 1.0) : RealRange{},
                       std::string("constant of ") + c.doc + " (default: the paper's)");
  }

  fit::MacroLawConstants read_law_constants(const ParameterSet &prm)
  {
    fit::MacroLawConstants k;
    for (const auto &c : law_constants)
      k.*c.member = prm.real(std::string("laws/") + c.name);
    return k;
  }
} // namespace mhbs::app
