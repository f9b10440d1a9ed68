// A flat: the outer rectangle split into 2-4 rooms by full-height partitions (a binary split, each
// partition running wall to wall across the part it splits), one doorway in each so that every
// room is reachable, and each room furnished as a room is on its own: by its own builder in its
// own frame, then moved into place. One floor, one set of outer walls and one ceiling for all.
#include <algorithm>
#include <cmath>

#include "layout.hpp"
#include "layout_builder.hpp"
#include "metricsfm/error.hpp"

namespace metricsfm::synth {
namespace {

constexpr double kMinSide = 2.5;       // metres: a room's shorter side at least
constexpr double kJamb = 0.45;         // metres of partition kept beside a doorway to the room's corner
constexpr double kClearDepth = 1.0;    // metres of free floor on each side of a doorway

struct Region {
  double x0, y0, x1, y1;
};

// A partition: along y at x in [at, at + t] (axis 0) or along x at y in [at, at + t] (axis 1), from lo to hi.
struct Partition {
  int axis;
  double at, lo, hi;
};

struct Plan {
  std::vector<SynthRoom> rooms;
  std::vector<Partition> partitions;
};

// The length a part needs along the split's axis for m rooms: as many rows of rooms as the other
// side, which holds `across` rooms side by side, leaves.
double Need(int m, double other, double t) {
  const int across = std::max(1, static_cast<int>((other + t) / (kMinSide + t)));
  const int rows = (m + across - 1) / across;
  return rows * kMinSide + (rows - 1) * t;
}

// Splits `r` into m rooms: across its longer side (or, now and then, the shorter when both allow it).
bool Split(Rng& rng, const Region& r, int m, double t, Plan& plan) {
  const double lx = r.x1 - r.x0, ly = r.y1 - r.y0;
  if (m == 1) {
    if (std::min(lx, ly) < kMinSide) return false;
    plan.rooms.push_back({r.x0, r.y0, r.x1, r.y1, RoomKind::kMixed});
    return true;
  }
  int axis = lx >= ly ? 0 : 1;
  if (std::min(lx, ly) >= 2 * kMinSide + t && rng.Chance(0.3)) axis = 1 - axis;
  const int m1 = rng.UniformInt(1, m - 1), m2 = m - m1;
  const double len = axis == 0 ? lx : ly, other = axis == 0 ? ly : lx;
  const double lo = Need(m1, other, t), hi = len - t - Need(m2, other, t);
  if (hi < lo) return false;
  const double p = (axis == 0 ? r.x0 : r.y0) + rng.Uniform(lo, hi);
  plan.partitions.push_back({axis, p, axis == 0 ? r.y0 : r.x0, axis == 0 ? r.y1 : r.x1});
  const Region a = axis == 0 ? Region{r.x0, r.y0, p, r.y1} : Region{r.x0, r.y0, r.x1, p};
  const Region b = axis == 0 ? Region{p + t, r.y0, r.x1, r.y1} : Region{r.x0, p + t, r.x1, r.y1};
  return Split(rng, a, m1, t, plan) && Split(rng, b, m2, t, plan);
}

// One doorway in each partition, between a room on either side where both rooms run along it for
// the doorway and its jambs. The binary split makes each doorway join the two sides of one
// partition, so every room reaches every other.
bool PlaceDoorways(Rng& rng, const Plan& plan, double t, double ceiling, std::vector<SynthDoorway>& out) {
  for (const Partition& p : plan.partitions) {
    const double width = rng.Uniform(0.85, 0.9), height = std::min(rng.Uniform(2.0, 2.1), ceiling - 0.2);
    struct Pair {
      int a, b;
      double lo, hi;
    };
    std::vector<Pair> pairs;
    for (std::size_t i = 0; i < plan.rooms.size(); ++i)
      for (std::size_t j = 0; j < plan.rooms.size(); ++j) {
        const SynthRoom &ra = plan.rooms[i], &rb = plan.rooms[j];
        const double a_face = p.axis == 0 ? ra.x1 : ra.y1, b_face = p.axis == 0 ? rb.x0 : rb.y0;
        if (std::abs(a_face - p.at) > 1e-9 || std::abs(b_face - p.at - t) > 1e-9) continue;
        const double lo = std::max(p.axis == 0 ? ra.y0 : ra.x0, p.axis == 0 ? rb.y0 : rb.x0);
        const double hi = std::min(p.axis == 0 ? ra.y1 : ra.x1, p.axis == 0 ? rb.y1 : rb.x1);
        if (hi - lo >= width + 2 * kJamb) pairs.push_back({static_cast<int>(i), static_cast<int>(j), lo, hi});
      }
    if (pairs.empty()) return false;
    const Pair& q = pairs[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(pairs.size()) - 1))];
    const double along = rng.Uniform(q.lo + kJamb + width / 2, q.hi - kJamb - width / 2);
    SynthDoorway d;
    d.center = p.axis == 0 ? Eigen::Vector2d(p.at + t / 2, along) : Eigen::Vector2d(along, p.at + t / 2);
    d.width = width;
    d.height = height;
    d.thickness = t;
    d.axis = p.axis;
    d.rooms[0] = q.a;
    d.rooms[1] = q.b;
    out.push_back(d);
  }
  return true;
}

