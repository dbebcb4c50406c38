// Hydrate saturation of a bonded sample from its bond geometry (paper Eq 6) and
// the inverse problem: the bond width ratio β that gives a target saturation.
#pragma once

#include <vector>

namespace mhbs::micro
{
  /// What Eq 6 needs of one bonded pair.
  struct BondedPair
  {
    double R_bar = 0; ///< equivalent radius [m]
    double t0    = 0; ///< gap at bonding, ≥ 0 [m]
  };

  /// Sample-level data of Eq 6.
  struct SaturationSample
  {
    double area  = 0;    ///< total sample area A [m²]
    double e_p   = 0.25; ///< planar void ratio [-]
    double S_MH0 = 0.20; ///< threshold saturation at which bonding starts [-]
  };

  /// Eq 6: S_MH = (1+e_p)/(e_p A) Σ A_b,i(β) + S_MH0.
  double saturation(const std::vector<BondedPair> &pairs, double beta, const SaturationSample &sample);

  /// Inverse of Eq 6 by bracketed root finding on β ∈ (0, 2), where S_MH(β) is
  /// strictly increasing. Throws InputError naming the reachable range when the
  /// target is out of reach. Result accurate to |ΔS| ≤ 1e-12 or Δβ ≤ 1e-14.
  double beta_for_saturation(const std::vector<BondedPair> &pairs, double target_S_MH, const SaturationSample &sample);
} // namespace mhbs::micro
