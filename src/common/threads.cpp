#include "metricsfm/threads.hpp"

#include <algorithm>
#include <thread>
#include <vector>

namespace metricsfm {

int EffectiveThreads(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t, std::size_t, int)>& body,
                 std::size_t min_chunk) {
  const std::size_t by_size = std::max<std::size_t>(1, (n + min_chunk - 1) / std::max<std::size_t>(1, min_chunk));
  const int t = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(EffectiveThreads(threads)), by_size));
  if (t <= 1) {
    body(0, n, 0);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + static_cast<std::size_t>(t) - 1) / static_cast<std::size_t>(t);
  for (int i = 0; i < t; ++i) {
    const std::size_t a = std::min(n, chunk * static_cast<std::size_t>(i)), b = std::min(n, a + chunk);
    pool.emplace_back(body, a, b, i);
  }
  for (auto& th : pool) th.join();
}

}  // namespace metricsfm