// The partition's boxes: full height on either side of its doorway, the lintel above it.
void BuildPartition(const Partition& p, const SynthDoorway& d, double t, int material, SynthScene& s) {
  const double along = d.axis == 0 ? d.center.y() : d.center.x();
  auto add = [&](double a, double b, double z0, double z1) {
    Box box;
    const double mid = (a + b) / 2, across = p.at + t / 2;
    box.center = p.axis == 0 ? Vector3d(across, mid, (z0 + z1) / 2) : Vector3d(mid, across, (z0 + z1) / 2);
    box.half = p.axis == 0 ? Vector3d(t / 2, (b - a) / 2, (z1 - z0) / 2) : Vector3d((b - a) / 2, t / 2, (z1 - z0) / 2);
    box.material = material;
    s.boxes.push_back(box);
    s.partition_boxes.push_back(static_cast<int>(s.boxes.size()) - 1);
  };
  add(p.lo, along - d.width / 2, 0, s.ceiling);
  add(along + d.width / 2, p.hi, 0, s.ceiling);
  add(along - d.width / 2, along + d.width / 2, d.height, s.ceiling);
}

// Room r's doorways in its own frame: the wall (0: y = 0, 1: x = W, 2: y = D, 3: x = 0) and the
// stretch along it, in the direction LayoutBuilder::WallPlace runs each wall.
void MarkRoomWalls(const SynthScene& s, int r, LayoutBuilder& b) {
  const SynthRoom& room = s.rooms[static_cast<std::size_t>(r)];
  if (room.y0 > 1e-9) b.SetInterior(0);
  if (room.x1 < s.width - 1e-9) b.SetInterior(1);
  if (room.y1 < s.depth - 1e-9) b.SetInterior(2);
  if (room.x0 > 1e-9) b.SetInterior(3);
  for (const SynthDoorway& d : s.doorways) {
    const bool low = d.rooms[0] == r;
    if (!low && d.rooms[1] != r) continue;
    int wall;
    double along;
    if (d.axis == 0) {
      wall = low ? 1 : 3;
      along = low ? d.center.y() - room.y0 : room.y1 - d.center.y();
    } else {
      wall = low ? 2 : 0;
      along = low ? room.x1 - d.center.x() : d.center.x() - room.x0;
    }
    b.Opening(wall, along - d.width / 2, along + d.width / 2, kClearDepth);
  }
}

