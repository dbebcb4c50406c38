// The forces of one configuration: grain contacts (contact_law.h) and hydrate
// bonds (micro/bond_law.h), every particle adding its pairs in pair order then
// its bonds in bond order whatever the thread count (one thread: straight from
// the loops; several: parallel_forces(), each thread adding into its own
// particle range); then the boundary. Per-bond forces are stored too
// (diagnostics, state files); a pair stores its normal and tangential force
// only, pair_force() gives its vector.
// Pairs and bonds share one relative-kinematics step (LAMMPS computes its
// contact geometry once in GranularModel::calculate_forces the same way).
#include "micro/dem/pair_force.h"
#include "micro/dem/system.h"

#include <algorithm>
#include <cmath>

#include "micro/dem/thread_team.h"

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
      double nx, ny; // normal from a to b
      detail::unit_normal(dx, dy, d, nx, ny);
      double dvx = vx[b] - vx[a], dvy = vy[b] - vy[a];
      cl.image_velocity(dx, dy, dvx, dvy);
      const double vt = -dvx * ny + dvy * nx - cl.spun(om[a]) * r[a] - cl.spun(om[b]) * r[b];
      return {nx, ny, vt};
    }
  } // namespace

  template <class Cell>
  void System<Cell>::compute_forces(double h)
  {
    const std::int64_t most = static_cast<std::int64_t>(std::max({pairs.size(), bonds.size(), particles.size()}));
    if (schedule.parallel(most))
      parallel_forces(h);
    else
      {
        // One thread: the pair and bond loops add straight into the particles, in
        // pair order then bond order — the same additions in the same order as
        // parallel_forces(), so the sums are bitwise the same.
        std::fill(particles.fx.begin(), particles.fx.end(), 0.0);
        std::fill(particles.fy.begin(), particles.fy.end(), 0.0);
        std::fill(particles.torque.begin(), particles.torque.end(), 0.0);
        pair_forces(h);
        bond_forces(h);
      }
    cell.boundary_forces(particles, particles.fx.data(), particles.fy.data());
  }

  namespace
  {
    /// One pair's contact of one step, the same instructions for every caller:
    /// writes the pair's history fs and normal force fn (per-pair storage) and
    /// returns whether the disks touch; (gx, gy) is the force on b, ta, tb the torques.
    template <class Kernel>
    struct PairKernel
    {
      const double        *x, *y, *vx, *vy, *om, *r;
      const std::uint32_t *pi, *pj;
      const std::int8_t   *k0, *k1; // the pairs' minimum images (periodic), from the last rebuild
      double              *fs, *fn;
      ContactLaw           law;
      Kernel               cl;
      double               h;

      bool operator()(std::int64_t k, double &gx, double &gy, double &ta, double &tb) const
      {
        const std::uint32_t a = pi[k], b = pj[k];
        double              dx = x[b] - x[a], dy = y[b] - y[a];
        detail::pair_branch(cl, k0, k1, k, dx, dy);
        const double d2 = dx * dx + dy * dy, rs = r[a] + r[b];
        if (d2 >= rs * rs)
          {
            fs[k] = fn[k] = 0.0;
            return false;
          }
        const double       d = std::sqrt(d2);
        const ContactFrame c = relative_kinematics(cl, vx, vy, om, r, a, b, dx, dy, d);
        const double       f = contact_force(law, rs - d, c.vt * h, fs[k]);
        const double       s = fs[k];
        detail::contact_vector(f, s, c.nx, c.ny, gx, gy);
        ta = -r[a] * s, tb = -r[b] * s;
        fn[k] = f;
        return true;
      }
    };

    template <class Sys>
    auto pair_kernel(Sys &sys, double h)
    {
      const Particles &p = sys.particles;
      Pairs           &q = sys.pairs;
      using K            = decltype(sys.cell.kernel());
      return PairKernel<K>{p.x.data(),  p.y.data(),  p.vx.data(), p.vy.data(),         p.omega.data(),
                           p.r.data(),  q.i.data(),  q.j.data(),  sys.pair_images_0(), sys.pair_images_1(),
                           q.fs.data(), q.fn.data(), sys.contact, sys.cell.kernel(),   h};
    }
  } // namespace

  template <class Cell>
  void System<Cell>::pair_forces(double h)
  {
    const auto           eval = pair_kernel(*this, h);
    const std::int64_t   m    = static_cast<std::int64_t>(pairs.size());
    const std::uint32_t *pi = pairs.i.data(), *pj = pairs.j.data();
    double *const Fx = particles.fx.data(), *const Fy = particles.fy.data(), *const T = particles.torque.data();
    std::uint64_t touching = 0;
    // The pairs of one disk a (sorted by i, all with j > a) add into a's sums in
    // registers: the same operations in the same order as adding into Fx[a]
    // pair by pair (the same bits), without a store-to-load chain through memory.
    for (std::int64_t k = 0; k < m;)
      {
        const std::uint32_t a  = pi[k];
        double              sx = Fx[a], sy = Fy[a], st = T[a];
        for (; k < m && pi[k] == a; ++k)
          {
            double gx, gy, ta, tb;
            if (!eval(k, gx, gy, ta, tb))
              continue;
            ++touching;
            const std::uint32_t b = pj[k];
            sx -= gx, sy -= gy, st += ta;
            Fx[b] += gx, Fy[b] += gy, T[b] += tb;
          }
        Fx[a] = sx, Fy[a] = sy, T[a] = st;
      }
    contact_updates += touching;
  }

  namespace
  {
    /// One intact bond's update of one step (the same instructions for every
    /// caller): the bond law, the per-bond forces; (gx, gy) the force on b, ta,
    /// tb the torques. Returns 0 for a bond broken before, 1 for an update, 2
    /// for an update that broke it (marked for record_breaks(); adds nothing).
    template <class Kernel>
    struct BondKernel
    {
      const double         *x, *y, *vx, *vy, *om, *r;
      const std::uint32_t  *bi, *bj;
      const BondParameters *params;
      BondState            *state;
      double               *overlap, *fx, *fy, *ti, *tj;
      BreakMode            *mode;
      std::uint8_t         *fresh_break;
      Kernel                cl;
      double                h;

      int operator()(std::int64_t k, double &gx, double &gy, double &ta, double &tb) const
      {
        BondState &s = state[k];
        if (!s.intact)
          return 0;
        const std::uint32_t a = bi[k], b = bj[k];
        double              dx = x[b] - x[a], dy = y[b] - y[a];
        cl.branch(dx, dy);
        const double       d  = std::sqrt(dx * dx + dy * dy);
        const ContactFrame c  = relative_kinematics(cl, vx, vy, om, r, a, b, dx, dy, d);
        const double       un = r[a] + r[b] - d;
        const BreakMode    m  = update_bond(params[k], s, un - overlap[k], -c.vt * h, (om[b] - om[a]) * h);
        overlap[k]            = un;
        gx = s.Fn * c.nx - s.Fs * c.ny, gy = s.Fn * c.ny + s.Fs * c.nx;
        ta = -r[a] * s.Fs + s.M, tb = -r[b] * s.Fs - s.M;
        fx[k] = gx, fy[k] = gy, ti[k] = ta, tj[k] = tb;
        if (m != BreakMode::none)
          {
            fx[k] = fy[k] = ti[k] = tj[k] = 0.0; // a broken bond stores +0 (the bond sums add it)
            mode[k]                       = m;
            fresh_break[k]                = 1;
            return 2;
          }
        return 1;
      }
    };

    template <class Sys>
    auto bond_kernel(Sys &sys, double h)
    {
      const Particles &p = sys.particles;
      Bonds           &B = sys.bonds;
      using K            = decltype(sys.cell.kernel());
      return BondKernel<K>{p.x.data(),
                           p.y.data(),
                           p.vx.data(),
                           p.vy.data(),
                           p.omega.data(),
                           p.r.data(),
                           B.i.data(),
                           B.j.data(),
                           B.params.data(),
                           B.state.data(),
                           B.overlap.data(),
                           B.fx.data(),
                           B.fy.data(),
                           B.ti.data(),
                           B.tj.data(),
                           B.mode.data(),
                           B.fresh_break.data(),
                           sys.cell.kernel(),
                           h};
    }

  } // namespace

  template <class Cell>
  void System<Cell>::bond_forces(double h)
  {
    if (bonds.intact == 0)
      return;
    const auto    eval = bond_kernel(*this, h);
    double *const Fx = particles.fx.data(), *const Fy = particles.fy.data(), *const T = particles.torque.data();
    const std::int64_t   nb = static_cast<std::int64_t>(bonds.size());
    const std::uint32_t *bi = bonds.i.data(), *bj = bonds.j.data();
    std::uint64_t        evals = 0, broken = 0;
    for (std::int64_t k = 0; k < nb; ++k)
      {
        double    gx, gy, ta, tb;
        const int u = eval(k, gx, gy, ta, tb);
        if (u == 0)
          continue;
        ++evals;
        broken += u == 2;
        if (u == 1) // a bond broken this step adds nothing
          {
            const std::uint32_t a = bi[k], b = bj[k];
            Fx[a] -= gx, Fy[a] -= gy, T[a] += ta;
            Fx[b] += gx, Fy[b] += gy, T[b] += tb;
          }
      }
    contact_updates += evals;
    if (broken > 0)
      record_breaks();
  }

  template <class Cell>
  void System<Cell>::record_breaks()
  {
    // In bond order: independent of the thread count.
    Bonds           &B  = bonds;
    const Particles &p  = particles;
    const auto       cl = cell.kernel();
    for (std::size_t k = 0; k < B.size(); ++k)
      if (B.fresh_break[k])
        {
          B.fresh_break[k]      = 0;
          const std::uint32_t a = B.i[k], b = B.j[k];
          double              cx, cy;
          cl.midpoint(p.x[a], p.y[a], p.x[b], p.y[b], cx, cy);
          B.breaks.push_back({steps, time, cx, cy, static_cast<std::uint32_t>(k), B.mode[k]});
          B.fx[k] = B.fy[k] = B.ti[k] = B.tj[k] = 0.0;
          --B.intact;
        }
  }

  template <class Cell>
  void System<Cell>::prepare_force_lists(int nt)
  {
    if (!team_.stale(schedule, nt, bonds.size()))
      return;
    if (team_.bond_lists_size != bonds.size()) // bonds added since: new bond ranges too
      build_bond_csr();
    team_.build_partition(schedule, nt, particles.size(), pairs.i, pairs.j, bonds.i, bonds.j);
  }

  template <class Cell>
  void System<Cell>::parallel_forces(double h)
  {
    team_.start_force_pass(schedule.threads);
    detail::TeamCounts counts(schedule.threads);
    auto               body = [&](int t) {
      auto &c = counts[t];
      force_pass(h, c.touching, c.evals, c.broken, false);
    };
    detail::ThreadTeam::of_this_thread(schedule.threads).run(body);
    std::uint64_t touching = 0, evals = 0, broken = 0;
    counts.sum(touching, evals, broken);
    contact_updates += touching + evals;
    if (broken > 0)
      record_breaks();
  }

  template <class Cell>
  void System<Cell>::force_pass(double h, std::uint64_t &touching, std::uint64_t &evals, std::uint64_t &broken,
                                bool lists_ready)
  {
    // Called by every thread of a parallel region (parallel_forces(), or the
    // one-region step). Every thread owns a range of particles and adds into
    // them only, in pair order then bond order (the one-thread order, hence the
    // same bits):
    //   A  the cross pairs into its range (i in an earlier range: their pair
    //      index is below every pair of its own), stored for the owner of i,
    //      which it marks as done (no barrier: the cross pairs lie at the end of
    //      the owner's run, which has by then long been marked);
    //   B  its own pairs in order, adding a cross pair's force (recomputed from
    //      its stored fn, fs) for i, once the later threads' marks say stored;
    //   C  the bonds in bond order. Where they come by their smaller end
    //      (team_.bonds_by_row), like the pairs: C1 its cross bonds (smaller end in
    //      an earlier range: their index is below every bond of its own, so
    //      they come first for its disks), adding into its end, stored and
    //      marked for the other; C2 its own bonds in order, adding a later
    //      thread's cross bond from storage once marked (no barrier, no
    //      gather). Otherwise the bonds split in the same shares into per-bond
    //      storage, a barrier, and each thread adds its particles' bonds in
    //      bond order (the bond lists).
    const int nt = detail::team_size(), t = detail::thread_id();
    if (!lists_ready)
      detail::team_single([&] { prepare_force_lists(nt); });
    // This thread's busy time, waits at the barriers excluded (TeamSchedule::rebalance_shares()).
    double start = detail::wall_clock(), busy = 0;
    for (std::uint32_t q = team_.part_lo[t]; q < team_.part_lo[t + 1]; ++q)
      particles.fx[q] = particles.fy[q] = particles.torque[q] = 0.0;
    pair_phase(h, t, nt, touching);
    if (bonds.intact > 0 && team_.bonds_by_row)
      bond_phase_by_rows(h, t, nt, evals, broken);
    else if (bonds.intact > 0)
      bond_phase_by_shares(h, t, evals, broken, busy, start);
    team_.busy[t] += busy + (detail::wall_clock() - start);
    if (t == 0)
      ++team_.busy_steps;
  }

  template <class Cell>
  void System<Cell>::pair_phase(double h, int t, int nt, std::uint64_t &touching)
  {
    const auto           pair   = pair_kernel(*this, h);
    const auto           stored = detail::pair_force_view(*this);
    const std::uint32_t *pi = pairs.i.data(), *pj = pairs.j.data();
    const double        *fs = pairs.fs.data(), *r = particles.r.data();
    double *const Fx = particles.fx.data(), *const Fy = particles.fy.data(), *const T = particles.torque.data();
    const std::uint32_t hi = team_.part_lo[t + 1];
    double              gx, gy, ta, tb;
    const std::uint64_t e = team_.force_passes;
    // A in ascending pair order, published every 16 pairs: the earlier thread
    // needs a cross pair when it reaches its i, and a periodic cell's wrapped
    // pairs (i in the first rows) are needed at once, so it waits for those only.
    for (std::uint32_t c = team_.cross_start[t]; c < team_.cross_start[t + 1]; ++c) // A
      {
        const std::uint32_t k = team_.cross[c];
        if (pair(k, gx, gy, ta, tb))
          {
            ++touching;
            const std::uint32_t b = pj[k];
            Fx[b] += gx, Fy[b] += gy, T[b] += tb;
          }
        if ((c - team_.cross_start[t]) % 16 == 15)
          team_.cross_marks[t].publish(e, k + 1);
      }
    team_.cross_marks[t].publish(e, detail::PassMark::all_items);
    for (std::uint32_t k = team_.part_k[t], end = team_.part_k[t + 1];
         k < end;) // B, a's sums in registers (pair_forces())
      {
        const std::uint32_t a  = pi[k];
        double              sx = Fx[a], sy = Fy[a], st = T[a];
        for (; k < end && pi[k] == a; ++k)
          {
            const std::uint32_t b = pj[k];
            if (b >= hi) // a cross pair, evaluated in A by the owner of b
              {
                team_.cross_marks[team_.range_of(b, nt)].wait_for(e, k + 1); // its A has stored pair k
                double fx, fy, lx, ly;
                if (stored(k, fx, fy, lx, ly))
                  sx -= fx, sy -= fy, st += -r[a] * fs[k];
                continue;
              }
            if (!pair(k, gx, gy, ta, tb))
              continue;
            ++touching;
            sx -= gx, sy -= gy, st += ta;
            Fx[b] += gx, Fy[b] += gy, T[b] += tb;
          }
        Fx[a] = sx, Fy[a] = sy, T[a] = st;
      }
  }

  template <class Cell>
  void System<Cell>::bond_phase_by_rows(double h, int t, int nt, std::uint64_t &evals, std::uint64_t &broken)
  {
    const auto           bond = bond_kernel(*this, h);
    const std::uint32_t *bi = bonds.i.data(), *bj = bonds.j.data();
    const double        *bfx = bonds.fx.data(), *bfy = bonds.fy.data(), *bti = bonds.ti.data(), *btj = bonds.tj.data();
    double *const Fx = particles.fx.data(), *const Fy = particles.fy.data(), *const T = particles.torque.data();
    const std::uint32_t hi = team_.part_lo[t + 1];
    double              gx, gy, ta, tb;
    const std::uint64_t e = team_.force_passes;
    for (std::uint32_t c = team_.cross_b_start[t]; c < team_.cross_b_start[t + 1]; ++c) // C1
      {
        const std::uint32_t k = team_.cross_b[c];
        const int           u = bond(k, gx, gy, ta, tb);
        evals += u != 0, broken += u == 2;
        if (u == 1) // its end in this range is the larger one
          {
            if (bj[k] > bi[k])
              Fx[bj[k]] += gx, Fy[bj[k]] += gy, T[bj[k]] += tb;
            else
              Fx[bi[k]] -= gx, Fy[bi[k]] -= gy, T[bi[k]] += ta;
          }
        if ((c - team_.cross_b_start[t]) % 16 == 15)
          team_.bond_marks[t].publish(e, k + 1);
      }
    team_.bond_marks[t].publish(e, detail::PassMark::all_items);
    for (std::uint32_t k = team_.part_b[t], end = team_.part_b[t + 1]; k < end; ++k) // C2
      {
        const std::uint32_t a = bi[k], b = bj[k], larger = std::max(a, b);
        if (larger >= hi) // a cross bond, evaluated in C1 by the owner of its larger end
          {
            team_.bond_marks[team_.range_of(larger, nt)].wait_for(e, k + 1);
            // A broken bond's stored forces are +0, which leave the sums' bits alone.
            if (a < b)
              Fx[a] -= bfx[k], Fy[a] -= bfy[k], T[a] += bti[k];
            else
              Fx[b] += bfx[k], Fy[b] += bfy[k], T[b] += btj[k];
            continue;
          }
        const int u = bond(k, gx, gy, ta, tb);
        evals += u != 0, broken += u == 2;
        if (u == 1) // a bond broken this step adds nothing
          {
            Fx[a] -= gx, Fy[a] -= gy, T[a] += ta;
            Fx[b] += gx, Fy[b] += gy, T[b] += tb;
          }
      }
  }

  template <class Cell>
  void System<Cell>::bond_phase_by_shares(double h, int t, std::uint64_t &evals, std::uint64_t &broken, double &busy,
                                          double &start)
  {
    const auto    bond = bond_kernel(*this, h);
    const auto   *bs = team_.bond_start.data(), *br = team_.bond_ref.data();
    const double *bfx = bonds.fx.data(), *bfy = bonds.fy.data(), *bti = bonds.ti.data(), *btj = bonds.tj.data();
    double *const Fx = particles.fx.data(), *const Fy = particles.fy.data(), *const T = particles.torque.data();
    double gx, gy, ta, tb;
    for (std::int64_t k = team_.part_b[t]; k < team_.part_b[t + 1]; ++k)
      {
        const int u = bond(k, gx, gy, ta, tb);
        evals += u != 0, broken += u == 2;
      }
    busy += detail::wall_clock() - start;
    detail::team_barrier();
    start = detail::wall_clock();
    for (std::uint32_t q = team_.part_lo[t]; q < team_.part_lo[t + 1]; ++q)
      {
        double sx = Fx[q], sy = Fy[q], st = T[q];
        for (std::uint32_t s = bs[q]; s < bs[q + 1]; ++s)
          {
            // No intact test: a broken bond's stored forces are +0, and
            // adding +0 leaves these sums' bits alone (they start at +0
            // and so never become −0); the test read a BondState per bond.
            const std::uint32_t ref = br[s], k = ref >> 1;
            if (ref & 1u)
              sx += bfx[k], sy += bfy[k], st += btj[k];
            else
              sx -= bfx[k], sy -= bfy[k], st += bti[k];
          }
        Fx[q] = sx, Fy[q] = sy, T[q] = st;
      }
  }

#define MHBS_INSTANTIATE(Cell)                                                                             \
  template void System<Cell>::compute_forces(double);                                                      \
  template void System<Cell>::parallel_forces(double);                                                     \
  template void System<Cell>::force_pass(double, std::uint64_t &, std::uint64_t &, std::uint64_t &, bool); \
  template void System<Cell>::prepare_force_lists(int);                                                    \
  template void System<Cell>::record_breaks();                                                             \
  template void System<Cell>::pair_forces(double);                                                         \
  template void System<Cell>::bond_forces(double);
  MHBS_INSTANTIATE(WalledCell)
  MHBS_INSTANTIATE(PeriodicCell)
#undef MHBS_INSTANTIATE
} // namespace mhbs::micro::dem
