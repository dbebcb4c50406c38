#include "micro/hydrate_properties.h"

#include "micro/input_error.h"

#include <cmath>

namespace mhbs::micro
{
  namespace
  {
    // P_eq(1 °C) = the paper's σw,cr = 2.9 MPa, exactly (a = ln(2.9e6) + 9459/274.15).
    constexpr double p_cr = 2.9e6, T_cr = 274.15;
  } // namespace

  HydrateProperties hydrate_properties_eq5(const HydrateState &s)
  {
    using namespace constants;
    const double      w = s.sigma_w / p_a, t = s.T / T0, r = s.rho / rho_w;
    HydrateProperties p;
    p.E       = p_a * (3.00 * w - 1.98 * t + 4950.50 * r - 1821.78);
    p.sigma_c = p_a * (0.81 * w - 2.08 * t + 184.16 * r - 134.65);
    p.sigma_t = p_a * (0.45 * w - 1.15 * t + 101.75 * r - 74.39);
    return p;
  }

  double phase_equilibrium_pressure(double T_celsius)
  {
    return p_cr * std::exp(9459.0 / T_cr - 9459.0 / (T_celsius + 273.15));
  }

  HydrateProperties checked_hydrate_properties(const HydrateState &s, const HydrateStateNames &names)
  {
    if (!(s.T > -273.15) || !std::isfinite(s.T))
      throw InputError(names.T, to_string_exact(s.T), "allowed: T > -273.15 °C");
    const double p_eq = phase_equilibrium_pressure(s.T);
    if (!(s.sigma_w > p_eq))
      throw InputError(names.sigma_w, to_string_exact(s.sigma_w),
                       "hydrate is unstable: allowed sigma_w > P_eq(T = " + to_string_exact(s.T) +
                           " °C) = " + to_string_exact(p_eq) + " Pa (Eq 8 no longer applies)");
    const HydrateProperties p             = hydrate_properties_eq5(s);
    const char             *properties[3] = {"E_MH", "sigma_cMH", "sigma_tMH"};
    const double            values[3]     = {p.E, p.sigma_c, p.sigma_t};
    for (int i = 0; i < 3; ++i)
      if (!(values[i] > 0) || !std::isfinite(values[i]))
        throw InputError(names.sigma_w + ", " + names.T + ", " + names.rho,
                         to_string_exact(s.sigma_w) + ", " + to_string_exact(s.T) + ", " + to_string_exact(s.rho),
                         std::string("Eq 5 gives ") + properties[i] + " = " + to_string_exact(values[i]) +
                             " Pa; allowed: states where " +
                             "E_MH, sigma_cMH, sigma_tMH > 0 (raise rho or sigma_w, lower T)");
    return p;
  }
} // namespace mhbs::micro
