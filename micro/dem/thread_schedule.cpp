#include "micro/dem/thread_schedule.h"

#include <algorithm>

namespace mhbs::micro::dem::detail
{
  void TeamSchedule::build_partition(ThreadSchedule &settings, int nt, std::size_t n,
                                     const std::vector<std::uint32_t> &pi_v, const std::vector<std::uint32_t> &pj_v,
                                     const std::vector<std::uint32_t> &bi_v, const std::vector<std::uint32_t> &bj_v)
  {
    // Particles split into nt contiguous ranges with about m/nt pairs each (pairs
    // are sorted by i, so a range's own pairs are contiguous too); the cross
    // pairs of a range are those whose j is in it and whose i is in an earlier one.
    const std::size_t    m  = pi_v.size();
    const std::uint32_t *pi = pi_v.data(), *pj = pj_v.data();
    rebalance_shares(settings, nt);
    part_lo.assign(nt + 1, 0), part_k.assign(nt + 1, 0);
    part_lo[nt] = static_cast<std::uint32_t>(n), part_k[nt] = static_cast<std::uint32_t>(m);
    // Bonds: by their smaller end's range where they come in that order
    // (bonds_by_row, force_pass()), else in contiguous ranges of the same shares
    // (per-bond storage, then the bond lists: any split).
    const std::size_t    nb = bi_v.size();
    const std::uint32_t *bi = bi_v.data(), *bj = bj_v.data();
    const auto           row = [&](std::size_t k) { return std::min(bi[k], bj[k]); };
    part_b.assign(nt + 1, 0), part_b[nt] = static_cast<std::uint32_t>(nb);
    double before = 0; // pairs' share of the ranges before t
    for (int t = 1; t < nt; ++t)
      {
        before += settings.thread_shares[t - 1];
        const std::size_t target = std::min(m, static_cast<std::size_t>(before * static_cast<double>(m)));
        std::uint32_t     lo     = target < m ? pi[target] : static_cast<std::uint32_t>(n);
        lo                       = std::max(lo, part_lo[t - 1]);
        part_lo[t]               = lo;
        part_k[t]         = static_cast<std::uint32_t>(std::lower_bound(pi_v.begin(), pi_v.end(), lo) - pi_v.begin());
        std::size_t first = static_cast<std::size_t>(before * static_cast<double>(nb)); // the first bond of t
        if (bonds_by_row)
          for (std::size_t a = part_b[t - 1], b = nb; (first = a) < b;) // the first with row(k) >= lo
            {
              const std::size_t c = a + (b - a) / 2;
              (row(c) < lo ? a = c + 1 : b = c);
            }
        part_b[t] = static_cast<std::uint32_t>(std::min(nb, first));
      }
    std::vector<int> owner(n);
    for (int t = 0; t < nt; ++t)
      for (std::uint32_t q = part_lo[t]; q < part_lo[t + 1]; ++q)
        owner[q] = t;
    // Items [0, count) by the range that takes them (ascending index inside each
    // range): of_k(k) is that range, or -1 for an item of its own range.
    const auto by_range = [nt](std::size_t count, auto of_k, std::vector<std::uint32_t> &start,
                               std::vector<std::uint32_t> &items) {
      start.assign(nt + 1, 0);
      for (std::size_t k = 0; k < count; ++k)
        if (const int u = of_k(k); u >= 0)
          ++start[u + 1];
      for (int t = 0; t < nt; ++t)
        start[t + 1] += start[t];
      items.resize(start[nt]);
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t k = 0; k < count; ++k)
        if (const int u = of_k(k); u >= 0)
          items[fill[u]++] = static_cast<std::uint32_t>(k);
    };
    // A cross pair (bond) goes to the range of its larger end when the smaller
    // one is in an earlier range.
    const auto cross_of = [&](std::uint32_t smaller, std::uint32_t larger) {
      const int u = owner[larger];
      return smaller < part_lo[u] ? u : -1;
    };
    by_range(
        m, [&](std::size_t k) { return cross_of(pi[k], pj[k]); }, cross_start, cross);
    by_range(
        bonds_by_row ? nb : 0, [&](std::size_t k) { return cross_of(row(k), std::max(bi[k], bj[k])); }, cross_b_start,
        cross_b);
    part_threads = nt;
  }

  void TeamSchedule::rebalance_shares(ThreadSchedule &settings, int nt)
  {
    // A thread that took T_t seconds for its share s_t runs at s_t / T_t: the
    // new shares are proportional to the speeds (one step of the fixed point
    // that equalises the times), at least a tenth of the equal share each.
    const bool measured = settings.balance_threads && busy.size() == static_cast<std::size_t>(nt) && busy_steps >= 8 &&
                          settings.thread_shares.size() == busy.size() &&
                          std::all_of(busy.begin(), busy.end(), [](double b) { return b > 0; });
    if (measured)
      {
        double sum = 0;
        for (int t = 0; t < nt; ++t)
          sum += settings.thread_shares[t] /= busy[t];
        for (double &s : settings.thread_shares)
          s = std::max(s / sum, 0.1 / nt);
      }
    else if (settings.thread_shares.size() != static_cast<std::size_t>(nt) ||
             !std::all_of(settings.thread_shares.begin(), settings.thread_shares.end(), [](double s) { return s > 0; }))
      settings.thread_shares.assign(nt, 1.0 / nt);
    double sum = 0;
    for (const double s : settings.thread_shares)
      sum += s;
    for (double &s : settings.thread_shares)
      s /= sum;
    busy.assign(nt, 0.0), busy_steps = 0;
  }

  void TeamSchedule::start_force_pass(int threads)
  {
    if (cross_marks.size() < static_cast<std::size_t>(threads))
      cross_marks.resize(threads), drift_marks.resize(threads), bond_marks.resize(threads);
    if (++force_passes >= detail::PassMark::all_items) // the cross marks' progress keys need e < 2³²
      {
        for (auto *marks : {&cross_marks, &drift_marks, &bond_marks})
          for (detail::PassMark &m : *marks)
            m.publish(0);
        force_passes = 1;
      }
  }
} // namespace mhbs::micro::dem::detail
