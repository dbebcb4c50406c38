// Mechanical properties of pure methane hydrate (paper Eq 5) and its stability
// (phase equilibrium, SPEC §5).
#pragma once

#include <string>

namespace mhbs::micro
{
  /// Physical constants of the paper's dimensionless forms.
  namespace constants
  {
    constexpr double p_a   = 1.01e5; ///< standard atmospheric pressure [Pa]
    constexpr double T0    = 1.0;    ///< reference temperature [°C]
    constexpr double rho_w = 1000.0; ///< density of water at 4 °C [kg/m³]
  }                                  // namespace constants

  /// The environment of a hydrate bond.
  struct HydrateState
  {
    double sigma_w = 10e6;  ///< pore-water (back) pressure [Pa]
    double T       = 1.0;   ///< temperature [°C]
    double rho     = 900.0; ///< hydrate density [kg/m³]
  };

  /// Young's modulus, compressive and tensile strength of pure hydrate.
  struct HydrateProperties
  {
    double E       = 0; ///< [Pa]
    double sigma_c = 0; ///< [Pa]
    double sigma_t = 0; ///< [Pa]
  };

  /// Eq 5a–c, linear in σw/pa, T/T0 and ρ/ρw. No stability check: see
  /// checked_hydrate_properties() for the version the physics code uses.
  HydrateProperties hydrate_properties_eq5(const HydrateState &s);

  /// Phase-equilibrium pressure of methane hydrate at temperature T [°C]:
  /// ln(P_eq/Pa) = a − 9459/T[K], with a fixed by P_eq(1 °C) = 2.9 MPa.
  double phase_equilibrium_pressure(double T_celsius);

  /// The names of the three state values in messages: the parameters they come
  /// from (bond/sigma_w at bonding, a table column, ...).
  struct HydrateStateNames
  {
    std::string sigma_w = "state/sigma_w", T = "state/T", rho = "state/rho";
  };

  /// Eq 5 after checking that the hydrate exists (σw > P_eq(T)) and that all
  /// three properties are positive; throws InputError naming `names` otherwise.
  HydrateProperties checked_hydrate_properties(const HydrateState &s, const HydrateStateNames &names = {});
} // namespace mhbs::micro
