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
    };
    return table;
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
    m.E50 = checked_law(law("eq12"), s, k);
    m.c   = checked_law(law("eq14"), s, k);
    m.phi = checked_law(law("eq16"), s, k);
    return m;
  }
} // namespace mhbs::fit
