#include "metric_fixture.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "metricsfm/geometry/transform.hpp"
#include "metricsfm/align.hpp"
#include "metricsfm/segment.hpp"

namespace metricsfm::test {

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

Similarity RandomInputTransform(std::mt19937_64& rng, double lo, double hi) {
  Similarity s;
  s.scale = std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  s.rotation = RandomRotation(rng);
  std::uniform_real_distribution<double> u(-5, 5);
  s.translation = Eigen::Vector3d(u(rng), u(rng), u(rng)) * s.scale;
  return s;
}

Reconstruction TruthModel(const SynthScene& scene) {
  Reconstruction m;
  Camera cam = scene.camera;
  cam.camera_id = 1;
  m.cameras[1] = cam;
  std::uint32_t id = 1;
  for (const auto& p : scene.poses) {
    Image im;
    im.image_id = id;
    im.camera_id = 1;
    im.name = p.name;
    const Eigen::Matrix3d Rw2c = p.R_cam_to_world.transpose();
    im.qvec = RotationToQuaternion(Rw2c);
    im.tvec = -Rw2c * p.center;
    m.images[id++] = im;
  }
  return m;
}

MetricCase MakeMetricCase(const SynthConfig& config, double spacing, const Similarity& to_input) {
  MetricCase c;
  c.scene = GenerateScene(config);
  c.to_input = to_input;
  c.cloud = TransformCloud(SampleScan(c.scene, spacing), to_input);
  c.cameras = TransformModel(TruthModel(c.scene), to_input);
  AlignOptions ao;
  ao.threads = 2;
  SegmentOptions so;
  so.threads = 2;
  c.aligned = AlignAndSegment(c.cloud, &c.cameras, ao, so, "synthetic room");
  return c;
}

}  // namespace metricsfm::test
