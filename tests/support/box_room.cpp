#include "support/box_room.hpp"

namespace metricsfm::test {

PointCloud BoxRoomScan(const Eigen::Vector3f& size, float spacing) {
  PointCloud c;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (float u = 0; u <= size[a]; u += spacing)
        for (float v = 0; v <= size[b]; v += spacing) {
          Eigen::Vector3f p;
          p[axis] = side ? size[axis] : 0.0f;
          p[a] = u;
          p[b] = v;
          c.positions.push_back(p);
        }
    }
  return c;
}

}  // namespace metricsfm::test
