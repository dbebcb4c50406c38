// The forces of one configuration: grain contacts (contact_law.h) and hydrate
// bonds (micro/bond_law.h) into per-pair / per-bond storage, possibly on several
// threads; one gather per particle in pair order then bond order (the same
// additions in the same order whatever the thread count); then the boundary.
// Pairs and bonds share one relative-kinematics step (LAMMPS computes its
// contact geometry once in GranularModel::calculate_forces the same way).
#include "micro/dem/system.h"

#include <algorithm>
#include <cmath>

namespace mhbs::micro::dem
{
  namespace
  {
    /// Unit normal (from a to b) and tangential relative speed of the contact
    /// point of b relative to a, for the branch vector (dx, dy) of length d.
    struct ContactFrame
    {
      double nx, ny, vt;
    };

    /// The relative kinematics both laws need: n = l/|l|, the relative velocity
    /// (plus the image velocity L·l of a periodic cell), its tangential part
    /// minus the contact points' rotation (stored spins plus the cell's mean spin).
    template <class Kernel>
    inline ContactFrame relative_kinematics(const Kernel &cl, const double *vx, const double *vy, const double *om,
                                            const double *r, std::uint32_t a, std::uint32_t b, double dx, double dy,
                                            double d)
    {
      const double inv = 1.0 / d;
      const double nx = dx * inv, ny = dy * inv; // normal from a to b
      double       dvx = vx[b] - vx[a], dvy = vy[b] - vy[a];
      cl.image_velocity(dx, dy, dvx, dvy);
      const double vt = -dvx * ny + dvy * nx - cl.spun(om[a]) * r[a] - cl.spun(om[b]) * r[b];
      return {nx, ny, vt};
    }
  } // namespace

  template <class Cell>
  void System<Cell>::compute_forces(double h)
  {
    const std::int64_t most = static_cast<std::int64_t>(std::max({pairs.size(), bonds.size(), particles.size()}));
    if (threads > 1 && most >= parallel_min_items)
      {
        // Parallel: per-pair and per-bond storage, then one ordered gather per particle.
        pair_forces<false>(h);
        bond_forces<false>(h);
        gather();
      }
    else
      {
        // One thread: the pair and bond loops add straight into the particles, in
        // pair order then bond order — the gather's additions in the gather's
        // order, so the sums are bitwise the same as the parallel path's.
        std::fill(particles.fx.begin(), particles.fx.end(), 0.0);
        std::fill(particles.fy.begin(), particles.fy.end(), 0.0);
        std::fill(particles.torque.begin(), particles.torque.end(), 0.0);
        pair_forces<true>(h);
        bond_forces<true>(h);
      }
    cell.boundary_forces(particles, particles.fx.data(), particles.fy.data());
  }

  template <class Cell>
  template <bool scatter>
  void System<Cell>::pair_forces(double h)
  {
    const Particles &p = particles;
    const double    *x = p.x.data(), *y = p.y.data(), *vx = p.vx.data(), *vy = p.vy.data(), *om = p.omega.data(),
                 *r                   = p.r.data();
    const ContactLaw     law          = contact;
    const std::int64_t   parallel_min = parallel_min_items;
    const auto           cl           = cell.kernel();
    const std::int64_t   m            = static_cast<std::int64_t>(pairs.size());
    const std::uint32_t *pi = pairs.i.data(), *pj = pairs.j.data();
    double              *fs = pairs.fs.data(), *fn = pairs.fn.data(), *fx = pairs.fx.data(), *fy = pairs.fy.data(),
           *ti = pairs.ti.data(), *tj = pairs.tj.data();
    double *const Fx = particles.fx.data(), *const Fy = particles.fy.data(), *const T = particles.torque.data();
    std::uint64_t touching = 0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(+ : touching) if (!scatter && threads > 1 && m >= parallel_min)
    for (std::int64_t k = 0; k < m; ++k)
      {
        const std::uint32_t a = pi[k], b = pj[k];
        double              dx = x[b] - x[a], dy = y[b] - y[a];
        cl.branch(dx, dy);
        const double d2 = dx * dx + dy * dy, rs = r[a] + r[b];
        if (d2 >= rs * rs)
          {
            fs[k] = fn[k] = fx[k] = fy[k] = ti[k] = tj[k] = 0.0;
            continue;
          }
        ++touching;
        const double       d  = std::sqrt(d2);
        const ContactFrame c  = relative_kinematics(cl, vx, vy, om, r, a, b, dx, dy, d);
        const double       f  = contact_force(law, rs - d, c.vt * h, fs[k]);
        const double       s  = fs[k];
        const double       gx = f * c.nx - s * c.ny, gy = f * c.ny + s * c.nx, ta = -r[a] * s, tb = -r[b] * s;
        fn[k] = f, fx[k] = gx, fy[k] = gy, ti[k] = ta, tj[k] = tb;
        if constexpr (scatter)
          {
            Fx[a] -= gx, Fy[a] -= gy, T[a] += ta;
            Fx[b] += gx, Fy[b] += gy, T[b] += tb;
          }
      }
    contact_updates += touching;
  }

