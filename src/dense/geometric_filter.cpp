// Multi-view geometric consistency: a depth survives when other views' depth maps see the same
// surface there. The round trip ref pixel -> 3D -> source pixel -> source depth -> 3D -> ref
// pixel must land close to where it started, at nearly the same depth.
#include <cmath>

#include "mvs.hpp"

namespace metricsfm::dense {

DepthNormal GeometricFilter(const std::vector<View>& views, const std::vector<DepthNormal>& maps, int ref_index,
                            const MvsOptions& opt) {
  const View& ref = views[std::size_t(ref_index)];
  const DepthNormal& in = maps[std::size_t(ref_index)];
  DepthNormal out{DenseMap(ref.width, ref.height, 1), DenseMap(ref.width, ref.height, 3), 0};
  struct Rel {
    Eigen::Matrix3f R;  // ref camera -> source camera
    Eigen::Vector3f t;
    const View* view;
    const DenseMap* depth;
  };
  std::vector<Rel> rels;
  for (int s : ref.sources) {
    const View& v = views[std::size_t(s)];
    const Eigen::Matrix3f R = v.R * ref.R.transpose();
    rels.push_back({R, v.t - R * ref.t, &v, &maps[std::size_t(s)].depth});
  }
  const float max_err2 = float(opt.max_reprojection_px * opt.max_reprojection_px);
  const float max_rel = float(opt.max_relative_depth);
  for (int row = 0; row < ref.height; ++row)
    for (int col = 0; col < ref.width; ++col) {
      const float d = in.depth.at(row, col);
      if (d <= 0) continue;
      const Eigen::Vector3f X = d * (ref.Kinv * Eigen::Vector3f(float(col), float(row), 1.0f));
      int agree = 0;
      for (const Rel& r : rels) {
        const Eigen::Vector3f Xs = r.R * X + r.t;
        if (Xs.z() <= 0) continue;
        const Eigen::Vector3f ps = r.view->K * Xs;
        const int us = int(std::lround(ps.x() / ps.z())), vs = int(std::lround(ps.y() / ps.z()));
        if (us < 0 || vs < 0 || us >= r.view->width || vs >= r.view->height) continue;
        const float ds = r.depth->at(vs, us);
        if (ds <= 0) continue;
        const Eigen::Vector3f Xs2 = ds * (r.view->Kinv * Eigen::Vector3f(float(us), float(vs), 1.0f));
        const Eigen::Vector3f Xr = r.R.transpose() * (Xs2 - r.t);
        if (Xr.z() <= 0) continue;
        const Eigen::Vector3f pr = ref.K * Xr;
        const float ex = pr.x() / pr.z() - float(col), ey = pr.y() / pr.z() - float(row);
        if (ex * ex + ey * ey > max_err2) continue;
        if (std::abs(Xr.z() - d) > max_rel * d) continue;
        ++agree;
      }
      if (agree < opt.min_consistent) continue;
      out.depth.at(row, col) = d;
      for (int c = 0; c < 3; ++c) out.normal.at(row, col, c) = in.normal.at(row, col, c);
      ++out.valid;
    }
  return out;
}

}  // namespace metricsfm::dense
