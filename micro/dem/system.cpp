// System<Cell>: bonds added by hand, refresh. The engine's jobs live in
// neighbour_list.cpp, forces.cpp, integrator.cpp and diagnostics.cpp; each
// instantiates its own members for WalledCell and PeriodicCell.
#include "micro/dem/system.h"

#include <algorithm>
#include <cmath>

namespace mhbs::micro::dem
{
  template <class Cell>
  double System<Cell>::overlap(std::uint32_t i, std::uint32_t j) const
  {
    const Particles &p  = particles;
    double           dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
    cell.branch(dx, dy);
    return p.r[i] + p.r[j] - std::sqrt(dx * dx + dy * dy);
  }

  template <class Cell>
  void System<Cell>::add_bond(std::uint32_t i, std::uint32_t j, const BondParameters &bp, double R_bar, double t0)
  {
    Bonds &b = bonds;
    b.i.push_back(std::min(i, j));
    b.j.push_back(std::max(i, j));
    b.params.push_back(bp);
    b.state.push_back(BondState{});
    const double u = overlap(i, j);
    b.overlap.push_back(u);
    b.u0.push_back(u);
    b.R_bar.push_back(R_bar);
    b.t0.push_back(t0);
    b.mode.push_back(BreakMode::none);
    b.fresh_break.push_back(0);
    for (auto *v : {&b.fx, &b.fy, &b.ti, &b.tj})
      v->push_back(0.0);
    ++b.intact;
  }

  template <class Cell>
  void System<Cell>::refresh()
  {
    rebuild_neighbours();
    compute_forces(0.0); // no velocity increments: refresh() leaves histories as they are
  }

#define MHBS_INSTANTIATE(Cell)                                                                                  \
  template double System<Cell>::overlap(std::uint32_t, std::uint32_t) const;                                    \
  template void   System<Cell>::add_bond(std::uint32_t, std::uint32_t, const BondParameters &, double, double); \
  template void   System<Cell>::refresh();
  MHBS_INSTANTIATE(WalledCell)
  MHBS_INSTANTIATE(PeriodicCell)
#undef MHBS_INSTANTIATE
} // namespace mhbs::micro::dem
