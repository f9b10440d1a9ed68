// Registration: PCL's normals, FPFH features and RANSAC, and our point-to-plane ICP on the
// k-d tree of kdtree.cpp.
// GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads as PCL's SVD estimator
// instantiates them (PCL's code, not ours).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#pragma GCC diagnostic pop

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <unordered_map>

#include "metricsfm/error.hpp"
#include "metricsfm/geometry/kdtree.hpp"
#include "metricsfm/geometry/registration.hpp"
#include "metricsfm/threads.hpp"

namespace metricsfm::geometry {

PointCloud Downsample(const PointCloud& cloud, double voxel) {
  if (voxel <= 0) return cloud;
  struct Acc {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::unordered_map<std::uint64_t, std::size_t> index;
  std::vector<Acc> acc;
  index.reserve(cloud.size() / 4 + 16);
  const double inv = 1.0 / voxel;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.positions[i];
    // 21 bits per axis around the origin: +-1e6 voxels, plenty for one room or building.
    auto cell = [&](float x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x * inv)) + (1 << 20)) & 0x1FFFFF; };
    const std::uint64_t key = cell(p.x()) | (cell(p.y()) << 21) | (cell(p.z()) << 42);
    auto [it, inserted] = index.try_emplace(key, acc.size());
    if (inserted) acc.emplace_back();
    Acc& a = acc[it->second];
    a.p += p.cast<double>();
    if (cloud.has_normals()) {
      Eigen::Vector3d n = cloud.normals[i].cast<double>();
      if (a.count > 0 && n.dot(a.n) < 0) n = -n;
      a.n += n;
    }
    if (cloud.has_colors()) a.c += Eigen::Vector3d(cloud.colors[i][0], cloud.colors[i][1], cloud.colors[i][2]);
    ++a.count;
  }
  PointCloud out;
  out.positions.reserve(acc.size());
  for (const auto& a : acc) {
    out.positions.push_back((a.p / a.count).cast<float>());
    if (cloud.has_normals()) out.normals.push_back(a.n.normalized().cast<float>());
    if (cloud.has_colors()) {
      const Eigen::Vector3d c = a.c / a.count;
      out.colors.push_back({static_cast<std::uint8_t>(c.x()), static_cast<std::uint8_t>(c.y()), static_cast<std::uint8_t>(c.z())});
    }
  }
  return out;
}

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    (*c)[i] = pcl::PointXYZ(cloud.positions[i].x(), cloud.positions[i].y(), cloud.positions[i].z());
  return c;
}

pcl::PointCloud<pcl::PointNormal>::Ptr ToPclNormals(const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointNormal>::Ptr c(new pcl::PointCloud<pcl::PointNormal>);
  c->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto& p = (*c)[i];
    p.x = cloud.positions[i].x();
    p.y = cloud.positions[i].y();
    p.z = cloud.positions[i].z();
    p.normal_x = cloud.normals[i].x();
    p.normal_y = cloud.normals[i].y();
    p.normal_z = cloud.normals[i].z();
  }
  return c;
}

}  // namespace

void EstimateNormals(PointCloud& cloud, double radius, int threads) {
  auto pc = ToPcl(cloud);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(static_cast<unsigned>(EffectiveThreads(threads)));
  ne.setInputCloud(pc);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(radius);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  cloud.normals.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& n = normals[i];
    Eigen::Vector3f v(n.normal_x, n.normal_y, n.normal_z);
    cloud.normals[i] = v.allFinite() ? v : Eigen::Vector3f::Zero();  // too few neighbours: unused by ICP
  }
}

Eigen::Matrix4d AlignByFeatures(const PointCloud& model_in, const PointCloud& reference_in, double voxel, int threads,
                                const UpConstraint* up) {
  PointCloud model = Downsample(model_in, voxel), reference = Downsample(reference_in, voxel);
  if (model.size() < 50 || reference.size() < 50)
    throw Error(ErrorKind::kBadInput, "too few points for feature alignment after " + std::to_string(voxel) + " m voxels (" +
                                          std::to_string(model.size()) + " model, " + std::to_string(reference.size()) + " reference)");
  EstimateNormals(model, 2.5 * voxel, threads);
  EstimateNormals(reference, 2.5 * voxel, threads);
  auto m = ToPclNormals(model), r = ToPclNormals(reference);
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr fm(new pcl::PointCloud<pcl::FPFHSignature33>), fr(new pcl::PointCloud<pcl::FPFHSignature33>);
  pcl::FPFHEstimationOMP<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> fpfh(static_cast<unsigned>(EffectiveThreads(threads)));
  fpfh.setRadiusSearch(5 * voxel);
  fpfh.setInputCloud(m);
  fpfh.setInputNormals(m);
  fpfh.compute(*fm);
  fpfh.setInputCloud(r);
  fpfh.setInputNormals(r);
  fpfh.compute(*fr);
  // RANSAC scores every hypothesis on all source points: a few thousand spread over the model
  // decide as well as all of them, at a fraction of the time.
  const std::size_t stride = std::max<std::size_t>(1, m->size() / 1000);
  pcl::PointCloud<pcl::PointNormal>::Ptr ms(new pcl::PointCloud<pcl::PointNormal>);
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr fms(new pcl::PointCloud<pcl::FPFHSignature33>);
  for (std::size_t i = 0; i < m->size(); i += stride) {
    const auto& f = (*fm)[i];
    if (!std::isfinite(f.histogram[0])) continue;
    ms->push_back((*m)[i]);
    fms->push_back(f);
  }
  pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> ransac;
  ransac.setInputSource(ms);
  ransac.setSourceFeatures(fms);
  ransac.setInputTarget(r);
  ransac.setTargetFeatures(fr);
  ransac.setMaximumIterations(20000);
  ransac.setNumberOfSamples(3);
  ransac.setCorrespondenceRandomness(5);
  ransac.setSimilarityThreshold(0.9f);
  ransac.setMaxCorrespondenceDistance(2.0 * voxel);
  ransac.setInlierFraction(0.25f);
  // PCL's RANSAC draws from std::rand: each attempt seeds it, so that a run is reproducible.
  std::optional<Eigen::Matrix4d> first;
  for (unsigned attempt = 0; attempt < (up ? 8u : 1u); ++attempt) {
    std::srand(1 + attempt);
    pcl::PointCloud<pcl::PointNormal> aligned;
    ransac.align(aligned);
    if (!ransac.hasConverged()) continue;
    const Eigen::Matrix4d T = ransac.getFinalTransformation().cast<double>();
    if (!first) first = T;
    if (!up) break;
    const double cos_tilt = (T.block<3, 3>(0, 0) * up->model_up.normalized()).dot(up->reference_up.normalized());
    if (cos_tilt >= std::cos(up->max_tilt_deg * M_PI / 180)) return T;
  }
  if (!first)
    throw Error(ErrorKind::kBadInput, "automatic alignment found no consistent rigid motion between the model and the reference "
                                      "(no overlap, or too little structure): give --reference-poses or an initial transform");
  return *first;
}

