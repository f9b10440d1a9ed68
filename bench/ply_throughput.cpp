// PLY read/write throughput on a large cloud (default 10 M points with normals and colours,
// 27 bytes each), against PCL's PLY reader on the same file in the same run.
// Usage: bench_ply_throughput [points] [runs] [dir]
// Prints one line per measurement and a summary with medians; docs/benchmarks.md records it.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "metricsfm/io/point_cloud.hpp"

using namespace metricsfm;
namespace fs = std::filesystem;

namespace {

double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::stoul(argv[1]) : 10'000'000;
  const int runs = argc > 2 ? std::stoi(argv[2]) : 3;
  const fs::path dir = argc > 3 ? fs::path(argv[3]) : fs::temp_directory_path();
  const fs::path file = dir / "metricsfm-bench.ply";

  PointCloud cloud;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-10, 10);
  cloud.positions.resize(n);
  cloud.normals.resize(n);
  cloud.colors.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cloud.positions[i] = {u(rng), u(rng), u(rng)};
    cloud.normals[i] = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
    cloud.colors[i] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8), 9};
  }

  std::vector<double> write_s, read_s, pcl_s;
  std::size_t bytes = 0;
  for (int r = 0; r < runs; ++r) {
    write_s.push_back(Seconds([&] { WritePly(cloud, file); }));
    bytes = fs::file_size(file);
    std::size_t got = 0;
    read_s.push_back(Seconds([&] { got = ReadPly(file).size(); }));
    if (got != n) {
      std::fprintf(stderr, "read %zu points, wrote %zu\n", got, n);
      return 1;
    }
    pcl::PCLPointCloud2 blob;
    pcl_s.push_back(Seconds([&] { pcl::io::loadPLYFile(file.string(), blob); }));
    std::printf("run %d: write %.3f s, read %.3f s, pcl read %.3f s\n", r + 1, write_s.back(), read_s.back(),
                pcl_s.back());
  }
  fs::remove(file);
  const double mb = static_cast<double>(bytes) / 1e6;
  std::printf("points: %zu, file: %.1f MB (binary little endian, xyz + normal + rgb)\n", n, mb);
  std::printf("metricsfm write: median %.3f s = %.0f MB/s\n", Median(write_s), mb / Median(write_s));
  std::printf("metricsfm read:  median %.3f s = %.0f MB/s (%.1f M points/s)\n", Median(read_s), mb / Median(read_s),
              static_cast<double>(n) / 1e6 / Median(read_s));
  std::printf("pcl::io::loadPLYFile read: median %.3f s = %.0f MB/s\n", Median(pcl_s), mb / Median(pcl_s));
  std::printf("read ratio metricsfm / pcl (time): %.2f\n", Median(read_s) / Median(pcl_s));
  return 0;
}
