// A one-sided handoff between the threads of the engine's parallel step.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "micro/dem/thread_team.h"

namespace mhbs::micro::dem::detail
{
  /// A thread's "my part of pass E is written" mark, on its own cache line: the
  /// writer stores E with release, a reader that sees ≥ E sees what the writer
  /// wrote before it — where a barrier would make the writer wait for the
  /// reader too. Copies start unmarked (a copied system has run no pass yet).
  struct alignas(64) PassMark
  {
    std::atomic<std::uint64_t> pass{0};
    PassMark() = default;
    PassMark(const PassMark &) {}
    PassMark &operator=(const PassMark &)
    {
      pass.store(0, std::memory_order_relaxed);
      return *this;
    }
    void publish(std::uint64_t e) { pass.store(e, std::memory_order_release); }
    void wait_for(std::uint64_t e) const
    {
      // The mark is due within microseconds: spin (a yield is a system call).
      spin_until([&] { return pass.load(std::memory_order_acquire) >= e; });
    }

    /// Progress inside a pass, for a writer that stores its items in ascending
    /// order: publish(e, k) says "of pass e, every item below k is written"
    /// (all_items: the whole part), so a reader waits for the items it needs,
    /// not for the whole part. The mark holds e·2³² + k, ordered like (e, k):
    /// the pass numbers stay below 2³² (TeamSchedule::start_force_pass() restarts them).
    static constexpr std::uint32_t all_items = 0xffffffffu;
    static constexpr std::uint64_t progress(std::uint64_t e, std::uint32_t k) { return e << 32 | k; }
    void                           publish(std::uint64_t e, std::uint32_t k) { publish(progress(e, k)); }
    void                           wait_for(std::uint64_t e, std::uint32_t k) const { wait_for(progress(e, k)); }
  };

  /// A barrier of marks: thread t of nt marks pass e and waits for every other
  /// thread's mark. No shared counter (no read-modify-write that both cores fight
  /// for a cache line over): on two threads one store and one load each, about a
  /// third of a GOMP barrier's cost on this host.
  inline void mark_and_wait(std::vector<PassMark> &marks, int t, int nt, std::uint64_t e)
  {
    marks[std::size_t(t)].publish(e);
    for (int u = 0; u < nt; ++u)
      if (u != t)
        marks[std::size_t(u)].wait_for(e);
  }
} // namespace mhbs::micro::dem::detail
