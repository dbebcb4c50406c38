#include "fit/macroscopic_laws.h"

#include "micro/input_error.h"

#include <cmath>
#include <stdexcept>

namespace mhbs::fit
{
  using micro::constants::p_a;

  namespace
  {
    double excess_saturation(const MacroState &s, const MacroLawConstants &k) { return s.S_MH - k.S_MH0; }
  } // namespace

  double E50_eq8(const MacroState &s, const MacroLawConstants &k)
  {
    return p_a *
           (k.A1 * s.sigma3 / p_a + (k.A2 * s.hydrate.sigma_w / p_a + k.A3) * std::pow(excess_saturation(s, k), k.A4));
  }

  double cohesion_eq10a(const MacroState &s, const MacroLawConstants &k)
  {
    return p_a * (k.B1 * s.hydrate.sigma_w / p_a + k.B2) * std::pow(excess_saturation(s, k), k.B3);
  }

  double friction_angle_eq10b(const MacroState &s, const MacroLawConstants &k)
  {
    return k.C0 - k.C1 * std::pow(s.hydrate.sigma_w / p_a, k.C2);
  }

  double E50_eq12(const MacroState &s, const MacroLawConstants &k)
  {
    const double E_MH = micro::hydrate_properties_eq5(s.hydrate).E;
    return k.a1 * s.sigma3 + k.a2 * E_MH * std::pow(excess_saturation(s, k), k.a3);
  }

  double cohesion_eq14(const MacroState &s, const MacroLawConstants &k)
  {
    const double sigma_t = micro::hydrate_properties_eq5(s.hydrate).sigma_t;
    return k.b1 * sigma_t * std::pow(excess_saturation(s, k), k.b2);
  }

  double friction_angle_eq16(const MacroState &s, const MacroLawConstants &k)
  {
    const double sigma_t = micro::hydrate_properties_eq5(s.hydrate).sigma_t;
    return k.phi_host - k.c1 * std::pow(sigma_t / p_a, k.c2);
  }

  double E50_transition(const MacroState &s, const MacroLawConstants &k)
  {
    const micro::HydrateProperties h          = micro::hydrate_properties_eq5(s.hydrate);
    const double                   x          = excess_saturation(s, k);
    const double                   sigma_star = k.t4 * h.sigma_t * std::pow(x, k.t5);
    return k.t0 + k.t1 * s.sigma3 + k.t2 * h.E * std::pow(x, k.t3) / (1 + std::pow(s.sigma3 / sigma_star, k.t6));
  }

  double friction_angle_linear(const MacroState &s, const MacroLawConstants &k)
  {
    const double sigma_t = micro::hydrate_properties_eq5(s.hydrate).sigma_t;
    return k.f0 - k.f1 * excess_saturation(s, k) - k.f2 * sigma_t / p_a;
  }

  const std::vector<Law> &laws()
  {
    using K                             = MacroLawConstants;
    static const std::vector<Law> table = {
        {"eq8", "Eq 8", "E50", E50_eq8, {{"A1", &K::A1}, {"A2", &K::A2}, {"A3", &K::A3}, {"A4", &K::A4}}},
        {"eq10a", "Eq 10a", "c", cohesion_eq10a, {{"B1", &K::B1}, {"B2", &K::B2}, {"B3", &K::B3}}},
        {"eq10b", "Eq 10b", "phi", friction_angle_eq10b, {{"C0", &K::C0}, {"C1", &K::C1}, {"C2", &K::C2}}},
        {"eq12", "Eq 12", "E50", E50_eq12, {{"a1", &K::a1}, {"a2", &K::a2}, {"a3", &K::a3}}},
        {"eq14", "Eq 14", "c", cohesion_eq14, {{"b1", &K::b1}, {"b2", &K::b2}}},
        {"eq16", "Eq 16", "phi", friction_angle_eq16, {{"phi_host", &K::phi_host}, {"c1", &K::c1}, {"c2", &K::c2}}},
        {"E50_transition",
         "E50 transition law",
         "E50",
         E50_transition,
         // t6 is a shape constant, not fitted: σ3' = 1, 2, 3 MPa hardly resolve
         // the sharpness of the transition (README: R² against t6); t1 is given
         // too (free, it makes the sand's modulus fall with σ3').
         {{"t0", &K::t0}, {"t2", &K::t2}, {"t3", &K::t3}, {"t4", &K::t4}, {"t5", &K::t5}},
         false,
         {{"t1", &K::t1}, {"t6", &K::t6}}},
        {"phi_linear",
         "phi linear law",
         "phi",
         friction_angle_linear,
         {{"f0", &K::f0}, {"f1", &K::f1}, {"f2", &K::f2}},
         false},
    };
    return table;
  }

