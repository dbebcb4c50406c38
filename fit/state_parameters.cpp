#include "fit/state_parameters.h"

namespace mhbs::fit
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
    for (const auto &c : fit::law_constants())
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
    for (const auto &c : fit::law_constants())
      if (prm.given(std::string("laws/") + c.name))
        k.*c.member = prm.real(std::string("laws/") + c.name);
    for (const auto &[key, quantity] : law_choices)
      if (prm.given(key))
        k.*(law_member(key)) = prm.string(key);
    return k;
  }

  void read_bonded_sample(const ParameterSet &prm, const BondedSampleKeys &keys, micro::BondedSampleSpec &b)
  {
    b.sample.particles      = static_cast<std::size_t>(prm.integer(keys.particles));
    b.sample.seed           = static_cast<std::uint64_t>(prm.integer(keys.seed));
    b.sample.porosity       = prm.real(keys.porosity);
    b.contact.kn            = prm.real(keys.kn);
    b.contact.ks            = prm.real(keys.ks);
    b.contact.mu            = prm.real(keys.mu);
    b.damping               = prm.real(keys.damping);
    b.sigma_consolidation   = prm.real(keys.sigma_consolidation);
    b.bond_stiffness_factor = prm.real(keys.stiffness_factor);
  }
} // namespace mhbs::fit
