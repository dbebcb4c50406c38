// Read-only measurements of a system: the critical time step, the Love–Weber
// stress, the unbalanced-force ratio, touching pairs, coordination, kinetic
// energy. (The wall stress is Walls::stress(), cell.h.)
#include "micro/dem/pair_force.h"
#include "micro/dem/system.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mhbs::micro::dem
{
  template <class Cell>
  double System<Cell>::critical_time_step(double safety) const
  {
    const Particles    &p = particles;
    const std::size_t   n = p.size();
    std::vector<double> k_sum(n, 0.0);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (overlap(pairs.i[k], pairs.j[k]) > 0)
        {
          k_sum[pairs.i[k]] += contact.kn + contact.ks;
          k_sum[pairs.j[k]] += contact.kn + contact.ks;
        }
    for (std::size_t k = 0; k < bonds.size(); ++k)
      if (bonds.state[k].intact)
        {
          const BondParameters &b = bonds.params[k];
          const auto            a = bonds.i[k], c = bonds.j[k];
          k_sum[a] += b.kn + b.ks + b.kr / (p.r[a] * p.r[a]);
          k_sum[c] += b.kn + b.ks + b.kr / (p.r[c] * p.r[c]);
        }
    double       dt_min  = std::numeric_limits<double>::max();
    const double wall_k  = cell.boundary_stiffness();
    const double floor_k = 4 * (contact.kn + contact.ks) + wall_k;
    for (std::size_t k = 0; k < n; ++k)
      dt_min = std::min(dt_min, std::sqrt(p.mass[k] / std::max(k_sum[k] + wall_k, floor_k)));
    return safety * dt_min;
  }

  template <class Cell>
  Stress System<Cell>::love_weber_stress() const
  {
    const Particles &p   = particles;
    double           sxx = 0, syy = 0, sxy = 0, syx = 0;
    auto             add = [&](std::uint32_t a, std::uint32_t b, double fx, double fy) {
      double lx = p.x[b] - p.x[a], ly = p.y[b] - p.y[a];
      cell.branch(lx, ly);
      sxx += fx * lx, syy += fy * ly, sxy += fx * ly, syx += fy * lx;
    };
    const auto pair = detail::pair_force_view(*this);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      {
        double fx, fy, lx, ly;
        if (pair(k, fx, fy, lx, ly))
          sxx += fx * lx, syy += fy * ly, sxy += fx * ly, syx += fy * lx;
      }
    for (std::size_t k = 0; k < bonds.size(); ++k)
      if (bonds.state[k].intact)
        add(bonds.i[k], bonds.j[k], bonds.fx[k], bonds.fy[k]);
    cell.boundary_stress_term(p, sxx, syy);
    const double A = cell.area();
    return {sxx / A, syy / A, 0.5 * (sxy + syx) / A};
  }

  template <class Cell>
  double System<Cell>::unbalanced_force_ratio() const
  {
    const Particles &p     = particles;
    double           sum_f = 0, sum_c = 0;
    std::size_t      nc = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      sum_f += std::hypot(p.fx[k], p.fy[k]);
    const auto pair = detail::pair_force_view(*this);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (pairs.fn[k] != 0)
        {
          double fx, fy, lx, ly;
          pair(k, fx, fy, lx, ly);
          sum_c += std::hypot(fx, fy), ++nc;
        }
    for (std::size_t k = 0; k < bonds.size(); ++k)
      if (bonds.state[k].intact)
        sum_c += std::hypot(bonds.fx[k], bonds.fy[k]), ++nc;
    if (nc == 0 || sum_c == 0)
      return sum_f > 0 ? 1.0 : 0.0;
    return (sum_f / p.size()) / (sum_c / nc);
  }

  template <class Cell>
  std::size_t System<Cell>::touching_pairs() const
  {
    std::size_t c = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k)
      c += pairs.fn[k] > 0;
    return c;
  }

  template <class Cell>
  double System<Cell>::coordination_number() const
  {
    std::size_t c = touching_pairs();
    for (std::size_t k = 0; k < bonds.size(); ++k)
      c += bonds.state[k].intact && bonds.overlap[k] <= 0;
    return particles.size() ? 2.0 * c / particles.size() : 0.0;
  }

  template <class Cell>
  double System<Cell>::kinetic_energy() const
  {
    const Particles &p = particles;
    double           e = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      e += 0.5 * p.mass[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) + 0.5 * p.omega[k] * p.omega[k] / p.inv_inertia[k];
    return e;
  }

#define MHBS_INSTANTIATE(Cell)                                         \
  template double      System<Cell>::critical_time_step(double) const; \
  template Stress      System<Cell>::love_weber_stress() const;        \
  template double      System<Cell>::unbalanced_force_ratio() const;   \
  template std::size_t System<Cell>::touching_pairs() const;           \
  template double      System<Cell>::coordination_number() const;      \
  template double      System<Cell>::kinetic_energy() const;
  MHBS_INSTANTIATE(WalledCell)
  MHBS_INSTANTIATE(PeriodicCell)
#undef MHBS_INSTANTIATE
} // namespace mhbs::micro::dem
