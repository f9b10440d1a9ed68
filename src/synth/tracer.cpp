#include "tracer.hpp"

#include "textures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace metricsfm::synth {

using Eigen::Vector3d;

Tracer::Tracer(const SynthScene& scene) : scene_(scene) {
  const std::size_t n = scene.boxes.size();
  box_lo_.resize(n);
  box_hi_.resize(n);
  box_cos_.resize(n);
  box_sin_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Box& b = scene.boxes[i];
    box_cos_[i] = std::cos(b.yaw);
    box_sin_[i] = std::sin(b.yaw);
    const double c = std::abs(box_cos_[i]), s = std::abs(box_sin_[i]);
    const Vector3d ext(b.half.x() * c + b.half.y() * s, b.half.x() * s + b.half.y() * c, b.half.z());
    box_lo_[i] = b.center - ext;
    box_hi_[i] = b.center + ext;
    order_.push_back(static_cast<int>(i));
  }
  if (n > 0) Build(0, static_cast<int>(n));
}

int Tracer::Build(int first, int count) {
  Node node;
  node.lo = Vector3d::Constant(std::numeric_limits<double>::infinity());
  node.hi = -node.lo;
  for (int i = first; i < first + count; ++i) {
    node.lo = node.lo.cwiseMin(box_lo_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])]);
    node.hi = node.hi.cwiseMax(box_hi_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])]);
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 4) {
    nodes_[static_cast<std::size_t>(index)].first = first;
    nodes_[static_cast<std::size_t>(index)].count = count;
    return index;
  }
  // Median split along the longest axis of the box centres.
  int axis;
  (node.hi - node.lo).maxCoeff(&axis);
  const auto begin = order_.begin() + first, mid = begin + count / 2, end = begin + count;
  std::nth_element(begin, mid, end, [&](int a, int b) {
    return box_lo_[static_cast<std::size_t>(a)][axis] + box_hi_[static_cast<std::size_t>(a)][axis] <
           box_lo_[static_cast<std::size_t>(b)][axis] + box_hi_[static_cast<std::size_t>(b)][axis];
  });
  const int left = Build(first, count / 2);
  const int right = Build(first + count / 2, count - count / 2);
  nodes_[static_cast<std::size_t>(index)].left = left;
  nodes_[static_cast<std::size_t>(index)].right = right;
  return index;
}

namespace {

// Slab test; returns the entry distance or +inf.
double RayAabb(const Vector3d& o, const Vector3d& inv_d, const Vector3d& lo, const Vector3d& hi, double t_max) {
  double t0 = 0, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv_d[k], b = (hi[k] - o[k]) * inv_d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

}  // namespace

bool Tracer::HitRoom(const Vector3d& o, const Vector3d& d, Hit& hit) const {
  // From inside the room the ray leaves through exactly one face: the nearest exit.
  const double bounds[3] = {scene_.width, scene_.depth, scene_.ceiling};
  double best = std::numeric_limits<double>::infinity();
  int face = -1;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) continue;
    const double t = ((d[k] > 0 ? bounds[k] : 0.0) - o[k]) / d[k];
    if (t > 0 && t < best) {
      best = t;
      face = k * 2 + (d[k] > 0 ? 1 : 0);
    }
  }
  if (face < 0) return false;
  const Vector3d p = o + best * d;
  hit.t = best;
  switch (face) {
    case 4: hit.normal = Vector3d::UnitZ(); hit.material = scene_.floor_material; hit.u = p.x(); hit.v = p.y(); break;
    case 5: hit.normal = -Vector3d::UnitZ(); hit.material = scene_.ceiling_material; hit.u = p.x(); hit.v = p.y(); break;
    case 2: hit.normal = Vector3d::UnitY(); hit.material = scene_.wall_material[0]; hit.u = p.x(); hit.v = p.z(); break;
    case 1: hit.normal = -Vector3d::UnitX(); hit.material = scene_.wall_material[1]; hit.u = p.y(); hit.v = p.z(); break;
    case 3: hit.normal = -Vector3d::UnitY(); hit.material = scene_.wall_material[2]; hit.u = scene_.width - p.x(); hit.v = p.z(); break;
    default: hit.normal = Vector3d::UnitX(); hit.material = scene_.wall_material[3]; hit.u = scene_.depth - p.y(); hit.v = p.z(); break;
  }
  return true;
}

