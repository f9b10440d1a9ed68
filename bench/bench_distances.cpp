// Nearest-neighbour distances both ways between two clouds of N points (default 1 M each),
// as Evaluate computes them. Usage: bench_eval_distances [N] [threads]; prints seconds.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "metricsfm/eval.hpp"

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  // Two noisy samplings of the same room-sized box surface (walls, floor, ceiling), as a model
  // and a scan would be.
  auto sample = [](std::size_t count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    std::normal_distribution<float> noise(0, 0.01f);
    std::vector<Eigen::Vector3f> pts(count);
    const Eigen::Vector3f size(6, 5, 2.8f);
    for (auto& p : pts) {
      const int face = static_cast<int>(u(rng) * 6) % 6, axis = face / 2;
      p = Eigen::Vector3f(u(rng), u(rng), u(rng)).cwiseProduct(size);
      p[axis] = (face % 2) ? size[axis] : 0.0f;
      p += Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    }
    return pts;
  };
  const auto a = sample(n, 1), b = sample(n, 2);
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  const auto dab = metricsfm::NearestDistances(a, b, threads);
  const auto dba = metricsfm::NearestDistances(b, a, threads);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const auto st = metricsfm::Summarize(dab);
  std::printf("points %zu vs %zu, threads %d: both directions (2 tree builds + %zu queries) %.2f s wall, %.2f s CPU (median distance %.4f m)\n",
              n, n, threads, dab.size() + dba.size(), s, cpu, st.median);
  return 0;
}
