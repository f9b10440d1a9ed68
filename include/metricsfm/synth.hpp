// Synthetic furnished rooms with exact ground truth: the lab every other stage is tested in.
// A procedural layout of furniture (boxes and cylinders with known top heights) inside a room,
// rendered by a small ray caster with procedural textures, seen by a handheld phone walk, a
// photo collection or a video. Deterministic: the same config and seed give the same bytes.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "metricsfm/options.hpp"
#include "metricsfm/io/camera_models.hpp"
#include "metricsfm/io/point_cloud.hpp"

namespace metricsfm {

// A height distribution in metres: normal(mean, sd) clipped to [lo, hi].
struct HeightPrior {
  double mean = 0, sd = 0, lo = 0, hi = 0;
};

// Furniture classes the generator places, with their defining surface.
enum class FurnitureClass {
  kDesk,          // top
  kTable,         // dining table top
  kChair,         // seat
  kOfficeChair,   // seat, on a column
  kStool,         // seat
  kSofa,          // seat cushion
  kBed,           // mattress top
  kCounter,       // kitchen worktop
  kCoffeeTable,   // top (confusable with seats)
  kShelf,         // distractor: shelves at arbitrary heights
  kCabinet,       // distractor: top at arbitrary height
  kDoor,          // leaf top (door height)
  kWindowsill,    // sill top
  kClutter,       // books, boxes, laptops on other furniture
  kPicture,       // posters and pictures on the walls (top edge recorded)
  kLoungeChair,   // low lounge chair seat (35-40 cm: no standard reading)
  kSideboard,     // low sideboard or TV cabinet top (45-55 cm: no standard)
};
const char* FurnitureClassName(FurnitureClass c);

struct FurnitureHeights {
  HeightPrior desk{0.74, 0.015, 0.70, 0.78};
  HeightPrior table{0.74, 0.015, 0.71, 0.77};
  HeightPrior chair{0.46, 0.015, 0.43, 0.50};
  HeightPrior office_chair{0.47, 0.02, 0.42, 0.52};
  HeightPrior stool{0.46, 0.02, 0.42, 0.50};
  HeightPrior sofa{0.43, 0.015, 0.40, 0.47};
  HeightPrior bed{0.60, 0.03, 0.52, 0.66};
  HeightPrior counter{0.90, 0.01, 0.88, 0.92};
  HeightPrior coffee_table{0.45, 0.02, 0.40, 0.50};
  HeightPrior door{2.03, 0.03, 2.00, 2.10};
  HeightPrior windowsill{0.90, 0.05, 0.80, 1.00};
  HeightPrior lounge_chair{0.37, 0.015, 0.34, 0.40};
  HeightPrior sideboard{0.50, 0.025, 0.45, 0.55};
  // Every class at its mean, no spread (tests of everything but the priors).
  void CollapseToMeans();
};

// Heights of real pieces from measurements and references rather than from the scale stage's
// priors table (datasets/furniture_priors.json), so that a corpus judging the scale stage does not
// draw from what it judges: the thesis (Kadamen 2015) measured desk tops at 72-80 cm, on average
// 2.2 cm above the 74 cm reference, and chair seats at 45-53 cm; dining tables 71-76 cm and dining
// chairs 43-48 cm (design references); office chairs adjust over 40-52 cm (EN 1335-1); sofas
// 38-50 cm; beds from low slatted bases (45 cm) to box springs (66 cm); EU worktops 87-94 cm.
// Classes no survey covers keep FurnitureHeights' values. `synth --heights surveyed`.
FurnitureHeights SurveyedFurnitureHeights();

enum class CapturePath { kWalk, kCollection, kVideo };

// What the room is furnished as. kMixed: a desk or a dining set, then groups by floor area (the
// default). The others are the kinds a scale corpus needs: kSparse is one desk and one chair,
// kNonStandard holds only furniture no standard fixes (lounge chairs, low sideboards, coffee
// tables), which a scale estimator must refuse.
enum class RoomKind { kMixed, kOffice, kMeeting, kKitchenDiner, kLiving, kBedroom, kSparse, kCluttered, kNonStandard };
const char* RoomKindName(RoomKind k);        // "mixed", "office", "meeting", "kitchen_diner", ...
RoomKind ParseRoomKind(const std::string& name);  // kUsage naming --room-kind for an unknown name

// The floor's shape: the rectangle, or an L (a full-height block in one corner, the room's own
// walls round it: a chimney breast, a bathroom built into a bedroom's corner).
// kChamfer: one corner cut off by a full-height wall at an angle to both axes (a bay, a chimney
// breast set across a corner), the walls a rectilinear outline cannot follow.
enum class RoomShape { kRectangle, kL, kChamfer };
const char* RoomShapeName(RoomShape s);          // "rectangle", "l", "chamfer"
RoomShape ParseRoomShape(const std::string& name);  // kUsage naming --room-shape for an unknown name

struct SynthConfig {
  std::uint64_t seed = 1;
  // Room size ranges (metres); drawn uniformly.
  double min_width = 3.0, max_width = 9.0;
  double min_ceiling = 2.4, max_ceiling = 3.5;
  int furniture_groups = 0;  // desk or table sets, sofas, ...; 0 = chosen from the floor area
  RoomKind room_kind = RoomKind::kMixed;
  RoomShape room_shape = RoomShape::kRectangle;
  // 1: one room. 0 or 2-4: a flat of that many rooms (0: 2-4 drawn from the seed) in a 7-12 x 5-9 m
  // rectangle, split by full-height partitions with one doorway each; each room furnished as a room
  // of `room_kind` (mixed: a kind drawn per room). A flat ignores the room size range; a shape other
  // than the rectangle is a usage error (Check).
  int rooms = 1;
  bool distractors = true;   // shelves, cabinets, clutter, windowsills
  FurnitureHeights heights;

