// The calling thread's number and its team's size inside an OpenMP region
// (0 and 1 when built without OpenMP) and a wall clock, for the engine's
// one-region step.
#pragma once

#ifdef _OPENMP
#include <omp.h>
#else
#include <chrono>
#endif

namespace mhbs::micro::dem::detail
{
#ifdef _OPENMP
  inline int    thread_id() { return omp_get_thread_num(); }
  inline int    team_size() { return omp_get_num_threads(); }
  inline double wall_clock() { return omp_get_wtime(); } // [s]
#else
  inline int    thread_id() { return 0; }
  inline int    team_size() { return 1; }
  inline double wall_clock()
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
#endif
} // namespace mhbs::micro::dem::detail
