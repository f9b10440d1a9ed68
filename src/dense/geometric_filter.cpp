// Multi-view geometric consistency: a depth survives when other views' depth maps see the same
// surface there. The round trip ref pixel -> 3D -> source pixel -> source depth -> 3D -> ref
// pixel must land close to where it started, at nearly the same depth.
#include <algorithm>
#include <cmath>

#include "mvs.hpp"

namespace metricsfm::dense {
namespace {

// Bilinear depth at (x, y) when all four neighbours have one and agree within 5 %, else the
// nearest pixel's; false when there is none.
bool SampleDepth(const DenseMap& d, float x, float y, float& out) {
  if (!(x >= 0 && y >= 0 && x <= float(d.width - 1) && y <= float(d.height - 1))) return false;
  const int x0 = std::min(int(x), d.width - 2), y0 = std::min(int(y), d.height - 2);
  const float ax = x - float(x0), ay = y - float(y0);
  const float a = d.at(y0, x0), b = d.at(y0, x0 + 1), c = d.at(y0 + 1, x0), e = d.at(y0 + 1, x0 + 1);
  const float lo = std::min(std::min(a, b), std::min(c, e)), hi = std::max(std::max(a, b), std::max(c, e));
  if (lo > 0 && hi < 1.05f * lo) {
    out = (a + ax * (b - a)) * (1 - ay) + (c + ax * (e - c)) * ay;
    return true;
  }
  out = d.at(int(std::lround(y)), int(std::lround(x)));
  return out > 0;
}

}  // namespace

DepthNormal GeometricFilter(const std::vector<View>& views, const std::vector<DepthNormal>& maps, int ref_index,
                            const MvsOptions& opt) {
  const View& ref = views[std::size_t(ref_index)];
  const DepthNormal& in = maps[std::size_t(ref_index)];
  DepthNormal out{DenseMap(ref.width, ref.height, 1), DenseMap(ref.width, ref.height, 3),
                  DenseMap(ref.width, ref.height, 1), 0};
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
        // The source depth where the point lands, interpolated: rounding to a pixel would move
        // along slanted surfaces (floors seen at a low angle) by more than the tolerance.
        const float xs = ps.x() / ps.z(), ys = ps.y() / ps.z();
        float ds = 0;
        if (!SampleDepth(*r.depth, xs, ys, ds)) continue;
        const Eigen::Vector3f Xs2 = ds * (r.view->Kinv * Eigen::Vector3f(xs, ys, 1.0f));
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
      if (!in.cost.data.empty()) out.cost.at(row, col) = in.cost.at(row, col);
      for (int c = 0; c < 3; ++c) out.normal.at(row, col, c) = in.normal.at(row, col, c);
      ++out.valid;
    }
  return out;
}

}  // namespace metricsfm::dense
