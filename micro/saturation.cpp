#include "micro/saturation.h"

#include "micro/bond_geometry.h"
#include "micro/input_error.h"

#include <cmath>

namespace mhbs::micro
{
  double saturation(const std::vector<BondedPair> &pairs, double beta, const SaturationSample &sample)
  {
    double sum_area = 0;
    for (const BondedPair &p : pairs)
      sum_area += bond_area(p.R_bar, beta, p.t0);
    return (1.0 + sample.e_p) / (sample.e_p * sample.area) * sum_area + sample.S_MH0;
  }

  double beta_for_saturation(const std::vector<BondedPair> &pairs, double target, const SaturationSample &sample)
  {
    if (!(sample.area > 0) || !(sample.e_p > 0))
      throw InputError("sample area / e_p", to_string_exact(sample.area) + " / " + to_string_exact(sample.e_p),
                       "allowed: both > 0");
    const double S_max = saturation(pairs, 2.0, sample);
    if (pairs.empty() || !(target > sample.S_MH0) || !(target < S_max))
      throw InputError("S_MH", to_string_exact(target),
                       "no beta in (0, 2) reaches it with " + std::to_string(pairs.size()) +
                           " bonded pairs: allowed S_MH0 = " + to_string_exact(sample.S_MH0) + " < S_MH < " +
                           to_string_exact(S_max));
    // Bisection keeps the bracket; Eq 6 is cheap and ~50 halvings reach round-off.
    double lo = 0.0, hi = 2.0;
    for (int it = 0; it < 200 && hi - lo > 1e-14; ++it)
      {
        const double mid = 0.5 * (lo + hi);
        const double f   = saturation(pairs, mid, sample) - target;
        if (std::abs(f) <= 1e-12)
          return mid;
        (f < 0 ? lo : hi) = mid;
      }
    return 0.5 * (lo + hi);
  }
} // namespace mhbs::micro
