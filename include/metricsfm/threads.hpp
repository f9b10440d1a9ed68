// Thread counts and a parallel loop shared by every stage, so that "0 = all cores" and the
// splitting of work mean the same thing everywhere.
#pragma once

#include <cstddef>
#include <functional>

namespace metricsfm {

// The number of worker threads for a requested count: `requested` when positive, else the
// machine's cores (at least 1).
int EffectiveThreads(int requested);

// Calls body(begin, end, worker) on up to `threads` threads (EffectiveThreads), each worker on one
// contiguous range of [0, n); ranges are at least `min_chunk` long, so small loops run inline.
// The split depends only on n, threads and min_chunk, so a body whose result depends only on its
// range is deterministic.
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t, std::size_t, int)>& body,
                 std::size_t min_chunk = 1024);

}  // namespace metricsfm
