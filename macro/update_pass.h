// The contract of a pass over many material points: a numerical failure is a
// point's failed status (the load step is cut back); any other exception is an
// error of the run, kept with its type for the caller to rethrow.
#pragma once

#include "macro/material_point.h"
#include "micro/numerical_failure.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <vector>

namespace mhbs::macro
{
  /// model.update(): a NumericalFailure is the failed status with a halved step
  /// (a smaller step may cure it); every other exception propagates.
  inline MaterialResponse update_or_fail(MaterialPoint &model, const Mandel6 &d_strain, TangentRequest tangent)
  {
    try
      {
        return model.update(d_strain, tangent);
      }
    catch (const NumericalFailure &)
      {
        MaterialResponse r;
        r.status = UpdateStatus::failed;
        return r;
      }
  }

  /// f(i) for every i < n on `threads` OpenMP threads (dynamic chunks of
  /// `chunk`). An exception must not leave the region: the first one in item
  /// order is returned with its type, null if none. After a failure the items
  /// beyond it are skipped, those before it still run, so the one returned is
  /// the same for any thread count.
  template <class F>
  std::exception_ptr first_exception(long n, unsigned threads, int chunk, F &&f)
  {
    std::vector<std::exception_ptr> errors(n);
    std::atomic<long>               first_failed{n};
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, chunk) num_threads(std::max(1u, threads))
#endif
    for (long i = 0; i < n; ++i)
      try
        {
          if (i < first_failed.load(std::memory_order_relaxed))
            f(i);
        }
      catch (...)
        {
          errors[i] = std::current_exception();
          for (long k = first_failed.load(); i < k && !first_failed.compare_exchange_weak(k, i);)
            ;
        }
    (void)chunk;
    for (auto &e : errors)
      if (e)
        return e;
    return nullptr;
  }
} // namespace mhbs::macro
