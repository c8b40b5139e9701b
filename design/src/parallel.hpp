#pragma once
/// @file parallel.hpp (private to design)
/// Parallel loops of the design (TBB, decision 104). Bodies write only their own index's slot, so
/// every result is reduced afterwards in index order: the outcome does not depend on the number
/// of threads or the schedule (the same bytes on 1 or 64 cores).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace tubewalk::design::detail {

/// Calls body(i) for i in [0, count), in parallel. Exceptions thrown by a body (e.g. the time
/// budget's) are rethrown in the caller.
template <class Body>
void parallelFor(long count, const Body& body) {
  if (count <= 0) return;
  tbb::parallel_for(tbb::blocked_range<long>(0, count), [&](const tbb::blocked_range<long>& range) {
    for (long i = range.begin(); i != range.end(); ++i) body(i);
  });
}

}  // namespace tubewalk::design::detail
