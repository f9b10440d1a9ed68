#include "support/truth_model.hpp"

namespace metricsfm::test {

Reconstruction TruthModel(const SynthScene& scene, const std::string& name_suffix) {
  Reconstruction m;
  m.cameras[1] = scene.camera;
  m.cameras[1].camera_id = 1;
  std::uint32_t id = 1;
  for (const auto& p : scene.poses) {
    Image im;
    im.image_id = id;
    im.camera_id = 1;
    im.name = p.name + name_suffix;
    const Eigen::Matrix3d Rw2c = p.R_cam_to_world.transpose();
    im.qvec = RotationToQuaternion(Rw2c);
    im.tvec = -Rw2c * p.center;
    m.images[id++] = im;
  }
  return m;
}

}  // namespace metricsfm::test
