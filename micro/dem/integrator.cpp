// Velocity Verlet with PFC local non-viscous damping: a damped half kick fused
// with the drift (the cell policy's drift(): walls or the periodic cell's affine
// field), a rebuild when the policy's skin criterion says so, the forces, the
// second damped half kick.
#include "micro/dem/system.h"
#include "micro/interrupt.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include "micro/dem/thread_team.h"

namespace mhbs::micro::dem
{
  namespace
  {
    /// PFC local damping: F − α|F| sign(v), written branch-free (vectorizes).
    inline double damped(double F, double v, double a)
    {
      const double d = std::copysign(a * std::abs(F), v);
      return F - (v != 0 ? d : 0.0);
    }

    /// Damped half kick of one particle, v += h F_damped / m (and ω likewise).
    struct HalfKick
    {
      double       *vx, *vy, *om;
      const double *fx, *fy, *tq, *im, *ii;
      double        a, h;
      explicit HalfKick(Particles &p, double damping, double half_dt)
        : vx(p.vx.data())
        , vy(p.vy.data())
        , om(p.omega.data())
        , fx(p.fx.data())
        , fy(p.fy.data())
        , tq(p.torque.data())
        , im(p.inv_mass.data())
        , ii(p.inv_inertia.data())
        , a(damping)
        , h(half_dt)
      {}
      void operator()(std::size_t k) const
      {
        vx[k] += h * damped(fx[k], vx[k], a) * im[k];
        vy[k] += h * damped(fy[k], vy[k], a) * im[k];
        om[k] += h * damped(tq[k], om[k], a) * ii[k];
      }
      /// The kick of particles [lo, hi), vectorised: through the members the
      /// compiler cannot rule out that a store moves a pointer (it gathered and
      /// scattered, or ran scalar); local restrict copies say the arrays are distinct.
      void range(std::int64_t lo, std::int64_t hi) const
      {
        double *__restrict v0 = vx, *__restrict v1 = vy, *__restrict w = om;
        const double *__restrict f0 = fx, *__restrict f1 = fy, *__restrict t = tq, *__restrict m = im,
                                 *__restrict j = ii;
        const double al = a, hh = h;
#pragma omp simd
        for (std::int64_t k = lo; k < hi; ++k)
          {
            v0[k] += hh * damped(f0[k], v0[k], al) * m[k];
            v1[k] += hh * damped(f1[k], v1[k], al) * m[k];
            w[k] += hh * damped(t[k], w[k], al) * j[k];
          }
      }
    };
  } // namespace

  template <class Cell>
  void System<Cell>::kick(double half_dt)
  {
    // One thread only (parallel_step() kicks each thread's range itself): a
    // plain loop, no thread team.
    HalfKick(particles, damping, half_dt).range(0, static_cast<std::int64_t>(particles.size()));
  }

  template <class Cell>
  void System<Cell>::step()
  {
    throw_if_interrupted(); // a consistent state: between two steps
    if (x_ref_.size() != particles.size())
      refresh();
    if (schedule.parallel(static_cast<std::int64_t>(particles.size())))
      return parallel_step();
    const HalfKick kick_k(particles, damping, 0.5 * dt);
    // First half kick and drift, fused; the largest displacement since the last
    // rebuild comes out of the same pass.
    Particles        &p = particles;
    const DriftArrays a{p.x.data(),     p.y.data(),    p.theta.data(), p.vx.data(), p.vy.data(),
                        p.omega.data(), x_ref_.data(), y_ref_.data(),  p.size()};
    const double      moved2 = cell.drift(a, kick_k, dt);
    time += dt;
    ++steps;
    if (cell.needs_rebuild(moved2, reach_, skin))
      rebuild_neighbours();
    compute_forces(dt);
    kick(0.5 * dt);
  }