bool Tracer::HitBox(int index, const Vector3d& o, const Vector3d& d, double t_max, Hit& hit) const {
  const Box& b = scene_.boxes[static_cast<std::size_t>(index)];
  const double c = box_cos_[static_cast<std::size_t>(index)], s = box_sin_[static_cast<std::size_t>(index)];
  // Into the box frame (rotate by -yaw about z).
  const Vector3d q = o - b.center;
  const Vector3d lo(c * q.x() + s * q.y(), -s * q.x() + c * q.y(), q.z());
  const Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const double offset = TextureOffset(scene_, index);
  Vector3d n_local;
  double t_hit = 0, u = 0, v = 0;
  if (!b.cylinder) {
    double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
    int axis = -1;
    double sign = 0;
    for (int k = 0; k < 3; ++k) {
      if (ld[k] == 0) {
        if (std::abs(lo[k]) > b.half[k]) return false;
        continue;
      }
      double a = (-b.half[k] - lo[k]) / ld[k], e = (b.half[k] - lo[k]) / ld[k];
      double sa = -1;
      if (a > e) { std::swap(a, e); sa = 1; }
      if (a > t0) { t0 = a; axis = k; sign = sa; }
      t1 = std::min(t1, e);
      if (t0 > t1) return false;
    }
    if (axis < 0 || t0 <= 1e-9 || t0 >= t_max) return false;
    t_hit = t0;
    n_local = Vector3d::Zero();
    n_local[axis] = sign;
    const Vector3d p = lo + t0 * ld + b.half;  // face coordinates from the box corner
    if (axis == 0) { u = p.y(); v = p.z(); }
    else if (axis == 1) { u = p.x(); v = p.z(); }
    else { u = p.x(); v = p.y(); }
  } else {
    const double r = std::min(b.half.x(), b.half.y());
    double best = std::numeric_limits<double>::infinity();
    // Side: x^2 + y^2 = r^2.
    const double A = ld.x() * ld.x() + ld.y() * ld.y(), B = 2 * (lo.x() * ld.x() + lo.y() * ld.y()),
                 C = lo.x() * lo.x() + lo.y() * lo.y() - r * r;
    if (A > 0) {
      const double disc = B * B - 4 * A * C;
      if (disc >= 0) {
        const double t = (-B - std::sqrt(disc)) / (2 * A);
        if (t > 1e-9 && std::abs(lo.z() + t * ld.z()) <= b.half.z()) {
          best = t;
          const Vector3d p = lo + t * ld;
          n_local = Vector3d(p.x(), p.y(), 0) / r;
          u = std::atan2(p.y(), p.x()) * r;
          v = p.z() + b.half.z();
        }
      }
    }
    // Caps.
    if (ld.z() != 0) {
      for (double cap : {-b.half.z(), b.half.z()}) {
        const double t = (cap - lo.z()) / ld.z();
        const Vector3d p = lo + t * ld;
        if (t > 1e-9 && t < best && p.x() * p.x() + p.y() * p.y() <= r * r) {
          best = t;
          n_local = Vector3d(0, 0, cap > 0 ? 1 : -1);
          u = p.x() + r;
          v = p.y() + r;
        }
      }
    }
    if (!(best < t_max)) return false;
    t_hit = best;
  }
  hit.t = t_hit;
  hit.normal = Vector3d(c * n_local.x() - s * n_local.y(), s * n_local.x() + c * n_local.y(), n_local.z());
  hit.material = b.material;
  hit.u = u + offset;
  hit.v = v;
  return true;
}

bool Tracer::Trace(const Vector3d& o, const Vector3d& d, Hit& hit) const {
  if (!HitRoom(o, d, hit)) return false;
  if (nodes_.empty()) return true;
  const Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!(RayAabb(o, inv, node.lo, node.hi, hit.t) < hit.t)) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        Hit h;
        if (HitBox(order_[static_cast<std::size_t>(i)], o, d, hit.t, h)) hit = h;
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return true;
}

bool Tracer::InsideSolid(const Vector3d& p, int skip, double eps) const {
  for (std::size_t i = 0; i < scene_.boxes.size(); ++i) {
    if (static_cast<int>(i) == skip) continue;
    if ((p.array() < box_lo_[i].array() - eps).any() || (p.array() > box_hi_[i].array() + eps).any()) continue;
    const Box& b = scene_.boxes[i];
    const double c = box_cos_[i], s = box_sin_[i];
    const Vector3d q = p - b.center;
    const Vector3d l(c * q.x() + s * q.y(), -s * q.x() + c * q.y(), q.z());
    if (std::abs(l.z()) > b.half.z() + eps) continue;
    if (b.cylinder) {
      const double r = std::min(b.half.x(), b.half.y()) + eps;
      if (l.x() * l.x() + l.y() * l.y() <= r * r) return true;
    } else if (std::abs(l.x()) <= b.half.x() + eps && std::abs(l.y()) <= b.half.y() + eps) {
      return true;
    }
  }
  return false;
}

}  // namespace metricsfm::synth
