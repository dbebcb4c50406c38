// The engine's own thread team for the parallel step: the calling thread and
// threads − 1 workers that stay alive and spin between steps. An OpenMP region
// per step cost a futex call on every fork and join, and on the shared hosts
// (page-table isolation without PCID) every system call flushes the TLB: one
// getppid() per step slowed a 10k-disk step on one thread by 4.5 %, an empty
// one-thread OpenMP region around its force loop by 9 % (the kick after it 2×).
// A step here makes no system call: the fork is a store, the join and the
// barriers spin on atomics; a worker idle for more than about a millisecond
// sleeps on a condition variable (the next run wakes it).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace mhbs::micro::dem::detail
{
  /// The calling thread's number and its team's size inside ThreadTeam::run()
  /// (0 and 1 outside).
  int thread_id();
  int team_size();
  /// Wall clock [s] (the busy times of the load balance).
  inline double wall_clock()
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }

  /// The CPU's spin-wait hint (x86 `pause`; nothing elsewhere).
  inline void cpu_pause()
  {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }

  /// Spins until `done()` (a pause per try), yielding after a while so that more
  /// threads than cores still make progress.
  template <class Done>
  void spin_until(const Done &done)
  {
    for (int spin = 0; !done(); ++spin)
      if (spin < 4000)
        cpu_pause();
      else
        std::this_thread::yield();
  }

  class ThreadTeam
  {
  public:
    /// The calling thread's team of `threads` (its workers are started on first
    /// use and live as long as the calling thread): each thread that steps
    /// systems has its own teams, so systems stepped from several threads at
    /// once never share workers.
    static ThreadTeam &of_this_thread(int threads);

    explicit ThreadTeam(int threads);
    ~ThreadTeam();
    ThreadTeam(const ThreadTeam &)            = delete;
    ThreadTeam &operator=(const ThreadTeam &) = delete;

    int size() const { return size_; }

    /// body(t) on every thread t of the team, the caller as thread 0; returns
    /// once every thread has returned, rethrowing the first exception thrown.
    template <class Body>
    void run(Body &body)
    {
      run_erased([](void *b, int t) { (*static_cast<Body *>(b))(t); }, &body);
    }

    /// For the threads of a run: none leaves before all have arrived.
    void barrier();

  private:
    using Job = void (*)(void *, int);
    void run_erased(Job job, void *context);
    void work(int t);
    void run_job(int t);

    int                      size_;
    Job                      job_     = nullptr;
    void                    *context_ = nullptr;
    std::vector<std::thread> workers_;

    struct alignas(64) Mark
    {
      std::atomic<std::uint64_t> value{0};
    };
    alignas(64) std::atomic<std::uint64_t> epoch_{0}; // runs started; a worker runs when it moves
    std::unique_ptr<Mark[]> done_;                    // per worker: the last run it finished
    alignas(64) std::atomic<int> arrived_{0};         // barrier: threads arrived
    alignas(64) std::atomic<std::uint64_t> generation_{0};
    alignas(64) std::atomic<int> sleepers_{0};
    std::atomic<bool>       stop_{false};
    std::mutex              mutex_;
    std::condition_variable wake_;
    std::mutex              failure_mutex_;
    std::exception_ptr      failure_;
  };

  /// ThreadTeam::barrier() of the team running the calling thread (nothing outside a run).
  void team_barrier();

  /// OpenMP's `single` for the threads of a run: thread 0 runs `f`, and no
  /// thread leaves before it has.
  template <class F>
  void team_single(F &&f)
  {
    if (thread_id() == 0)
      f();
    team_barrier();
  }

  /// Per-thread counters of a run, one cache line each (summed after it).
  class TeamCounts
  {
  public:
    struct alignas(64) Counts
    {
      std::uint64_t touching = 0, evals = 0, broken = 0;
    };
    explicit TeamCounts(int threads)
      : counts_(static_cast<std::size_t>(threads))
    {}
    Counts &operator[](int t) { return counts_[static_cast<std::size_t>(t)]; }
    void    sum(std::uint64_t &touching, std::uint64_t &evals, std::uint64_t &broken) const
    {
      for (const Counts &c : counts_)
        touching += c.touching, evals += c.evals, broken += c.broken;
    }

  private:
    std::vector<Counts> counts_;
  };
} // namespace mhbs::micro::dem::detail
