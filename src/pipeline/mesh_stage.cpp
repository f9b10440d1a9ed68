#include "metricsfm/pipeline/mesh_stage.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "metricsfm/error.hpp"
#include "metricsfm/geometry/kdtree.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/pipeline/artifacts.hpp"
#include "metricsfm/pipeline/colmap_runner.hpp"
#include "metricsfm/stopwatch.hpp"
#include "metricsfm/temp_files.hpp"
#include "metricsfm/threads.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// "element face N" of a PLY header (0 when there is none).
std::size_t FaceCount(const fs::path& ply) {
  std::ifstream in(ply, std::ios::binary);
  for (std::string line; std::getline(in, line) && line.rfind("end_header", 0) != 0;) {
    std::istringstream words(line);
    std::string element, name;
    std::size_t n = 0;
    if (words >> element >> name >> n && element == "element" && name == "face") return n;
  }
  return 0;
}

// The distances from the mesh's vertices to the cloud: median, p99 and the share beyond far_m.
void CheckAgainstCloud(const PointCloud& mesh_vertices, const PointCloud& cloud, double far_m, MeshSummary& s) {
  const geometry::KdTree tree(cloud.positions);
  std::vector<double> d(mesh_vertices.size());
  ParallelFor(d.size(), 0, [&](std::size_t begin, std::size_t end, int) {
    for (std::size_t i = begin; i < end; ++i) {
      float sq = 0;
      tree.Nearest(mesh_vertices.positions[i], sq);
      d[i] = std::sqrt(static_cast<double>(sq));
    }
  });
  std::size_t far = 0;
  for (double x : d) far += x > far_m;
  s.far_fraction = d.empty() ? 0 : static_cast<double>(far) / static_cast<double>(d.size());
  std::sort(d.begin(), d.end());
  s.median_distance_m = d.empty() ? 0 : d[d.size() / 2];
  s.p99_distance_m = d.empty() ? 0 : d[std::min(d.size() - 1, d.size() * 99 / 100)];
}

// One sample per `spacing` voxel: the centroid of its points, their mean colour and normal (the
// normals all face the cameras that saw them, so they agree within a voxel).
PointCloud VoxelSamples(const PointCloud& cloud, double spacing) {
  struct Sum {
    Eigen::Vector3d x = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::unordered_map<std::uint64_t, Sum> voxels;
  voxels.reserve(cloud.size());
  std::vector<std::uint64_t> order;  // first appearance: the same cloud gives the same samples
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.positions[i].cast<double>();
    std::uint64_t key = 0;
    for (int k = 0; k < 3; ++k) key = key * 2097152u + static_cast<std::uint64_t>(std::floor(p[k] / spacing) + 1048576.0) % 2097152u;
    auto [it, fresh] = voxels.try_emplace(key);
    if (fresh) order.push_back(key);
    Sum& v = it->second;
    v.x += p;
    v.n += cloud.normals[i].cast<double>();
    if (cloud.has_colors()) v.c += Eigen::Vector3d(cloud.colors[i][0], cloud.colors[i][1], cloud.colors[i][2]);
    ++v.count;
  }
  PointCloud out;
  out.reserve(order.size());
  for (std::uint64_t key : order) {
    const Sum& v = voxels[key];
    if (v.n.squaredNorm() == 0) continue;  // normals that cancel: no orientation to give Poisson
    out.positions.push_back((v.x / v.count).cast<float>());
    out.normals.push_back(v.n.normalized().cast<float>());
    if (cloud.has_colors()) {
      const Eigen::Vector3d c = v.c / v.count;
      out.colors.push_back({static_cast<std::uint8_t>(std::lround(c.x())), static_cast<std::uint8_t>(std::lround(c.y())),
                            static_cast<std::uint8_t>(std::lround(c.z()))});
    }
  }
  return out;
}

}  // namespace