IcpResult RefineIcp(const std::vector<Eigen::Vector3f>& model, const PointCloud& reference, const Eigen::Matrix4d& initial,
                    const IcpOptions& options) {
  if (!reference.has_normals()) throw Error(ErrorKind::kInternal, "RefineIcp: the reference needs normals");
  const KdTree tree(reference.positions);
  IcpResult result;
  result.transform = initial;
  const int dof = options.estimate_scale ? 7 : 6;
  const int nthreads = EffectiveThreads(options.threads);
  std::vector<Eigen::Vector3f> moved(model.size());
  for (const double radius : options.radii_m) {
    for (int iter = 0; iter < options.iterations_per_radius; ++iter) {
      const Eigen::Matrix3f A = result.transform.block<3, 3>(0, 0).cast<float>();
      const Eigen::Vector3f b = result.transform.block<3, 1>(0, 3).cast<float>();
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < model.size(); ++i) {
        moved[i] = A * model[i] + b;
        centroid += moved[i].cast<double>();
      }
      centroid /= std::max<double>(1, static_cast<double>(model.size()));
      struct Sums {
        Eigen::Matrix<double, 7, 7> H = Eigen::Matrix<double, 7, 7>::Zero();
        Eigen::Matrix<double, 7, 1> g = Eigen::Matrix<double, 7, 1>::Zero();
        double r2 = 0;
        std::size_t n = 0;
      };
      std::vector<Sums> sums(static_cast<std::size_t>(nthreads));
      const float r2max = static_cast<float>(radius * radius);
      ParallelFor(moved.size(), nthreads, [&](std::size_t a, std::size_t e, int t) {
        Sums& s = sums[static_cast<std::size_t>(t)];
        float d2 = 0;
        for (std::size_t i = a; i < e; ++i) {
          const int j = tree.Nearest(moved[i], d2);
          if (j < 0 || d2 > r2max) continue;
          const Eigen::Vector3d n = reference.normals[static_cast<std::size_t>(j)].cast<double>();
          if (n.squaredNorm() < 0.5) continue;
          const Eigen::Vector3d q = moved[i].cast<double>() - centroid;
          const double r = n.dot(moved[i].cast<double>() - reference.positions[static_cast<std::size_t>(j)].cast<double>());
          Eigen::Matrix<double, 7, 1> J;
          J.head<3>() = q.cross(n);
          J.segment<3>(3) = n;
          J(6) = n.dot(q);
          s.H += J * J.transpose();
          s.g += J * r;
          s.r2 += r * r;
          ++s.n;
        }
      });
      Sums total;
      for (const auto& s : sums) {
        total.H += s.H;
        total.g += s.g;
        total.r2 += s.r2;
        total.n += s.n;
      }
      result.inlier_fraction = model.empty() ? 0 : static_cast<double>(total.n) / static_cast<double>(model.size());
      result.rms = total.n ? std::sqrt(total.r2 / static_cast<double>(total.n)) : 0;
      if (total.n < static_cast<std::size_t>(3 * dof)) break;
      Eigen::VectorXd x = -total.H.topLeftCorner(dof, dof).ldlt().solve(total.g.head(dof));
      if (!x.allFinite()) break;
      const Eigen::Vector3d w = x.head<3>();
      const double ds = dof == 7 ? x(6) : 0.0;
      Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();
      if (w.norm() > 0) dR = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
      Eigen::Matrix4d D = Eigen::Matrix4d::Identity();
      D.block<3, 3>(0, 0) = (1 + ds) * dR;
      D.block<3, 1>(0, 3) = centroid + x.segment<3>(3) - (1 + ds) * dR * centroid;
      result.transform = D * result.transform;
      if (w.norm() < 1e-7 && x.segment<3>(3).norm() < 1e-6 * radius && std::abs(ds) < 1e-7) break;
    }
  }
  result.scale = result.transform.block<3, 3>(0, 0).col(0).norm();
  return result;
}

}  // namespace metricsfm::geometry
