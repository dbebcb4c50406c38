#include "fit/macroscopic_laws.h"

#include "micro/input_error.h"

#include <cmath>

namespace mhbs::fit
{
  using micro::constants::p_a;

  namespace
  {
    double excess_saturation(const MacroState &s, const MacroLawConstants &k)
    {
      return s.S_MH - k.S_MH0;
    }
  } // namespace

  double E50_eq8(const MacroState &s, const MacroLawConstants &k)
  {
    return p_a * (k.A1 * s.sigma3 / p_a +
                  (k.A2 * s.hydrate.sigma_w / p_a + k.A3) * std::pow(excess_saturation(s, k), k.A4));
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

  MohrCoulombParameters surrogate_parameters(const MacroState &s, const MacroLawConstants &k)
  {
    micro::checked_hydrate_properties(s.hydrate);
    if (!(s.S_MH > k.S_MH0) || !(s.S_MH < 1.0))
      throw InputError("state/S_MH",
                       to_string_exact(s.S_MH),
                       "allowed: S_MH0 = " + to_string_exact(k.S_MH0) + " < S_MH < 1");
    if (!(s.sigma3 >= 0) || !std::isfinite(s.sigma3))
      throw InputError("state/sigma3", to_string_exact(s.sigma3), "allowed: sigma3 >= 0 Pa");
    MohrCoulombParameters m;
    m.E50 = E50_eq12(s, k);
    m.c   = cohesion_eq14(s, k);
    m.phi = friction_angle_eq16(s, k);
    if (!(m.E50 > 0) || !(m.c >= 0) || !(m.phi > 0 && m.phi < 90))
      throw InputError("state",
                       "E50 = " + to_string_exact(m.E50) + " Pa, c = " + to_string_exact(m.c) +
                         " Pa, phi = " + to_string_exact(m.phi) + " deg",
                       "the laws leave their valid range: allowed E50 > 0, c >= 0, 0 < phi < 90");
    return m;
  }
} // namespace mhbs::fit