  // Camera and capture.
  CapturePath path = CapturePath::kWalk;
  int num_images = 40;             // frames for video
  int width = 800, height = 600;
  double hfov_deg = 65;            // horizontal field of view
  double k1 = 0;                   // radial distortion (SIMPLE_RADIAL) when non-zero
  double min_camera_height = 1.3, max_camera_height = 1.7;
  double min_pitch_deg = 10, max_pitch_deg = 35;  // downwards
  double roll_jitter_deg = 3;
  double video_fps = 30;
  double video_speed = 0.6;        // metres per second along the path
  int motion_blur_samples = 1;     // >1: average sub-frame renders along the motion
  int supersample = 2;             // s x s rays per pixel
  double noise_sigma = 1.5;        // sensor noise, grey levels
  double exposure_jitter = 0.05;   // relative gain per image
  int jpeg_quality = 92;           // 0 writes PNG
  double scan_spacing = 0.02;      // metres between scan.ply points
  int threads = 0;                 // 0 = all cores

  void Check() const;              // kUsage naming the flag (--room-min, --k1, ...)
};

// Presets: "demo" (small, fast, for the README), "default", "video", "collection", "flat" (a walk
// of 120 images through a flat of 2-4 rooms).
SynthConfig SynthPreset(const std::string& name);

struct Box {
  // An oriented box: centre, half sizes, yaw about +z. Everything stands upright.
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
  double yaw = 0;
  int material = 0;
  bool cylinder = false;  // vertical cylinder inscribed in the box's x-y extent
};

struct SceneObject {
  FurnitureClass cls;
  double top_height = 0;         // height of the defining surface above the floor (m)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // footprint centre on the floor
  double yaw = 0;
  std::vector<int> boxes;        // indices into SynthScene::boxes
};

enum class MaterialKind { kWood, kTiles, kCarpet, kPlaster, kFabric, kMetal, kPaper, kPoster, kGlass };

struct Material {
  MaterialKind kind = MaterialKind::kPlaster;
  Eigen::Vector3d color{0.8, 0.8, 0.8};   // linear RGB, 0..1
  Eigen::Vector3d color2{0.6, 0.6, 0.6};
  double scale = 0.1;                      // metres: plank width, tile size, pattern size
  std::uint32_t seed = 0;
};

struct SynthCameraPose {
  std::string name;
  Eigen::Matrix3d R_cam_to_world = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double timestamp = 0;  // seconds (video)
  int room = 0;          // index into SynthScene::rooms (a flat; 0 for one room)
};

// A flat's room: the free floor between its walls and partitions' faces.
struct SynthRoom {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  RoomKind kind = RoomKind::kMixed;
};

// An opening in a partition: centred at `center` on the partition's mid-plane, `width` along it and
// `height` from the floor to the lintel, through a partition `thickness` thick. axis 0: the
// partition runs along y (x is fixed), 1: along x.
struct SynthDoorway {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double width = 0, height = 0, thickness = 0;
  int axis = 0;
  int rooms[2] = {0, 0};  // the rooms on its low and high side
};

struct SynthScene {
  double width = 0, depth = 0, ceiling = 0;  // room spans [0, width] x [0, depth] x [0, ceiling]
  std::vector<Material> materials;
  int floor_material = 0, wall_material[4] = {0, 0, 0, 0}, ceiling_material = 0;
  std::vector<Eigen::Vector2d> outline;  // the floor polygon, counter-clockwise (the rectangle, an L, a chamfered rectangle)
  int corner_block = -1;                 // the box that makes the room an L or cuts its corner (a part of the
                                         // room: no object; yawed for a chamfer), or -1
  std::vector<Box> boxes;
  std::vector<SceneObject> objects;
  // A flat (empty for one room): its rooms, doorways, and the boxes that make the partitions (full-height
  // pieces and the lintels over the doorways: parts of the building like corner_block, no object).
  std::vector<SynthRoom> rooms;
  std::vector<SynthDoorway> doorways;
  std::vector<int> partition_boxes;
  Camera camera;
  std::vector<SynthCameraPose> poses;
};

// The procedural layout and camera path for a config (no rendering).
SynthScene GenerateScene(const SynthConfig& config);

// Renders one view (8-bit BGR, OpenCV layout) with the scene's camera.
struct RenderedImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;
};
RenderedImage RenderView(const SynthScene& scene, const SynthConfig& config, std::size_t pose_index);

// Points on the exposed surfaces of the scene at `spacing` metres (the laser-scan stand-in).
PointCloud SampleScan(const SynthScene& scene, double spacing);

// Ray casting into the scene with the renderer's own tracer: the exact depth and normal of the
// surface a ray meets, for scoring depth maps and visibility against the truth.
struct SceneRayHit {
  double t = 0;  // along the ray: origin + t * dir
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};
class SceneRays {
 public:
  explicit SceneRays(const SynthScene& scene);  // `scene` must outlive this
  ~SceneRays();
  SceneRays(const SceneRays&) = delete;
  SceneRays& operator=(const SceneRays&) = delete;
  // The nearest surface along origin + t * dir (dir need not be unit length).
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, SceneRayHit& hit) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Everything to `out`: images/, truth.json, scan.ply, video.mp4 (video path). Atomic per file.
void WriteSynthDataset(const SynthConfig& config, const std::filesystem::path& out);

}  // namespace metricsfm
