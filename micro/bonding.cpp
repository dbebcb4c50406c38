#include "micro/bonding.h"

#include "micro/bond_geometry.h"
#include "micro/bond_law.h"
#include "micro/saturation.h"

#include <algorithm>
#include <vector>

namespace mhbs::micro
{
  template <class Sys>
  BondingResult bond_sample(Sys &sys, double t0_th, double S_MH, double S_MH0, double area, double e_p,
                            const HydrateState &state, double stiffness_factor)
  {
    // Candidate pairs within the bonding gap: widen the skin for the search.
    const double skin = sys.skin;
    sys.skin          = std::max(skin, 1.01 * t0_th);
    sys.refresh();
    std::vector<BondedPair>    pairs;
    std::vector<std::uint32_t> bi, bj;
    std::vector<double>        gaps;
    for (std::size_t k = 0; k < sys.pairs.size(); ++k)
      {
        const auto   i = sys.pairs.i[k], j = sys.pairs.j[k];
        const double u = sys.overlap(i, j);
        if (-u < t0_th)
          {
            const double Rb = equivalent_radius(sys.particles.r[i], sys.particles.r[j]);
            pairs.push_back({Rb, std::max(-u, 0.0)});
            bi.push_back(i), bj.push_back(j), gaps.push_back(std::max(-u, 0.0));
          }
      }
    SaturationSample sample;
    sample.area  = area;
    sample.e_p   = e_p;
    sample.S_MH0 = S_MH0;
    BondingResult res;
    res.beta                  = beta_for_saturation(pairs, S_MH, sample);
    res.S_MH                  = saturation(pairs, res.beta, sample);
    const HydrateProperties h = checked_hydrate_properties(state);
    for (std::size_t k = 0; k < bi.size(); ++k)
      {
        const auto g = bond_geometry(sys.particles.r[bi[k]], sys.particles.r[bj[k]], res.beta, gaps[k]);
        sys.add_bond(bi[k], bj[k], bond_parameters(g, h, stiffness_factor), pairs[k].R_bar, gaps[k]);
      }
    res.bonds = bi.size();
    sys.skin  = skin;
    sys.refresh();
    return res;
  }

  template <class Sys>
  void switch_bond_state(Sys &sys, double beta, const HydrateState &state, double stiffness_factor)
  {
    const HydrateProperties h = checked_hydrate_properties(state);
    for (std::size_t k = 0; k < sys.bonds.size(); ++k)
      {
        const auto g =
            bond_geometry(sys.particles.r[sys.bonds.i[k]], sys.particles.r[sys.bonds.j[k]], beta, sys.bonds.t0[k]);
        sys.bonds.params[k] = bond_parameters(g, h, stiffness_factor);
      }
  }

  template BondingResult bond_sample(dem::DemSystem &, double, double, double, double, double, const HydrateState &,
                                     double);
  template BondingResult bond_sample(dem::PeriodicSystem &, double, double, double, double, double,
                                     const HydrateState &, double);
  template void          switch_bond_state(dem::DemSystem &, double, const HydrateState &, double);
  template void          switch_bond_state(dem::PeriodicSystem &, double, const HydrateState &, double);
} // namespace mhbs::micro
