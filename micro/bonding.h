// Stages 3 and 4 of the paper's procedure (§4.1) on any engine, walled or
// periodic: hydrate bonds between the pairs in contact or within the bonding
// gap, β from the Eq 6 inverse for the target saturation, and the σw switch.
// Shared by the biaxial test (biaxial_test.h) and the periodic RVE (rve.h).
#pragma once

#include "micro/dem/system.h"
#include "micro/hydrate_properties.h"

#include <cstddef>

namespace mhbs::micro
{
  struct BondingResult
  {
    double      beta = 0, S_MH = 0; ///< Eq 6 inverse, and the saturation it gives
    std::size_t bonds = 0;
  };

  /// Stage 3 on any engine (walled or periodic): bonds every pair in contact or
  /// with a gap below t0_th at the hydrate state `state`, β from the Eq 6
  /// inverse for `S_MH` in a sample of total `area` and planar void ratio `e_p`.
  /// Throws InputError when S_MH cannot be reached. `stiffness_factor`
  /// multiplies the Eq 2 bond stiffness (bond_parameters()).
  template <class Sys>
  BondingResult bond_sample(Sys &sys, double t0_th, double S_MH, double S_MH0, double area, double e_p,
                            const HydrateState &state, double stiffness_factor = 1.0);

  /// Stage 4, the σw switch: bond stiffness and strength from Eq 5 at `state`,
  /// stored bond forces kept.
  template <class Sys>
  void switch_bond_state(Sys &sys, double beta, const HydrateState &state, double stiffness_factor = 1.0);
} // namespace mhbs::micro
