#include "fit/macroscopic_laws.h"

#include "micro/input_error.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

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

  double cohesion_linear(const MacroState &s, const MacroLawConstants &k)
  {
    const double sigma_t = micro::hydrate_properties_eq5(s.hydrate).sigma_t;
    const double x       = excess_saturation(s, k);
    return p_a * (k.g1 * sigma_t / p_a + k.g2 + k.g4 * x) * std::pow(x, k.g3);
  }

  double friction_angle_decay(const MacroState &s, const MacroLawConstants &k)
  {
    const double sigma_t = micro::hydrate_properties_eq5(s.hydrate).sigma_t;
    const double X       = std::max(0.0, sigma_t / p_a - k.h2) * std::pow(excess_saturation(s, k), k.h3);
    return k.h0 + (k.h4 - k.h0) * std::exp(-X / k.h1);
  }

  const std::vector<LawConstant> &law_constants()
  {
    using K                                     = MacroLawConstants;
    static const std::vector<LawConstant> table = {
        {"S_MH0", &K::S_MH0, "threshold saturation of bonding"},
        {"A1", &K::A1, "Eq 8"},
        {"A2", &K::A2, "Eq 8"},
        {"A3", &K::A3, "Eq 8"},
        {"A4", &K::A4, "Eq 8"},
        {"B1", &K::B1, "Eq 10a"},
        {"B2", &K::B2, "Eq 10a"},
        {"B3", &K::B3, "Eq 10a"},
        {"C0", &K::C0, "Eq 10b [deg]"},
        {"C1", &K::C1, "Eq 10b [deg] (+0.14: the printed sign is a misprint)"},
        {"C2", &K::C2, "Eq 10b"},
        {"a1", &K::a1, "Eq 12"},
        {"a2", &K::a2, "Eq 12"},
        {"a3", &K::a3, "Eq 12"},
        {"b1", &K::b1, "Eq 14"},
        {"b2", &K::b2, "Eq 14"},
        {"phi_host", &K::phi_host, "Eq 16, host-sand friction angle [deg]"},
        {"c1", &K::c1, "Eq 16 [deg]"},
        {"c2", &K::c2, "Eq 16"},
        {"t0", &K::t0, "the E50 transition law (not the paper's) [Pa]: sand modulus t0 + t1 sigma3'"},
        {"t1", &K::t1, "the E50 transition law [-]: t1 sigma3', given (not fitted)"},
        {"t2", &K::t2, "the E50 transition law: bonded modulus t2 E_MH (S - S0)^t3"},
        {"t3", &K::t3, "the E50 transition law"},
        {"t4", &K::t4, "the E50 transition law: sigma* = t4 sigma_tMH (S - S0)^t5"},
        {"t5", &K::t5, "the E50 transition law"},
        {"t6", &K::t6,
         "the E50 transition law: sharpness of 1 / (1 + (sigma3'/sigma*)^t6), given (fit/free = t6 fits it)"},
        {"f0", &K::f0, "the linear phi law (not the paper's) [deg]: f0 - f1 (S - S0) - f2 sigma_tMH/pa"},
        {"f1", &K::f1, "the linear phi law [deg]"},
        {"f2", &K::f2, "the linear phi law [deg]"},
        {"g1", &K::g1, "the linear c law (not the paper's): pa (g1 sigma_tMH/pa + g2 + g4 (S - S0)) (S - S0)^g3"},
        {"g2", &K::g2, "the linear c law"},
        {"g3", &K::g3, "the linear c law"},
        {"g4", &K::g4, "the linear c law"},
        {"h0", &K::h0,
         "the phi decay law (not the paper's) [deg]: h0 + (h4 - h0) exp(-max(0, sigma_tMH/pa - h2) (S - S0)^h3 / h1)"},
        {"h1", &K::h1, "the phi decay law"},
        {"h2", &K::h2, "the phi decay law: sigma_tMH/pa below which phi is the host's"},
        {"h3", &K::h3, "the phi decay law"},
        {"h4", &K::h4, "the phi decay law [deg]: the host sand's angle, given (not fitted)"},
    };
    return table;
  }

  namespace
  {
    /// (name, member) of the named constants, from the one table (a name not in it is a bug).
    std::vector<std::pair<const char *, double MacroLawConstants::*>> named(std::initializer_list<const char *> names)
    {
      std::vector<std::pair<const char *, double MacroLawConstants::*>> r;
      for (const char *n : names)
        {
          const auto &t = law_constants();
          const auto  c =
              std::find_if(t.begin(), t.end(), [&](const LawConstant &k) { return std::string(k.name) == n; });
          if (c == t.end())
            throw std::logic_error(std::string("law constant '") + n + "' is not in law_constants()");
          r.emplace_back(c->name, c->member);
        }
      return r;
    }
  } // namespace

  const std::vector<Law> &laws()
  {
    static const std::vector<Law> table = {
        {"eq8", "Eq 8", "E50", E50_eq8, named({"A1", "A2", "A3", "A4"})},
        {"eq10a", "Eq 10a", "c", cohesion_eq10a, named({"B1", "B2", "B3"})},
        {"eq10b", "Eq 10b", "phi", friction_angle_eq10b, named({"C0", "C1", "C2"})},
        {"eq12", "Eq 12", "E50", E50_eq12, named({"a1", "a2", "a3"})},
        {"eq14", "Eq 14", "c", cohesion_eq14, named({"b1", "b2"})},
        {"eq16", "Eq 16", "phi", friction_angle_eq16, named({"phi_host", "c1", "c2"})},
        {"E50_transition", "E50 transition law", "E50", E50_transition,
         // t6, the sharpness, is given by default: σ3' = 1, 2, 3 MPa hardly
         // resolve it (a free t6 ran to a step on 18 tests); with the σ3' sweep of
         // fit/data/dem_sweep_sigma3.csv `fit/free = t6` fits it (the
         // dem_campaign preset). t1 is given (free, the sand's modulus falls with σ3').
         named({"t0", "t2", "t3", "t4", "t5"}), false, named({"t1", "t6"})},
        {"phi_linear", "phi linear law", "phi", friction_angle_linear, named({"f0", "f1", "f2"}), false},
        {"c_linear", "c linear law", "c", cohesion_linear, named({"g1", "g2", "g3", "g4"}), false},
        // h4, the host sand's angle that φ starts from, is given (the data do not
        // reach X = 0: free, it extrapolates to 31 ± 3°).
        {"phi_decay", "phi decay law", "phi", friction_angle_decay, named({"h0", "h1", "h2", "h3"}), false,
         named({"h4"})},
    };
    return table;
  }

  const std::vector<LawPreset> &law_presets()
  {
    static const std::vector<LawPreset> presets = [] {
      std::vector<LawPreset> p;
      p.push_back({"paper", "the constants printed in the paper (Eqs 8-16)", MacroLawConstants{}});
      // `mhbs fit --set fit/table=fit/data/dem_campaign.csv,fit/data/dem_campaign_seeds4_5.csv`:
      // the rate-converged 2000-disk campaign of README "Campaign and fits" (its commands,
      // the data, the standard errors), written by scripts/preset_from_fit.py. Test
      // CampaignCli.DemCampaignPresetIsTheFitOfTheShippedCampaign refits the tables and
      // compares every constant.
      MacroLawConstants k;
      // E50_transition: R^2 = 0.951 over 261 points, of the 33 state means 0.968
      k.t0 = 472377954.23735076;
      k.t2 = 7.0946790647808315;
      k.t3 = -0.22677599349846211;
      k.t4 = 0.504483877350605;
      k.t5 = 0.3042072980092623;
      k.t6 = 11.794621082732013;
      // c_linear: R^2 = 0.979 over 81 points, of the 9 state means 0.996
      k.g1 = 0.29409175271142596;
      k.g2 = -9.932933732198933;
      k.g3 = 0.3605071502336015;
      k.g4 = 19.9979190835782;
      // eq10a: R^2 = 0.972 over 81 points, of the 9 state means 0.989
      k.B1 = 0.17986278733224179;
      k.B2 = -0.790183070823512;
      k.B3 = 0.56297548235953;
      // eq10b: R^2 = 0.592 over 81 points, of the 9 state means 0.780
      k.C0 = 1599.671731001725;
      k.C1 = 1564.5241638610005;
      k.C2 = 0.002318342410266304;
      // eq12: R^2 = 0.675 over 261 points, of the 33 state means 0.695
      k.a1 = -1397.9471293102868;
      k.a2 = 18.442136815929207;
      k.a3 = 0.0657310046453623;
      // eq14: R^2 = 0.925 over 81 points, of the 9 state means 0.941
      k.b1 = 0.31620425329362284;
      k.b2 = 0.5783520992276623;
      // eq16: R^2 = 0.586 over 81 points, of the 9 state means 0.773
      k.c1       = 1677.4179882267174;
      k.c2       = 0.0029457618754991873;
      k.phi_host = 1716.366756516532;
      // eq8: R^2 = 0.769 over 261 points, of the 33 state means 0.777
      k.A1 = -1314.065474853476;
      k.A2 = 138.73039399697984;
      k.A3 = 37045.86097466866;
      k.A4 = 0.06802692500005908;
      // phi_decay: R^2 = 0.744 over 81 points, of the 9 state means 0.981
      k.h0 = 15.53456694639448;
      k.h1 = 4.906489876340465;
      k.h2 = 26.79501680669829;
      k.h3 = 0.9508262114498008;
      // phi_linear: R^2 = 0.676 over 81 points, of the 9 state means 0.891
      k.f0      = 25.5987942343232;
      k.f1      = 11.420147764123737;
      k.f2      = 0.0724126668920863;
      k.E50_law = "E50_transition", k.c_law = "c_linear", k.phi_law = "phi_decay"; // the best fits of each quantity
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