  template <class Cell>
  template <bool scatter>
  void System<Cell>::bond_forces(double h)
  {
    if (bonds.intact == 0)
      return;
    const Particles &p = particles;
    const double    *x = p.x.data(), *y = p.y.data(), *vx = p.vx.data(), *vy = p.vy.data(), *om = p.omega.data(),
                 *r  = p.r.data();
    double *const Fx = particles.fx.data(), *const Fy = particles.fy.data(), *const T = particles.torque.data();
    const std::int64_t parallel_min = parallel_min_items;
    const auto         cl           = cell.kernel();
    const std::int64_t nb           = static_cast<std::int64_t>(bonds.size());
    Bonds             &B            = bonds;
    std::uint64_t      evals = 0, broken = 0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(+ : evals, broken) if (!scatter && threads > 1 && nb >= parallel_min)
    for (std::int64_t k = 0; k < nb; ++k)
      {
        BondState &s = B.state[k];
        if (!s.intact)
          continue;
        ++evals;
        const std::uint32_t a = B.i[k], b = B.j[k];
        double              dx = x[b] - x[a], dy = y[b] - y[a];
        cl.branch(dx, dy);
        const double       d    = std::sqrt(dx * dx + dy * dy);
        const ContactFrame c    = relative_kinematics(cl, vx, vy, om, r, a, b, dx, dy, d);
        const double       un   = r[a] + r[b] - d;
        const BreakMode    mode = update_bond(B.params[k], s, un - B.overlap[k], -c.vt * h, (om[b] - om[a]) * h);
        B.overlap[k]            = un;
        if (mode != BreakMode::none)
          {
            B.mode[k]        = mode;
            B.fresh_break[k] = 1;
            ++broken;
          }
        const double gx = s.Fn * c.nx - s.Fs * c.ny, gy = s.Fn * c.ny + s.Fs * c.nx;
        const double ta = -r[a] * s.Fs + s.M, tb = -r[b] * s.Fs - s.M;
        B.fx[k] = gx, B.fy[k] = gy, B.ti[k] = ta, B.tj[k] = tb;
        if constexpr (scatter)
          if (s.intact) // a bond broken this step adds nothing (the gather skips it)
            {
              Fx[a] -= gx, Fy[a] -= gy, T[a] += ta;
              Fx[b] += gx, Fy[b] += gy, T[b] += tb;
            }
      }
    contact_updates += evals;
    if (broken > 0) // record in bond order: independent of the thread count
      for (std::int64_t k = 0; k < nb; ++k)
        if (B.fresh_break[k])
          {
            B.fresh_break[k]      = 0;
            const std::uint32_t a = B.i[k], b = B.j[k];
            double              cx, cy;
            cl.midpoint(x[a], y[a], x[b], y[b], cx, cy);
            B.breaks.push_back({steps, time, cx, cy, static_cast<std::uint32_t>(k), B.mode[k]});
            B.fx[k] = B.fy[k] = B.ti[k] = B.tj[k] = 0.0;
            --B.intact;
          }
  }

  template <class Cell>
  void System<Cell>::gather()
  {
    // Each particle sums its pairs in pair order, then its bonds in bond order —
    // the same additions in the same order whatever the thread count.
    if (bond_csr_size_ != bonds.size())
      build_bond_csr();
    Particles    &p  = particles;
    double       *Fx = p.fx.data(), *Fy = p.fy.data(), *T = p.torque.data();
    const auto   *ps = pp_start_.data(), *pr = pp_ref_.data(), *bs = bp_start_.data(), *br = bp_ref_.data();
    const double *pfn = pairs.fn.data(), *pfs = pairs.fs.data(), *pfx = pairs.fx.data(), *pfy = pairs.fy.data(),
                 *pti = pairs.ti.data(), *ptj = pairs.tj.data();
    const double      *bfx = bonds.fx.data(), *bfy = bonds.fy.data(), *bti = bonds.ti.data(), *btj = bonds.tj.data();
    const BondState   *bst          = bonds.state.data();
    const bool         any_bond     = bonds.intact > 0;
    const std::int64_t parallel_min = parallel_min_items;
    const std::int64_t np           = static_cast<std::int64_t>(p.size());
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1 && np >= parallel_min)
    for (std::int64_t q = 0; q < np; ++q)
      {
        double gx = 0.0, gy = 0.0, gt = 0.0;
        for (std::uint32_t s = ps[q]; s < ps[q + 1]; ++s)
          {
            const std::uint32_t ref = pr[s], k = ref >> 1;
            if (pfn[k] == 0 && pfs[k] == 0)
              continue;
            if (ref & 1u)
              gx += pfx[k], gy += pfy[k], gt += ptj[k];
            else
              gx -= pfx[k], gy -= pfy[k], gt += pti[k];
          }
        if (any_bond)
          for (std::uint32_t s = bs[q]; s < bs[q + 1]; ++s)
            {
              const std::uint32_t ref = br[s], k = ref >> 1;
              if (!bst[k].intact)
                continue;
              if (ref & 1u)
                gx += bfx[k], gy += bfy[k], gt += btj[k];
              else
                gx -= bfx[k], gy -= bfy[k], gt += bti[k];
            }
        Fx[q] = gx, Fy[q] = gy, T[q] = gt;
      }
  }

#define MHBS_INSTANTIATE(Cell)                        \
  template void System<Cell>::compute_forces(double); \
  template void System<Cell>::gather();
  MHBS_INSTANTIATE(WalledCell)
  MHBS_INSTANTIATE(PeriodicCell)
#undef MHBS_INSTANTIATE
} // namespace mhbs::micro::dem