void MeshOptions::Check() const {
  CheckRange("--mesh-depth", depth, 5, 14);
  CheckRange("--mesh-trim", trim, 0.0, 20.0);
  CheckPositive("MeshOptions.far_m", far_m);
  CheckNonNegative("--mesh-spacing", sample_spacing_m);
  CheckThreads("--threads", threads);
}

OptionList MeshOptions::ToList() const {
  OptionList l;
  l.Add("depth", depth).Add("trim", trim).Add("far_m", far_m).Add("sample_spacing_m", sample_spacing_m);
  return l;
}

MeshSummary RunMesh(const MeshOptions& o, Workspace& ws) {
  o.Check();
  const Stopwatch clock;
  const fs::path cloud_file = ws.metric() / "fused.ply";
  if (fs::is_regular_file(ws.transform()) && !ReadTransformJson(ws.transform()).metric())
    throw Error(ErrorKind::kScaleUndetermined, "no metric model to mesh: the scale is undetermined");
  if (!fs::is_regular_file(cloud_file)) ThrowBadInput(cloud_file.string(), "", "missing: run 'metricsfm scale' first");
  const std::string fp = Fingerprint(FileFingerprint(cloud_file) + "|" + o.ToList().Text());
  MeshSummary s;
  s.mesh = ws.mesh();
  const PointCloud cloud = ReadPly(cloud_file);
  if (!cloud.has_normals()) ThrowBadInput(cloud_file.string(), "", "has no normals: Poisson meshing needs them");
  if (!o.force && ws.StageDone("mesh", fp) && fs::is_regular_file(ws.mesh())) {
    s.resumed = true;
  } else {
    ws.ClearStage("mesh");
    const fs::path tmp = ws.metric() / "mesh.tmp.ply", samples = ws.metric() / "mesh_samples.tmp.ply";
    TempFiles temp({tmp, samples});
    if (o.sample_spacing_m > 0) WritePly(VoxelSamples(cloud, o.sample_spacing_m), samples);
    const ColmapRunner colmap(ws.log_dir(), o.colmap);
    ColmapRunOptions run;
    run.echo = o.verbose;
    colmap.Run("poisson_mesher", "poisson_mesher",
               {"--input_path", (o.sample_spacing_m > 0 ? samples : cloud_file).string(), "--output_path", tmp.string(),
                "--PoissonMeshing.depth",
                std::to_string(o.depth), "--PoissonMeshing.trim", std::to_string(o.trim),
                "--PoissonMeshing.num_threads", std::to_string(EffectiveThreads(o.threads))},
               run);
    if (!fs::is_regular_file(tmp) || FaceCount(tmp) == 0)
      throw Error(ErrorKind::kReconstructionFailed, "mesh: poisson_mesher returned an empty mesh at depth " +
                                                        std::to_string(o.depth) + ", trim " + std::to_string(o.trim) +
                                                        " (lower --mesh-trim; log: " + (ws.log_dir() / "poisson_mesher.log").string() + ")");
    fs::rename(tmp, ws.mesh());
    std::error_code ec;
    fs::remove(samples, ec);
    temp.Commit();
  }
  s.faces = FaceCount(ws.mesh());
  const PointCloud vertices = ReadPly(ws.mesh());
  s.vertices = vertices.size();
  CheckAgainstCloud(vertices, cloud, o.far_m, s);
  s.seconds = clock.Seconds();
  if (s.resumed) {
    ws.RecordResumed("mesh");
    return s;
  }
  ws.RecordStage("mesh",
                 {{"seconds", s.seconds}, {"vertices", static_cast<double>(s.vertices)}, {"faces", static_cast<double>(s.faces)},
                  {"median_vertex_distance_m", s.median_distance_m}, {"p99_vertex_distance_m", s.p99_distance_m},
                  {"far_vertex_fraction", s.far_fraction}},
                 o.ToList());
  ws.MarkStageDone("mesh", fp);
  return s;
}

}  // namespace metricsfm
