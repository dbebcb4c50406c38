// The DEM engine's thread team (micro/dem/thread_team.h): every thread runs a
// job once, barriers order the threads' writes, an exception reaches the
// caller, an idle (sleeping) team wakes for the next run, and teams of
// different calling threads do not mix. A broken barrier or a lost wake-up
// shows as a wrong sum or a hang (the ctest timeout).
#include "micro/dem/thread_team.h"
#include "micro/numerical_failure.h"

#include <gtest/gtest.h>

#include <chrono>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace mhbs::micro::dem::detail;

TEST(ThreadTeam, EveryThreadRunsTheJobOnceWithItsNumber)
{
  EXPECT_EQ(thread_id(), 0);
  EXPECT_EQ(team_size(), 1);
  for (const int n : {1, 2, 3})
    {
      ThreadTeam           &team = ThreadTeam::of_this_thread(n);
      std::vector<int>      ran(n, 0), size(n, 0);
      const std::thread::id caller      = std::this_thread::get_id();
      bool                  caller_is_0 = false;
      auto                  body        = [&](int t) {
        ran[t] += 1, size[t] = team_size();
        EXPECT_EQ(thread_id(), t);
        if (t == 0)
          caller_is_0 = std::this_thread::get_id() == caller;
      };
      for (int r = 0; r < 100; ++r)
        team.run(body);
      for (int t = 0; t < n; ++t)
        EXPECT_EQ(ran[t], 100) << n << " threads, thread " << t;
      EXPECT_EQ(size, std::vector<int>(n, n));
      EXPECT_TRUE(caller_is_0);
      EXPECT_EQ(thread_id(), 0); // restored after the runs
      EXPECT_EQ(team_size(), 1);
    }
}

// Each thread writes its slot, meets the others at the barrier and reads every
// slot: without the barrier's ordering some reads see the previous round.
TEST(ThreadTeam, BarrierOrdersTheThreadsWrites)
{
  for (const int n : {2, 3})
    {
      ThreadTeam       &team = ThreadTeam::of_this_thread(n);
      std::vector<long> slot(n, 0), seen(n, 0);
      long              wrong = 0;
      auto              body  = [&](int t) {
        for (long round = 1; round <= 2000; ++round)
          {
            slot[t] = round;
            team_barrier();
            long s = 0;
            for (int u = 0; u < n; ++u)
              s += slot[u];
            if (s != n * round)
              ++seen[t];
            team_barrier(); // nobody writes the next round before all have read
          }
      };
      team.run(body);
      wrong = std::accumulate(seen.begin(), seen.end(), 0L);
      EXPECT_EQ(wrong, 0) << n << " threads";
    }
}

TEST(ThreadTeam, AnExceptionOfAWorkerReachesTheCallerAndTheTeamStaysUsable)
{
  ThreadTeam &team = ThreadTeam::of_this_thread(2);
  auto        fail = [](int t) {
    if (t == 1)
      throw std::runtime_error("worker failed");
  };
  EXPECT_THROW(team.run(fail), std::runtime_error);
  int  sum = 0;
  auto add = [&](int t) {
    if (t == 1)
      sum += 1;
  };
  team.run(add);
  EXPECT_EQ(sum, 1);
}

// A numerical failure on a worker (a too-large RVE increment) reaches the
// caller as a NumericalFailure with its message: the caller cuts the step back
// for it and for nothing else.
TEST(ThreadTeam, AWorkersExceptionKeepsItsTypeAndMessage)
{
  ThreadTeam &team            = ThreadTeam::of_this_thread(2);
  auto        numerical_fault = [](int t) {
    if (t == 1)
      throw mhbs::NumericalFailure("periodic cell narrower than twice the interaction reach");
  };
  try
    {
      team.run(numerical_fault);
      FAIL() << "nothing was rethrown";
    }
  catch (const mhbs::NumericalFailure &e)
    {
      EXPECT_STREQ(e.what(), "periodic cell narrower than twice the interaction reach");
    }
  auto bug = [](int t) {
    if (t == 1)
      throw std::out_of_range("a bug");
  };
  EXPECT_THROW(team.run(bug), std::out_of_range);
}

// Idle for longer than the workers spin (about a millisecond), they sleep; the
// next run must wake them (a lost wake-up hangs here).
TEST(ThreadTeam, IdleTeamWakesForTheNextRun)
{
  ThreadTeam      &team = ThreadTeam::of_this_thread(2);
  std::vector<int> ran(2, 0);
  auto             body = [&](int t) { ++ran[t]; };
  for (int r = 0; r < 20; ++r)
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(r % 2 ? 30 : 0));
      team.run(body);
    }
  EXPECT_EQ(ran, std::vector<int>(2, 20));
}

// Two calling threads with a team each, at the same time: every job counts in
// its own team only.
TEST(ThreadTeam, CallingThreadsHaveTeamsOfTheirOwn)
{
  std::vector<long> totals(2, 0);
  auto              caller = [&](int c) {
    ThreadTeam       &team = ThreadTeam::of_this_thread(2);
    std::vector<long> part(2, 0);
    auto              body = [&](int t) { part[t] += t + 1; };
    for (int r = 0; r < 500; ++r)
      team.run(body);
    totals[c] = part[0] + part[1];
  };
  std::thread a(caller, 0), b(caller, 1);
  a.join(), b.join();
  EXPECT_EQ(totals, std::vector<long>(2, 1500));
}
