// The laser-scan stand-in: points on a regular grid over every surface of the room and the
// furniture, kept where the surface is exposed (not inside or against another solid).
#include <cmath>

#include "textures.hpp"
#include "tracer.hpp"

namespace metricsfm {

namespace {

using Eigen::Vector3d;

std::array<std::uint8_t, 3> ToSrgb(const Vector3d& linear) {
  std::array<std::uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::lround(std::pow(std::clamp(linear[k], 0.0, 1.0), 1 / 2.2) * 255));
  return c;
}

// Grid points over a rectangle origin + a * ea + b * eb, a in [0, la], b in [0, lb].
template <typename F>
void Grid(const Vector3d& origin, const Vector3d& ea, double la, const Vector3d& eb, double lb, double spacing, F&& f) {
  const int na = std::max(1, static_cast<int>(std::round(la / spacing)));
  const int nb = std::max(1, static_cast<int>(std::round(lb / spacing)));
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j) {
      const double a = (i + 0.5) * la / na, b = (j + 0.5) * lb / nb;
      f(origin + a * ea + b * eb, a, b);
    }
}

}  // namespace

PointCloud SampleScan(const SynthScene& scene, double spacing) {
  const synth::Tracer tracer(scene);
  PointCloud cloud;
  ScalarField object{"object", PlyType::kInt32, {}};
  constexpr double kEps = 1e-3;
  // A surface point is kept when the space just in front of it (2 mm along the normal) is free:
  // inside the room and not inside another solid.
  auto keep = [&](const Vector3d& p, const Vector3d& n, int material, double u, double v, int skip, int obj) {
    const Vector3d q = p + 2e-3 * n;
    if (q.x() < -kEps || q.y() < -kEps || q.z() < -kEps || q.x() > scene.width + kEps || q.y() > scene.depth + kEps ||
        q.z() > scene.ceiling + kEps)
      return;
    if (tracer.InsideSolid(q, skip, kEps)) return;
    cloud.positions.push_back(p.cast<float>());
    cloud.normals.push_back(n.cast<float>());
    cloud.colors.push_back(ToSrgb(synth::Albedo(scene.materials[static_cast<std::size_t>(material)], u, v)));
    object.values.push_back(obj);
  };

  // Room surfaces (object -1).
  const double W = scene.width, D = scene.depth, H = scene.ceiling;
  Grid({0, 0, 0}, Vector3d::UnitX(), W, Vector3d::UnitY(), D, spacing, [&](const Vector3d& p, double a, double b) {
    keep(p, Vector3d::UnitZ(), scene.floor_material, a, b, -1, -1);
  });
  Grid({0, 0, H}, Vector3d::UnitX(), W, Vector3d::UnitY(), D, spacing, [&](const Vector3d& p, double a, double b) {
    keep(p, -Vector3d::UnitZ(), scene.ceiling_material, a, b, -1, -1);
  });
  Grid({0, 0, 0}, Vector3d::UnitX(), W, Vector3d::UnitZ(), H, spacing, [&](const Vector3d& p, double a, double b) {
    keep(p, Vector3d::UnitY(), scene.wall_material[0], a, b, -1, -1);
  });
  Grid({W, 0, 0}, Vector3d::UnitY(), D, Vector3d::UnitZ(), H, spacing, [&](const Vector3d& p, double a, double b) {
    keep(p, -Vector3d::UnitX(), scene.wall_material[1], a, b, -1, -1);
  });
  Grid({W, D, 0}, -Vector3d::UnitX(), W, Vector3d::UnitZ(), H, spacing, [&](const Vector3d& p, double a, double b) {
    keep(p, -Vector3d::UnitY(), scene.wall_material[2], a, b, -1, -1);
  });
  Grid({0, D, 0}, -Vector3d::UnitY(), D, Vector3d::UnitZ(), H, spacing, [&](const Vector3d& p, double a, double b) {
    keep(p, Vector3d::UnitX(), scene.wall_material[3], a, b, -1, -1);
  });

  // Which object each box belongs to.
  std::vector<int> owner(scene.boxes.size(), -1);
  for (std::size_t o = 0; o < scene.objects.size(); ++o)
    for (int b : scene.objects[o].boxes) owner[static_cast<std::size_t>(b)] = static_cast<int>(o);

  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    const Box& b = scene.boxes[i];
    const int self = static_cast<int>(i);
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    const Vector3d ex(c, s, 0), ey(-s, c, 0), ez = Vector3d::UnitZ();
    const double offset = synth::TextureOffset(scene, self);
    if (b.cylinder) {
      const double r = std::min(b.half.x(), b.half.y());
      const int na = std::max(6, static_cast<int>(std::round(2 * M_PI * r / spacing)));
      const int nz = std::max(1, static_cast<int>(std::round(2 * b.half.z() / spacing)));
      for (int k = 0; k < na; ++k)
        for (int j = 0; j < nz; ++j) {
          const double a = (k + 0.5) * 2 * M_PI / na;
          const Vector3d n = std::cos(a) * ex + std::sin(a) * ey;
          const Vector3d p = b.center + r * n + ((j + 0.5) * 2 * b.half.z() / nz - b.half.z()) * ez;
          keep(p, n, b.material, a * r + offset, (j + 0.5) * 2 * b.half.z() / nz, self, owner[i]);
        }
      continue;
    }
    const Vector3d h = b.half;
    const Vector3d corner = b.center - h.x() * ex - h.y() * ey - h.z() * ez;
    auto add_face = [&](const Vector3d& n, const Vector3d& origin, const Vector3d& ea, double la, const Vector3d& eb, double lb) {
      Grid(origin, ea, la, eb, lb, spacing, [&](const Vector3d& p, double a, double bb) {
        keep(p, n, b.material, a + offset, bb, self, owner[i]);
      });
    };
    add_face(ez, corner + 2 * h.z() * ez, ex, 2 * h.x(), ey, 2 * h.y());       // top
    add_face(-ez, corner, ex, 2 * h.x(), ey, 2 * h.y());                        // bottom
    add_face(-ex, corner, ey, 2 * h.y(), ez, 2 * h.z());                        // -x side
    add_face(ex, corner + 2 * h.x() * ex, ey, 2 * h.y(), ez, 2 * h.z());        // +x side
    add_face(-ey, corner, ex, 2 * h.x(), ez, 2 * h.z());                        // -y side
    add_face(ey, corner + 2 * h.y() * ey, ex, 2 * h.x(), ez, 2 * h.z());        // +y side
  }
  cloud.fields.push_back(std::move(object));
  return cloud;
}

}  // namespace metricsfm
