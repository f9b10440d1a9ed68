// Throughput of the segmentation front end (voxelising + normals + region growing) on a generated
// room scan or a given cloud, against the stock PCL pipeline (VoxelGrid, NormalEstimationOMP,
// RegionGrowing with its serial neighbour search) run on the same points in the same process.
// Usage: bench_segment [--spacing METRES | --cloud FILE] [--threads N] [--repeat R] [--no-reference]
// Prints one "key value" per line; peak_rss_mb is the process's peak resident memory.
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "metricsfm/align.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/segment.hpp"
#include "metricsfm/synth.hpp"

using namespace metricsfm;
using Clock = std::chrono::steady_clock;

namespace {

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// CPU seconds of the whole process (all threads): on a busy shared machine the wall clock
// measures the neighbours too.
double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The same three steps with PCL's stock classes and the same voxel size and k.
double PclReference(const PointCloud& cloud, double voxel, const SegmentOptions& so, int threads, std::size_t* regions) {
  const int k = so.k_neighbors;
  const auto t0 = Clock::now();
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>), vox(new pcl::PointCloud<pcl::PointXYZ>);
  in->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    (*in)[i] = pcl::PointXYZ(cloud.positions[i].x(), cloud.positions[i].y(), cloud.positions[i].z());
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(in);
  vg.setLeafSize(static_cast<float>(voxel), static_cast<float>(voxel), static_cast<float>(voxel));
  vg.filter(*vox);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(vox);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNumberOfThreads(static_cast<unsigned>(threads));
  ne.setInputCloud(vox);
  ne.setSearchMethod(tree);
  ne.setKSearch(k);
  ne.compute(*normals);
  for (auto& n : *normals)
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.curvature)) n.normal_x = n.normal_y = n.normal_z = 0, n.curvature = 1;
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
  rg.setMinClusterSize(static_cast<pcl::uindex_t>(so.min_segment_voxels));
  rg.setSearchMethod(tree);
  rg.setNumberOfNeighbours(static_cast<unsigned>(k));
  rg.setInputCloud(vox);
  rg.setInputNormals(normals);
  rg.setSmoothnessThreshold(static_cast<float>(so.smoothness_deg * M_PI / 180));
  rg.setCurvatureThreshold(static_cast<float>(so.curvature));
  std::vector<pcl::PointIndices> clusters;
  rg.extract(clusters);
  *regions = clusters.size();
  return Seconds(t0);
}

}  // namespace

int main(int argc, char** argv) {
  double spacing = 0.01;
  std::string file;
  int threads = 2, repeat = 3;
  bool reference = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--spacing" && i + 1 < argc) spacing = std::atof(argv[++i]);
    else if (a == "--cloud" && i + 1 < argc) file = argv[++i];
    else if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--no-reference") reference = false;
    else {
      std::fprintf(stderr, "usage: bench_segment [--spacing M | --cloud FILE] [--threads N] [--repeat R] [--no-reference]\n");
      return 2;
    }
  }
  Progress::SetEnabled(false);
  PointCloud cloud;
  if (!file.empty()) {
    cloud = ReadPointCloud(file);
  } else {
    SynthConfig cfg = SynthPreset("default");
    cfg.seed = 2;
    cloud = SampleScan(GenerateScene(cfg), spacing);
    cloud.normals.clear();
    cloud.fields.clear();
  }
  const SegmentOptions defaults;
  geometry::PlaneAnalysisOptions ao =  // as SegmentPlanes runs it
      geometry::PlaneAnalysisOptionsOf(defaults, defaults.voxel_factor, defaults.min_segment_voxels);
  ao.threads = threads;
  std::vector<double> front, seg, full, ref, front_cpu, t_sp, t_vx, t_nm, t_rg;
  std::size_t regions = 0, ref_regions = 0, voxels = 0;
  double voxel = 0;
  for (int r = 0; r < repeat; ++r) {
    auto t0 = Clock::now();
    const double c0 = CpuSeconds();
    const geometry::PlaneAnalysis a = geometry::AnalysePlanes(cloud.positions, ao, "bench");
    front.push_back(Seconds(t0));
    front_cpu.push_back(CpuSeconds() - c0);
    t_sp.push_back(a.t_spacing);
    t_vx.push_back(a.t_voxels);
    t_nm.push_back(a.t_normals);
    t_rg.push_back(a.t_regions);
    regions = a.regions.size();
    voxels = a.voxels.size();
    voxel = a.voxel;
    SegmentOptions so;
    so.threads = threads;
    t0 = Clock::now();
    SegmentPlanes(cloud, so);
    seg.push_back(Seconds(t0));
    AlignOptions alo;
    alo.threads = threads;
    t0 = Clock::now();
    AlignAndSegment(cloud, nullptr, alo, so, "bench");
    full.push_back(Seconds(t0));
    if (reference) ref.push_back(PclReference(cloud, voxel, defaults, threads, &ref_regions));
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double n = static_cast<double>(cloud.size());
  std::printf("points %zu\nvoxels %zu\nvoxel_size %.5g\nregions %zu\nthreads %d\nrepeats %d\n", cloud.size(), voxels,
              voxel, regions, threads, repeat);
  std::printf("front_end_s %.3f\nfront_end_mpts_per_s %.3f\n", Median(front), n / Median(front) / 1e6);
  std::printf("front_end_cpu_s %.3f\nfront_end_mpts_per_cpu_s %.3f\n", Median(front_cpu), n / Median(front_cpu) / 1e6);
  std::printf("step_spacing_s %.3f\nstep_voxels_s %.3f\nstep_normals_s %.3f\nstep_region_growing_s %.3f\n", Median(t_sp),
              Median(t_vx), Median(t_nm), Median(t_rg));
  std::printf("segment_planes_s %.3f\nsegment_planes_mpts_per_s %.3f\n", Median(seg), n / Median(seg) / 1e6);
  std::printf("align_and_segment_s %.3f\nalign_and_segment_mpts_per_s %.3f\n", Median(full), n / Median(full) / 1e6);
  if (reference)
    std::printf("pcl_reference_s %.3f\npcl_reference_mpts_per_s %.3f\npcl_reference_regions %zu\nspeedup_vs_pcl %.2f\n",
                Median(ref), n / Median(ref) / 1e6, ref_regions, Median(ref) / Median(front));
  std::printf("peak_rss_mb %.1f\nbytes_per_point %.0f\n", static_cast<double>(ru.ru_maxrss) / 1024.0,
              static_cast<double>(ru.ru_maxrss) * 1024.0 / n);
  return 0;
}
