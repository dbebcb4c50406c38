// Unbonded grain contact: linear normal and tangential springs plus a Coulomb
// slider (SPEC §5, the host sand). One small inline unit per pair: force and
// shear history; the engine's loops call it, nothing here allocates.
#pragma once

#include <algorithm>
#include <cmath>

namespace mhbs::micro::dem
{
  struct ContactLaw
  {
    double kn = 1.0e9; ///< normal stiffness [N/m²] (per unit thickness)
    double ks = 5.0e8; ///< tangential stiffness [N/m²]
    double mu = 0.5;   ///< Coulomb friction coefficient [-] (calibrated to phi = 23.8 deg: README)
  };

  /// Normal force (compression positive) for an overlap (positive when the disks
  /// interpenetrate), and the incremental tangential force: fs += −ks·Δus, capped
  /// at μ·fn. `fs` is the pair's stored history; it is cleared when the disks part.
  /// Returns fn; fs is updated in place. Δus is the tangential relative
  /// displacement of the second disk's contact point over the step.
  inline double contact_force(const ContactLaw &c, double overlap, double d_us, double &fs)
  {
    if (!(overlap > 0))
      {
        fs = 0;
        return 0;
      }
    const double fn  = c.kn * overlap;
    const double cap = c.mu * fn;
    // The Coulomb cap without branches (min/max: the same value as the two
    // comparisons; a sliding contact is no longer a mispredicted branch).
    fs = std::min(std::max(fs - c.ks * d_us, -cap), cap);
    return fn;
  }
} // namespace mhbs::micro::dem