// Furnishes room r in a scene of its own size, then moves its boxes and objects into the flat.
void FurnishFlatRoom(const SynthConfig& cfg, Rng& rng, SynthScene& s, int r) {
  const SynthRoom& room = s.rooms[static_cast<std::size_t>(r)];
  SynthConfig rc = cfg;
  rc.room_kind = room.kind;
  rc.room_shape = RoomShape::kRectangle;
  rc.rooms = 1;
  SynthScene sub;
  sub.width = room.x1 - room.x0;
  sub.depth = room.y1 - room.y0;
  sub.ceiling = s.ceiling;
  sub.materials = std::move(s.materials);  // materials are shared: the room adds its own to the flat's
  LayoutBuilder b(rc, rng, sub);
  b.Shape();
  MarkRoomWalls(s, r, b);
  FurnishRoom(rc, rng, sub, b);
  s.materials = std::move(sub.materials);
  const Vector3d offset(room.x0, room.y0, 0);
  const int base = static_cast<int>(s.boxes.size());
  for (Box box : sub.boxes) {
    box.center += offset;
    s.boxes.push_back(box);
  }
  for (SceneObject o : sub.objects) {
    o.position += offset;
    for (int& i : o.boxes) i += base;
    s.objects.push_back(o);
  }
}

// The kinds a flat's rooms are furnished as when the config asks for mixed: a living room, a
// kitchen-diner, a bedroom and a study, in an order drawn per flat.
void ChooseKinds(const SynthConfig& cfg, Rng& rng, std::vector<SynthRoom>& rooms) {
  RoomKind kinds[4] = {RoomKind::kLiving, RoomKind::kKitchenDiner, RoomKind::kBedroom, RoomKind::kOffice};
  for (int i = 3; i > 0; --i) std::swap(kinds[i], kinds[rng.UniformInt(0, i)]);
  for (std::size_t i = 0; i < rooms.size(); ++i) rooms[i].kind = cfg.room_kind == RoomKind::kMixed ? kinds[i % 4] : cfg.room_kind;
}

}  // namespace

void GenerateFlat(const SynthConfig& cfg, Rng& rng, SynthScene& s) {
  const int n = cfg.rooms > 1 ? cfg.rooms : rng.UniformInt(2, 4);
  // More rooms need a larger rectangle for every room to keep 2.5 m on its shorter side.
  s.width = rng.Uniform(n == 2 ? 7.0 : n == 3 ? 8.0 : 9.0, 12.0);
  s.depth = rng.Uniform(n == 2 ? 5.0 : n == 3 ? 5.5 : 6.0, 9.0);
  s.ceiling = rng.Uniform(cfg.min_ceiling, cfg.max_ceiling);
  LayoutBuilder b(cfg, rng, s);
  const Vector3d paint = RoomSurfaces(rng, s, b);
  s.outline = {{0, 0}, {s.width, 0}, {s.width, s.depth}, {0, s.depth}};
  const int plaster = b.AddMaterial(MaterialKind::kPlaster, paint, Vector3d::Zero(), 0.1);
  const double t = rng.Uniform(0.10, 0.12);
  // A split can leave a part too small for what it must still hold: draw again (the sizes above
  // make that rare).
  Plan plan;
  for (int attempt = 0; attempt < 100; ++attempt) {
    plan = Plan();
    s.doorways.clear();
    if (Split(rng, {0, 0, s.width, s.depth}, n, t, plan) && PlaceDoorways(rng, plan, t, s.ceiling, s.doorways)) break;
  }
  if (plan.rooms.size() != static_cast<std::size_t>(n) || s.doorways.size() != plan.partitions.size())
    throw Error(ErrorKind::kInternal, "synth: no flat plan found");  // unreachable with the sizes above
  s.rooms = plan.rooms;
  ChooseKinds(cfg, rng, s.rooms);
  for (std::size_t k = 0; k < plan.partitions.size(); ++k) BuildPartition(plan.partitions[k], s.doorways[k], t, plaster, s);
  for (int r = 0; r < n; ++r) FurnishFlatRoom(cfg, rng, s, r);
}

}  // namespace metricsfm::synth
