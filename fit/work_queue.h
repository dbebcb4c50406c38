// Independent items of a plan (campaign samples, validation runs) run by
// parallel workers: each worker takes the next unfinished item until none is
// left or `stop_after` items have been started (0: no limit), the items already
// finished (resumed) included. An item's result depends only on the item, not
// on the worker that ran it. No files: the caller records checkpoints.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mhbs::fit
{
  /// `run(plan[i])` replaces plan[i] and sets finished[i]; after each, under the
  /// queue's lock (one call at a time), `after_each(i)` (e.g. a checkpoint). The
  /// first failure is rethrown once every worker has stopped.
  template <class Item>
  void run_work_queue(std::vector<Item> &plan, std::vector<bool> &finished, long workers, std::size_t stop_after,
                      const std::function<Item(const Item &)> &run, const std::function<void(std::size_t)> &after_each)
  {
    std::mutex         lock;
    std::exception_ptr failure;
    std::size_t        next = 0, started = std::size_t(std::count(finished.begin(), finished.end(), true));
    const auto         take = [&](std::size_t &i) {
      std::lock_guard<std::mutex> g(lock);
      while (next < plan.size() && finished[next])
        ++next;
      if (failure || next >= plan.size() || (stop_after > 0 && started >= stop_after))
        return false;
      i = next++, ++started;
      return true;
    };
    const auto work = [&] {
      std::size_t i;
      while (take(i))
        try
          {
            Item                        item = run(plan[i]);
            std::lock_guard<std::mutex> g(lock);
            plan[i] = std::move(item), finished[i] = true;
            if (after_each)
              after_each(i);
          }
        catch (...)
          {
            std::lock_guard<std::mutex> g(lock);
            if (!failure)
              failure = std::current_exception();
            return;
          }
    };
    std::vector<std::thread> pool;
    for (long w = 1; w < workers; ++w)
      pool.emplace_back(work);
    work();
    for (auto &t : pool)
      t.join();
    if (failure)
      std::rethrow_exception(failure);
  }
} // namespace mhbs::fit
