#include "micro/dem/thread_team.h"

namespace mhbs::micro::dem::detail
{
  namespace
  {
    thread_local int         tl_id = 0, tl_size = 1;
    thread_local ThreadTeam *tl_team = nullptr;

    /// Sets the calling thread's place in a run, restoring the previous one at the end.
    struct InRun
    {
      int         id, size;
      ThreadTeam *team;
      InRun(ThreadTeam *t, int i, int n)
        : id(tl_id)
        , size(tl_size)
        , team(tl_team)
      {
        tl_id = i, tl_size = n, tl_team = t;
      }
      ~InRun() { tl_id = id, tl_size = size, tl_team = team; }
    };
  } // namespace

  int thread_id() { return tl_id; }
  int team_size() { return tl_size; }

  void team_barrier()
  {
    if (tl_team)
      tl_team->barrier();
  }

  ThreadTeam &ThreadTeam::of_this_thread(int threads)
  {
    thread_local std::vector<std::unique_ptr<ThreadTeam>> teams;
    if (teams.size() <= static_cast<std::size_t>(threads))
      teams.resize(threads + 1);
    if (!teams[threads])
      teams[threads] = std::make_unique<ThreadTeam>(threads);
    return *teams[threads];
  }

  ThreadTeam::ThreadTeam(int threads)
    : size_(threads < 1 ? 1 : threads)
    , done_(new Mark[size_])
  {
    for (int t = 1; t < size_; ++t)
      workers_.emplace_back([this, t] { work(t); });
  }

  ThreadTeam::~ThreadTeam()
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true);
      epoch_.fetch_add(1);
    }
    wake_.notify_all();
    for (std::thread &w : workers_)
      w.join();
  }

  void ThreadTeam::run_job(int t)
  {
    try
      {
        job_(context_, t);
      }
    catch (...)
      {
        std::lock_guard<std::mutex> lock(failure_mutex_);
        if (!failure_)
          failure_ = std::current_exception();
      }
  }

  void ThreadTeam::work(int t)
  {
    std::uint64_t seen = 0;
    for (;;)
      {
        // Spin for the next run (steps follow each other within microseconds),
        // then sleep: seq_cst on sleepers_ and epoch_ so that run() either sees
        // this sleeper or this worker sees the new epoch (no lost wake-up).
        for (int spin = 0; epoch_.load(std::memory_order_acquire) == seen; ++spin)
          if (spin < 4000)
            cpu_pause();
          else if (spin < 5000)
            std::this_thread::yield();
          else
            {
              sleepers_.fetch_add(1);
              {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return epoch_.load() != seen; });
              }
              sleepers_.fetch_sub(1);
            }
        seen = epoch_.load(std::memory_order_acquire);
        if (stop_.load())
          return;
        {
          InRun in(this, t, size_);
          run_job(t);
        }
        done_[t].value.store(seen, std::memory_order_release);
      }
  }

  void ThreadTeam::run_erased(Job job, void *context)
  {
    job_ = job, context_ = context; // published by the epoch's store
    const std::uint64_t e = epoch_.load(std::memory_order_relaxed) + 1;
    epoch_.store(e);
    if (sleepers_.load() > 0)
      {
        std::lock_guard<std::mutex> lock(mutex_);
        wake_.notify_all();
      }
    {
      InRun in(this, 0, size_);
      run_job(0);
    }
    for (int t = 1; t < size_; ++t)
      spin_until([&] { return done_[t].value.load(std::memory_order_acquire) >= e; });
    if (failure_)
      {
        std::exception_ptr f;
        std::swap(f, failure_);
        std::rethrow_exception(f);
      }
  }

  void ThreadTeam::barrier()
  {
    // Sense reversal: the last to arrive resets the count and moves the generation.
    const std::uint64_t g = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1)
      {
        arrived_.store(0, std::memory_order_relaxed);
        generation_.store(g + 1, std::memory_order_release);
      }
    else
      spin_until([&] { return generation_.load(std::memory_order_acquire) != g; });
  }
} // namespace mhbs::micro::dem::detail