  template <class Cell>
  void System<Cell>::parallel_step()
  {
    // One run of the thread team per step (no system call: thread_team.h): the same
    // per-particle operations and the same sums in the same order as step() on
    // one thread, so the same bits.
    const HalfKick    kick_k(particles, damping, 0.5 * dt);
    Particles        &p = particles;
    const DriftArrays a{p.x.data(),     p.y.data(),    p.theta.data(), p.vx.data(), p.vy.data(),
                        p.omega.data(), x_ref_.data(), y_ref_.data(),  p.size()};
    const auto        move = cell.begin_drift(a, dt);
    time += dt;
    ++steps;
    std::exception_ptr failure; // a rebuild may throw: rethrown outside the region
    if (team_.team_moved.size() < static_cast<std::size_t>(schedule.threads))
      team_.team_moved.resize(schedule.threads);
    team_.start_force_pass(schedule.threads);
    detail::TeamCounts counts(schedule.threads);
    auto               body = [&](int) {
      // Each thread's range through the vectorised loop of one thread (an `omp
      // for simd` over the functors ran scalar: HalfKick::range()): the range of
      // its last force pass where the partition is current, so that its disks
      // stay in its core's cache; any split gives the same bits.
      const int   nt = detail::team_size(), t = detail::thread_id();
      auto       &c = counts[t];
      std::size_t lo, hi;
      team_.team_range(t, nt, particles.size(), lo, hi);
      // Read before the drift marks: thread 0 counts its force pass in busy_steps
      // after them, and a thread reading it later would take the other branch.
      const bool lists_stale = team_.stale(schedule, nt, bonds.size());
      team_.team_moved[t] = detail::serial_kick_and_drift(std::int64_t(lo), std::int64_t(hi), kick_k, move);
      detail::mark_and_wait(team_.drift_marks, t, nt, team_.force_passes); // every drift done: a barrier
      // Every thread decides from the same inputs, so all take the same branch
      // and a step without a rebuild or new lists has no barrier here. Work that
      // moves those inputs (the rebuild's reference, the partition) waits for a
      // barrier: a slower thread may still be reading them.
      const double moved2  = *std::max_element(team_.team_moved.begin(), team_.team_moved.begin() + nt);
      const bool   rebuild = cell.needs_rebuild(moved2, reach_, skin);
      if (rebuild || lists_stale)
        {
          detail::team_barrier();
          if (rebuild)
            rebuild_neighbours_in_team(failure);
          else
            detail::team_single([&] { prepare_force_lists(nt); });
        }
      if (!failure) // the same for every thread (read after the rebuild's barriers)
        {
          force_pass(dt, c.touching, c.evals, c.broken, true);
          // The wall forces on this thread's particles, complete after its force
          // pass (no barrier; the walls' totals are summed after the region),
          // then their second half kick (a new HalfKick: a rebuild may have
          // renumbered the arrays).
          cell.boundary_forces_range(particles, particles.fx.data(), particles.fy.data(), team_.part_lo[t],
                                                   team_.part_lo[t + 1]);
          const HalfKick second(particles, damping, 0.5 * dt);
          second.range(team_.part_lo[t], team_.part_lo[t + 1]);
        }
    };
    detail::ThreadTeam::of_this_thread(schedule.threads).run(body);
    if (failure)
      std::rethrow_exception(failure);
    cell.sum_boundary_forces();
    std::uint64_t touching = 0, evals = 0, broken = 0;
    counts.sum(touching, evals, broken);
    contact_updates += touching + evals;
    if (broken > 0)
      record_breaks();
  }

  template <class Cell>
  void System<Cell>::run(std::uint64_t n)
  {
    for (std::uint64_t k = 0; k < n; ++k)
      step();
  }

#define MHBS_INSTANTIATE(Cell)                 \
  template void System<Cell>::kick(double);    \
  template void System<Cell>::step();          \
  template void System<Cell>::parallel_step(); \
  template void System<Cell>::run(std::uint64_t);
  MHBS_INSTANTIATE(WalledCell)
  MHBS_INSTANTIATE(PeriodicCell)
#undef MHBS_INSTANTIATE
} // namespace mhbs::micro::dem
