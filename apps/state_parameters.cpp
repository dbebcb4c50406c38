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
        {"t0", &fit::MacroLawConstants::t0,
         "the E50 transition law (not the paper's) [Pa]: sand modulus t0 + t1 sigma3'"},
        {"t1", &fit::MacroLawConstants::t1, "the E50 transition law [-]: t1 sigma3', given (not fitted)"},
        {"t2", &fit::MacroLawConstants::t2, "the E50 transition law: bonded modulus t2 E_MH (S - S0)^t3"},
        {"t3", &fit::MacroLawConstants::t3, "the E50 transition law"},
        {"t4", &fit::MacroLawConstants::t4, "the E50 transition law: sigma* = t4 sigma_tMH (S - S0)^t5"},
        {"t5", &fit::MacroLawConstants::t5, "the E50 transition law"},
        {"t6", &fit::MacroLawConstants::t6,
         "the E50 transition law: sharpness of 1 / (1 + (sigma3'/sigma*)^t6), given (fit/free = t6 fits it)"},
        {"f0", &fit::MacroLawConstants::f0,
         "the linear phi law (not the paper's) [deg]: f0 - f1 (S - S0) - f2 sigma_tMH/pa"},
        {"f1", &fit::MacroLawConstants::f1, "the linear phi law [deg]"},
        {"f2", &fit::MacroLawConstants::f2, "the linear phi law [deg]"},
        {"g1", &fit::MacroLawConstants::g1,
         "the linear c law (not the paper's): pa (g1 sigma_tMH/pa + g2 + g4 (S - S0)) (S - S0)^g3"},
        {"g2", &fit::MacroLawConstants::g2, "the linear c law"},
        {"g3", &fit::MacroLawConstants::g3, "the linear c law"},
        {"g4", &fit::MacroLawConstants::g4, "the linear c law"},
        {"h0", &fit::MacroLawConstants::h0,
         "the phi decay law (not the paper's) [deg]: h0 + (h4 - h0) exp(-max(0, sigma_tMH/pa - h2) (S - S0)^h3 / h1)"},
        {"h1", &fit::MacroLawConstants::h1, "the phi decay law"},
        {"h2", &fit::MacroLawConstants::h2, "the phi decay law: sigma_tMH/pa below which phi is the host's"},
        {"h3", &fit::MacroLawConstants::h3, "the phi decay law"},
        {"h4", &fit::MacroLawConstants::h4, "the phi decay law [deg]: the host sand's angle, given (not fitted)"},
    };

    const std::pair<const char *, const char *> law_choices[] = {
        {"laws/E50_law", "E50"}, {"laws/c_law", "c"}, {"laws/phi_law", "phi"}};
    std::string fit::MacroLawConstants::*law_member(const std::string &key)
    {
      return key == "laws/E50_law" ? &fit::MacroLawConstants::E50_law
             : key == "laws/c_law" ? &fit::MacroLawConstants::c_law
                                   : &fit::MacroLawConstants::phi_law;
    }
  } // namespace

  void declare_law_constants(ParameterSet &prm)
  {
    std::string names, doc;
    for (const auto &p : fit::law_presets())
      {
        names += (names.empty() ? "" : "|") + std::string(p.name);
        doc += std::string(doc.empty() ? "" : "; ") + p.name + ": " + p.description;
      }
    prm.declare_choice("laws/preset", "paper", names,
                       "the constants of the macroscopic laws (" + doc +
                           "); a laws/<constant> given too overrides "
                           "the preset's value");
    // The surrogate's law per quantity: any law of that quantity.
    for (const auto &[key, quantity] : law_choices)
      {
        std::string options;
        for (const auto &l : fit::laws())
          if (l.quantity == std::string(quantity))
            options += (options.empty() ? "" : "|") + std::string(l.key);
        prm.declare_choice(key, fit::MacroLawConstants{}.*(law_member(key)), options,
                           std::string("the law that gives the surrogate's ") + quantity +
                               " (default: laws/preset's; printed: the paper's)");
      }
    const fit::MacroLawConstants paper;
    for (const auto &c : law_constants)
      prm.declare_real(std::string("laws/") + c.name, paper.*c.member, "-",
                       c.member == &fit::MacroLawConstants::S_MH0 ? RealRange::closed(0.0, 1.0) : RealRange{},
                       std::string("constant of ") + c.doc + " (default: laws/preset's; printed: the paper's)");
  }

  fit::MacroLawConstants read_law_constants(const ParameterSet &prm)
  {
    fit::MacroLawConstants k;
    for (const auto &p : fit::law_presets())
      if (prm.string("laws/preset") == p.name)
        k = p.constants;
    for (const auto &c : law_constants)
      if (prm.given(std::string("laws/") + c.name))
        k.*c.member = prm.real(std::string("laws/") + c.name);
    for (const auto &[key, quantity] : law_choices)
      if (prm.given(key))
        k.*(law_member(key)) = prm.string(key);
    return k;
  }
} // namespace mhbs::app
