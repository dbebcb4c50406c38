// How one System is stepped on several threads, fenced off from the physics:
// the knobs (ThreadSchedule, the public member System::schedule) and the
// schedule's state (detail::TeamSchedule: the partition of the disks, pairs and
// bonds over the team, the cross lists of each range, the per-disk bond lists,
// the busy times that rebalance the ranges, and the hand-off marks of a pass).
// The force sums that follow it are System::force_pass() (forces.cpp), the
// step on the team System::parallel_step() (integrator.cpp); the team itself
// is thread_team.h. Any partition gives the same bits (each disk adds its pairs
// in pair order, then its bonds in bond order, whoever owns it).
#pragma once

#include "micro/dem/pass_mark.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace mhbs::micro::dem
{
  struct ThreadSchedule
  {
    int threads = 1; ///< threads that step the system (its own thread team, thread_team.h)
    /// Loops shorter than this run on one thread: below a few thousand items a
    /// parallel region costs more than it saves (much more on a busy machine).
    std::int64_t parallel_min_items = 8192;
    /// Share of the pairs each thread's particle range holds in the parallel force
    /// pass. With `balance_threads`, rebalanced every `balance_interval` parallel
    /// steps (and at rebuilds) from the threads' measured busy times, so that a
    /// slower core gets less (the cores of a shared host differ by up to 1.5×);
    /// empty: equal. Any split gives the same bits (each disk adds its pairs in
    /// pair order whoever owns it), so the timing never reaches the results.
    std::vector<double> thread_shares;
    bool                balance_threads  = true;
    int                 balance_interval = 100;

    /// Whether a loop over `items` runs on the team.
    bool parallel(std::int64_t items) const { return threads > 1 && items >= parallel_min_items; }
  };

  namespace detail
  {
    /// The state of the schedule (scratch of System, copied with it).
    struct TeamSchedule
    {
      // Particle ranges, their own pair ranges, bond ranges, the cross pairs of
      // each range; for part_threads threads (0: stale).
      std::vector<std::uint32_t> part_lo, part_k, part_b, cross_start, cross;
      // Bonds whose smaller end lies in an earlier range than their larger end, by
      // the larger end's range (bonds_by_row only: see System::force_pass()).
      std::vector<std::uint32_t> cross_b_start, cross_b;
      bool                       bonds_by_row = false; // min(i, j) never decreases along the bonds
      int                        part_threads = 0;
      // Per-particle bond lists (bond << 1 | side) of the bond phase by shares.
      std::vector<std::uint32_t> bond_start, bond_ref;
      std::size_t                bond_lists_size = 0; // bonds when the lists were built
      std::vector<double>        busy;                // per thread: force-pass seconds since the last partition
      int                        busy_steps = 0;      // force passes timed in busy
      std::vector<double>        team_moved;          // per thread: largest squared displacement of its drift
      std::vector<PassMark>      cross_marks;         // per thread: its cross pairs of pass force_passes are stored
      std::vector<PassMark>      drift_marks;         // per thread: its kick + drift before pass force_passes is done
      std::vector<PassMark>      bond_marks;          // per thread: its cross bonds of pass force_passes are stored
      std::uint64_t              force_passes = 0;    // parallel force passes so far (the marks' numbers)

      /// Cuts n particles into nt contiguous ranges holding the pairs (pi, pj,
      /// sorted by pi) in `settings.thread_shares` (rebalanced first), with their bond
      /// ranges and the cross pairs and bonds of each range.
      void build_partition(ThreadSchedule &settings, int nt, std::size_t n, const std::vector<std::uint32_t> &pi,
                           const std::vector<std::uint32_t> &pj, const std::vector<std::uint32_t> &bi,
                           const std::vector<std::uint32_t> &bj);
      /// settings.thread_shares from the busy times (balance_threads), normalised.
      void rebalance_shares(ThreadSchedule &settings, int nt);
      /// Before a region's force pass for `threads` threads: its number, the marks.
      void start_force_pass(int threads);
      /// Whether the partition must be rebuilt for nt threads and `bonds` bonds.
      bool stale(const ThreadSchedule &settings, int nt, std::size_t bonds) const
      {
        return bond_lists_size != bonds || part_threads != nt ||
               (settings.balance_threads && settings.balance_interval > 0 && busy_steps >= settings.balance_interval);
      }
      /// The thread whose range holds disk q, beyond the calling one's.
      std::size_t range_of(std::uint32_t q, int nt) const
      {
        return nt == 2 ? 1 : std::upper_bound(part_lo.begin(), part_lo.end(), q) - part_lo.begin() - 1;
      }
      /// Thread t's disks [lo, hi) of n for nt threads: its force-pass range where
      /// the partition is current for nt threads (a slower core has fewer), else
      /// an equal share.
      void team_range(int t, int nt, std::size_t n, std::size_t &lo, std::size_t &hi) const
      {
        const bool owned = part_threads == nt;
        lo = owned ? part_lo[t] : n * t / nt, hi = owned ? part_lo[t + 1] : n * (t + 1) / nt;
      }
    };
  } // namespace detail
} // namespace mhbs::micro::dem