  const std::vector<LawPreset> &law_presets()
  {
    static const std::vector<LawPreset> presets = [] {
      std::vector<LawPreset> p;
      p.push_back({"paper", "the constants printed in the paper (Eqs 8-16)", MacroLawConstants{}});
      // `mhbs fit --set fit/table=fit/data/dem_campaign.csv`: the rate-converged
      // 2000-disk campaign of README "Campaign and fits" (its command, the data, the
      // standard errors). Test CampaignCli.DemCampaignPresetIsTheFitOfTheShippedCampaign
      // refits the table and compares every constant.
      MacroLawConstants k;
      // E50_transition: R^2 = 0.962 over 81 points (t1 = 0, t6 = 10 given)
      k.t0 = 460940461.0199135;
      k.t2 = 6.985722775490523;
      k.t3 = -0.2620773787231401;
      k.t4 = 0.5474050983997056;
      k.t5 = 0.3544877366125991;
      // eq10a: R^2 = 0.981 over 27 points
      k.B1 = 0.18300288504014445;
      k.B2 = -0.37982783004942888;
      k.B3 = 0.56749376788190087;
      // eq10b: R^2 = 0.519 over 27 points
      k.C0 = 24.458731448817733;
      k.C1 = 0.35155854680584286;
      k.C2 = 0.59745444772101941;
      // eq12: R^2 = 0.638 over 81 points
      k.a1 = -1360.8841870791541;
      k.a2 = 18.424124096126967;
      k.a3 = 0.066530166885780909;
      // eq14: R^2 = 0.939 over 27 points
      k.b1 = 0.32599192800413362;
      k.b2 = 0.58043051617248653;
      // eq16: R^2 = 0.519 over 27 points
      k.c1       = 1.5391285866849442;
      k.c2       = 0.45335443693124489;
      k.phi_host = 28.877582778721223;
      // eq8: R^2 = 0.753 over 81 points
      k.A1 = -1265.8890270631018;
      k.A2 = 147.20897166039259;
      k.A3 = 35452.677950108948;
      k.A4 = 0.067014840229157394;
      // phi_linear: R^2 = 0.646 over 27 points
      k.f0      = 25.702367399984176;
      k.f1      = 11.768391245519478;
      k.f2      = 0.068832398314433066;
      k.E50_law = "E50_transition", k.c_law = "eq14", k.phi_law = "phi_linear"; // the best fits of each quantity
      p.push_back({"dem_campaign", "fitted to this engine's rate-converged 2000-disk campaign (README)", k});
      return p;
    }();
    return presets;
  }

  const Law &law(const std::string &key)
  {
    for (const auto &l : laws())
      if (key == l.key)
        return l;
    throw std::invalid_argument("no macroscopic law '" + key + "'");
  }

  double checked_law(const Law &law, const MacroState &s, const MacroLawConstants &k)
  {
    const double      v  = law.value(s, k);
    const std::string q  = law.quantity;
    const bool        ok = std::isfinite(v) && (q == "E50" ? v > 0 : q == "c" ? v >= 0 : v > 0 && v < 90);
    if (ok)
      return v;
    std::string names, values;
    for (const auto &[name, member] : law.constants)
      {
        names += (names.empty() ? "laws/" : ", laws/") + std::string(name);
        values += (values.empty() ? "" : ", ") + to_string_exact(k.*member);
      }
    const std::string unit    = q == "phi" ? " deg" : " Pa";
    const std::string allowed = q == "E50" ? "a finite E50 > 0 Pa"
                                : q == "c" ? "a finite c >= 0 Pa"
                                           : "0 < phi < 90 deg";
    throw InputError(names + " (" + law.equation + ")", values,
                     std::string(law.equation) + " gives " + q + " = " + to_string_exact(v) + unit + " at sigma_w = " +
                         to_string_exact(s.hydrate.sigma_w) + " Pa, S_MH = " + to_string_exact(s.S_MH) +
                         ", sigma3' = " + to_string_exact(s.sigma3) + " Pa; allowed: constants that give " + allowed);
  }

  MohrCoulombParameters surrogate_parameters(const MacroState &s, const MacroLawConstants &k)
  {
    micro::checked_hydrate_properties(s.hydrate);
    if (!(s.S_MH > k.S_MH0) || !(s.S_MH < 1.0))
      throw InputError("state/S_MH", to_string_exact(s.S_MH),
                       "allowed: S_MH0 = " + to_string_exact(k.S_MH0) + " < S_MH < 1");
    if (!(s.sigma3 >= 0) || !std::isfinite(s.sigma3))
      throw InputError("state/sigma3", to_string_exact(s.sigma3), "allowed: sigma3 >= 0 Pa");
    MohrCoulombParameters m;
    m.E50 = checked_law(law(k.E50_law), s, k);
    m.c   = checked_law(law(k.c_law), s, k);
    m.phi = checked_law(law(k.phi_law), s, k);
    return m;
  }
} // namespace mhbs::fit
