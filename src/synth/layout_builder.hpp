// Internal to src/synth: the builder of a room's layout (layout.cpp places its groups): the room's
// shape, materials and the floor and wall space things take (layout_builder.cpp), the furniture
// itself (furniture.cpp), each piece from boxes in its local frame.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "metricsfm/synth.hpp"
#include "random.hpp"

namespace metricsfm::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

inline Vector3d Rgb(double r, double g, double b) { return {r, g, b}; }

// A floor rectangle, for overlap tests.
struct Footprint {
  Vector2d center;
  Vector2d half;
  double yaw;
};

// Whether two rotated rectangles overlap (separating axes).
bool Overlap(const Footprint& a, const Footprint& b);

// Builds one room into a SynthScene: every piece is boxes in the object's local frame, and
// reserves the floor (and the stretch of wall) it takes so that nothing overlaps.
class LayoutBuilder {
 public:
  LayoutBuilder(const SynthConfig& cfg, Rng& rng, SynthScene& s) : cfg_(cfg), rng_(rng), s_(s) {}

  // --- Materials (layout_builder.cpp). ---
  int AddMaterial(MaterialKind kind, const Vector3d& c1, const Vector3d& c2, double scale);
  int RandomWood();
  int RandomFabric();
  int Metal() { return AddMaterial(MaterialKind::kMetal, Vector3d::Constant(rng_.Uniform(0.25, 0.6)), Vector3d::Zero(), 0.1); }
  int Paper() { return AddMaterial(MaterialKind::kPaper, Vector3d::Zero(), Vector3d::Zero(), rng_.Uniform(0.05, 0.12)); }

  // --- The room and what hangs on its walls (layout_builder.cpp). ---
  // The room's outline, and for an L the full-height block in one corner that makes it one: a part
  // of the room (wall material, no object), whose two faces are walls, and which nothing may stand in.
  void Shape();
  void LCorner();
  // A full-height block yawed across one corner: its face is a wall at an angle to both axes, from
  // 0.8-1.8 m along the wall coming in to 0.8-1.8 m along the one going out.
  void ChamferCorner();
  // Door leaf on wall w; the door opens into the room, so the floor in front stays free.
  bool Door(int w);
  bool Window(int w);
  void Poster(int w);
  // Skirting boards along every wall and a few sockets and switches.
  void WallDetails();

  // --- A flat's room (flat.cpp builds the flat, each room with its own builder). ---
  // Wall w is a partition: no door leaf or window goes on it.
  void SetInterior(int w) { interior_[w] = true; }
  // A doorway [a, b] along wall w: no skirting, socket or wall item across it, and the floor `clear`
  // metres deep in front of it kept free, so that furniture never blocks the way through.
  void Opening(int w, double a, double b, double clear);

  // --- Furniture groups (layout.cpp). ---
  bool DeskSet();
  bool DiningSet();
  // A sofa (or, `lounge`, a low armchair no standard fixes) with a coffee table in front.
  bool Lounge(bool lounge = false);
  bool Bedroom();
  bool Kitchen();
  // A low sideboard or TV cabinet against a wall: a top at no standard height.
  bool Sideboard();
  bool ShelfOrCabinet();

 private:
  struct WallRange {
    int wall;
    double a, b;
    double lo, top;  // vertical extent
    bool poster;
  };

  // --- Objects and the space they take (layout_builder.cpp). ---
  // Starts an object at floor position `p` with yaw; parts are given in its local frame.
  SceneObject& Begin(FurnitureClass cls, const Vector2d& p, double yaw, double top);
  // A part from local min/max corners (x right, y forward/into the room, z up).
  void Part(const Vector3d& lo, const Vector3d& hi, int material, bool cylinder = false);
  // Reserves a footprint inside the room clear of every other by `margin`.
  bool Reserve(const Footprint& f, double margin = 0.05);
  // A floor position against wall `w` (0: y = 0, 1: x = W, 2: y = D, 3: x = 0), `along` metres
  // from the wall's start, `depth` deep: centre and the yaw that turns local +y into the room.
  void WallPlace(int w, double along, double depth, Vector2d& center, double& yaw) const;
  double WallLength(int w) const { return w % 2 == 0 ? s_.width : s_.depth; }
  // Reserves [a, b] along wall w for an item standing on the floor up to `top`. It may go
  // below a poster that hangs higher, not beside any other wall item.
  bool ReserveWall(int w, double a, double b, double top);
  // A free stretch of some wall for a w x d box up to `top`, reserved: its centre and yaw.
  bool ReserveAgainstWall(double w, double d, double top, Vector2d& c, double& yaw);
  // The corner block gets the skirting of the walls it is part of, along its faces towards the room.
  void BlockSkirting(int board, double h);

  // --- Furniture pieces (furniture.cpp). ---
  void Desk(const Vector2d& p, double yaw, double top, double w, double d, FurnitureClass cls);
  // Books, boxes and laptops on a surface: horizontal surfaces at other heights.
  void Clutter(const Vector2d& p, double yaw, double top, double w, double d);
  void Chair(const Vector2d& p, double yaw, double seat);
  void OfficeChair(const Vector2d& p, double yaw, double seat);
  void Stool(const Vector2d& p, double yaw, double seat);
  void Sofa(const Vector2d& p, double yaw, double seat, double w, FurnitureClass cls = FurnitureClass::kSofa);
  void Bed(const Vector2d& p, double yaw, double top);
  void Counter(const Vector2d& p, double yaw, double top, double len);
  void CoffeeTable(const Vector2d& p, double yaw, double top);
  void Shelf(const Vector2d& p, double yaw, double w, double d, double height);
  void Cabinet(const Vector2d& p, double yaw, double w, double d, double top, FurnitureClass cls = FurnitureClass::kCabinet);

  // Whether [a, b] along wall w comes within `margin` of a doorway.
  bool CrossesOpening(int w, double a, double b, double margin) const;

  std::vector<Footprint> used_;
  std::vector<WallRange> wall_used_;
  std::vector<WallRange> openings_;  // a flat's doorways (empty for one room: nothing changes)
  bool interior_[4] = {false, false, false, false};
  const SynthConfig& cfg_;
  Rng& rng_;
  SynthScene& s_;
};

// The room's floor, wall and ceiling materials (layout.cpp): the walls' paint is returned for a flat's partitions.
Vector3d RoomSurfaces(Rng& rng, SynthScene& s, LayoutBuilder& b);
// Everything in a room once its shape is set (layout.cpp): wall details, doors and windows, the
// groups of its kind, storage and posters.
void FurnishRoom(const SynthConfig& cfg, Rng& rng, SynthScene& s, LayoutBuilder& b);

}  // namespace metricsfm::synth
