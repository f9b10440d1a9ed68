// The generator's front door: presets, the scene, and the dataset on disk (images/,
// truth.json, scan.ply, video.mp4). Each file is written under a temporary name and renamed.
#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "layout.hpp"
#include "metricsfm/geometry/plane_analysis.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/reconstruction.hpp"
#include "metricsfm/progress.hpp"

namespace fs = std::filesystem;

namespace metricsfm {

const char* FurnitureClassName(FurnitureClass c) {
  switch (c) {
    case FurnitureClass::kDesk: return "desk";
    case FurnitureClass::kTable: return "table";
    case FurnitureClass::kChair: return "chair";
    case FurnitureClass::kOfficeChair: return "office_chair";
    case FurnitureClass::kStool: return "stool";
    case FurnitureClass::kSofa: return "sofa";
    case FurnitureClass::kBed: return "bed";
    case FurnitureClass::kCounter: return "counter";
    case FurnitureClass::kCoffeeTable: return "coffee_table";
    case FurnitureClass::kShelf: return "shelf";
    case FurnitureClass::kCabinet: return "cabinet";
    case FurnitureClass::kDoor: return "door";
    case FurnitureClass::kWindowsill: return "windowsill";
    case FurnitureClass::kClutter: return "clutter";
    case FurnitureClass::kPicture: return "picture";
    case FurnitureClass::kLoungeChair: return "lounge_chair";
    case FurnitureClass::kSideboard: return "sideboard";
  }
  return "?";
}

namespace {
constexpr RoomKind kRoomKinds[] = {RoomKind::kMixed, RoomKind::kOffice, RoomKind::kMeeting, RoomKind::kKitchenDiner,
                                   RoomKind::kLiving, RoomKind::kBedroom, RoomKind::kSparse, RoomKind::kCluttered,
                                   RoomKind::kNonStandard};
}  // namespace

const char* RoomKindName(RoomKind k) {
  switch (k) {
    case RoomKind::kMixed: return "mixed";
    case RoomKind::kOffice: return "office";
    case RoomKind::kMeeting: return "meeting";
    case RoomKind::kKitchenDiner: return "kitchen_diner";
    case RoomKind::kLiving: return "living";
    case RoomKind::kBedroom: return "bedroom";
    case RoomKind::kSparse: return "sparse";
    case RoomKind::kCluttered: return "cluttered";
    case RoomKind::kNonStandard: return "nonstandard";
  }
  return "?";
}

const char* RoomShapeName(RoomShape s) {
  switch (s) {
    case RoomShape::kL: return "l";
    case RoomShape::kChamfer: return "chamfer";
    case RoomShape::kRectangle: break;
  }
  return "rectangle";
}

RoomShape ParseRoomShape(const std::string& name) {
  for (RoomShape s : {RoomShape::kRectangle, RoomShape::kL, RoomShape::kChamfer})
    if (name == RoomShapeName(s)) return s;
  throw Error(ErrorKind::kUsage, "--room-shape: unknown shape \"" + name + "\" (one of rectangle, l, chamfer)");
}

RoomKind ParseRoomKind(const std::string& name) {
  std::string all;
  for (RoomKind k : kRoomKinds) {
    if (name == RoomKindName(k)) return k;
    all += (all.empty() ? "" : ", ") + std::string(RoomKindName(k));
  }
  throw Error(ErrorKind::kUsage, "--room-kind: unknown kind \"" + name + "\" (one of " + all + ")");
}

void FurnitureHeights::CollapseToMeans() {
  for (HeightPrior* p : {&desk, &table, &chair, &office_chair, &stool, &sofa, &bed, &counter, &coffee_table, &door,
                         &windowsill, &lounge_chair, &sideboard})
    p->sd = 0;
}

FurnitureHeights SurveyedFurnitureHeights() {
  FurnitureHeights h;
  h.desk = {0.750, 0.022, 0.70, 0.80};
  h.table = {0.745, 0.015, 0.71, 0.78};
  h.chair = {0.465, 0.02, 0.42, 0.52};
  h.office_chair = {0.48, 0.03, 0.42, 0.55};
  h.stool = {0.47, 0.025, 0.42, 0.53};
  h.sofa = {0.44, 0.025, 0.38, 0.50};
  h.bed = {0.58, 0.06, 0.45, 0.70};
  h.counter = {0.905, 0.012, 0.87, 0.94};
  h.coffee_table = {0.42, 0.04, 0.35, 0.50};
  return h;
}

void SynthConfig::Check() const {
  CheckRange("--room-min", min_width, 2.0, 30.0);
  CheckRange("--room-max", max_width, 2.0, 30.0);
  if (min_width > max_width) CheckLess("--room-min", min_width, "--room-max", max_width);
  CheckRange("SynthConfig.min_ceiling", min_ceiling, 2.0, 10.0);
  CheckRange("SynthConfig.max_ceiling", max_ceiling, min_ceiling, 10.0);
  CheckRange("--images", num_images, 1, 100000);
  CheckRange("--width", width, 16, 8192);
  CheckRange("--height", height, 16, 8192);
  CheckRange("--fov", hfov_deg, 20.0, 120.0);
  CheckRange("--k1", k1, -1.0, 1.0);
  CheckRange("SynthConfig.min_camera_height", min_camera_height, 0.1, 5.0);
  CheckRange("SynthConfig.max_camera_height", max_camera_height, min_camera_height, 5.0);
  CheckRange("SynthConfig.max_pitch_deg", max_pitch_deg, min_pitch_deg, 89.0);
  CheckRange("--noise", noise_sigma, 0.0, 50.0);
  CheckRange("--jpeg-quality", jpeg_quality, 0, 100);
  CheckRange("--motion-blur", motion_blur_samples, 1, 16);
  CheckRange("--supersample", supersample, 1, 4);
  CheckRange("--scan-spacing", scan_spacing, 0.005, 1.0);
  CheckPositive("SynthConfig.video_fps", video_fps);
  CheckPositive("SynthConfig.video_speed", video_speed);
  CheckThreads("--threads", threads);
  CheckRange("--rooms", rooms, 0, 4);
  if (rooms != 1 && room_shape != RoomShape::kRectangle)
    throw Error(ErrorKind::kUsage, "--room-shape: a flat (--rooms other than 1) has rectangular rooms");
}

SynthConfig SynthPreset(const std::string& name) {
  SynthConfig c;
  if (name == "default") return c;
  if (name == "demo") {
    // Small and quick: a modest room, 30 photos of 640 x 480.
    c.min_width = 4.0;
    c.max_width = 5.5;
    c.num_images = 30;
    c.width = 640;
    c.height = 480;
    return c;
  }
  if (name == "video") {
    c.path = CapturePath::kVideo;
    c.num_images = 150;
    c.motion_blur_samples = 3;
    c.supersample = 1;
    return c;
  }
  if (name == "collection") {
    c.path = CapturePath::kCollection;
    return c;
  }
  if (name == "flat") {
    // A walk through a flat of 2-4 rooms (the seed chooses): more images, as there is more to see.
    c.rooms = 0;
    c.num_images = 120;
    return c;
  }
  throw Error(ErrorKind::kUsage, "unknown synth preset '" + name + "' (demo, default, video, collection, flat)");
}

SynthScene GenerateScene(const SynthConfig& config) {
  if (config.width < 16 || config.height < 16 || config.num_images < 1)
    throw Error(ErrorKind::kUsage, "synth: image size and count must be positive");
  if (config.min_width > config.max_width || config.min_width < 2.0)
    throw Error(ErrorKind::kUsage, "synth: room width range must be ordered and at least 2 m");
  synth::Rng rng(config.seed);
  SynthScene scene;
  synth::Rng layout_rng = rng.Fork(1), camera_rng = rng.Fork(2);
  if (config.rooms == 1) {
    synth::GenerateLayout(config, layout_rng, scene);
    synth::GenerateCameras(config, camera_rng, scene);
  } else {
    synth::GenerateFlat(config, layout_rng, scene);
    synth::GenerateFlatCameras(config, camera_rng, scene);
  }
  return scene;
}

namespace {

using nlohmann::ordered_json;

ordered_json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A flat's rooms (with the images taken in each), doorways and partition boxes; one room has none of these keys.
void FlatJson(const SynthScene& s, ordered_json& j) {
  ordered_json rooms = ordered_json::array();
  for (std::size_t r = 0; r < s.rooms.size(); ++r) {
    const SynthRoom& room = s.rooms[r];
    ordered_json images = ordered_json::array();
    for (std::size_t i = 0; i < s.poses.size(); ++i)
      if (s.poses[i].room == static_cast<int>(r)) images.push_back(i);
    rooms.push_back({{"x0", room.x0}, {"y0", room.y0}, {"x1", room.x1}, {"y1", room.y1}, {"kind", RoomKindName(room.kind)},
                     {"floor_area", (room.x1 - room.x0) * (room.y1 - room.y0)}, {"images", images}});
  }
  j["rooms"] = rooms;
  ordered_json doorways = ordered_json::array();
  for (const SynthDoorway& d : s.doorways)
    doorways.push_back({{"center", {d.center.x(), d.center.y()}}, {"width", d.width}, {"height", d.height},
                        {"thickness", d.thickness}, {"along", d.axis == 0 ? "y" : "x"}, {"rooms", {d.rooms[0], d.rooms[1]}}});
  j["doorways"] = doorways;
  ordered_json partitions = ordered_json::array();
  for (int b : s.partition_boxes) {
    const Box& box = s.boxes[static_cast<std::size_t>(b)];
    partitions.push_back({{"center", Vec(box.center)}, {"half_size", Vec(box.half)}});
  }
  j["partitions"] = partitions;
}

ordered_json TruthJson(const SynthConfig& cfg, const SynthScene& s, const std::string& ext) {
  ordered_json j;
  j["format"] = "metricsfm-synth-truth";
  j["version"] = 1;
  j["seed"] = cfg.seed;
  j["units"] = "metres";
  j["frame"] = "right-handed, z up, floor at z = 0; cameras x right, y down, z forward (COLMAP)";
  j["path"] = cfg.path == CapturePath::kWalk ? "walk" : cfg.path == CapturePath::kVideo ? "video" : "collection";
  j["room"] = {{"width", s.width}, {"depth", s.depth}, {"ceiling", s.ceiling}, {"kind", RoomKindName(cfg.room_kind)},
               {"shape", s.rooms.empty() ? RoomShapeName(cfg.room_shape) : "flat"}};
  ordered_json outline = ordered_json::array();
  for (const Eigen::Vector2d& p : s.outline) outline.push_back({p.x(), p.y()});
  j["room"]["outline"] = outline;
  j["room"]["floor_area"] = geometry::PolygonArea(s.outline);
  j["camera"] = {{"model", std::string(s.camera.Info().name)},
                 {"width", s.camera.width},
                 {"height", s.camera.height},
                 {"params", s.camera.params}};
  ordered_json images = ordered_json::array();
  for (const auto& p : s.poses) {
    const Eigen::Matrix3d R_wc = p.R_cam_to_world.transpose();
    const Eigen::Vector4d q = RotationToQuaternion(R_wc);
    const Eigen::Vector3d t = -R_wc * p.center;
    ordered_json rot = ordered_json::array();
    for (int r = 0; r < 3; ++r) rot.push_back({p.R_cam_to_world(r, 0), p.R_cam_to_world(r, 1), p.R_cam_to_world(r, 2)});
    images.push_back({{"name", p.name + ext},
                      {"timestamp", p.timestamp},
                      {"camera_to_world", {{"rotation", rot}, {"translation", Vec(p.center)}}},
                      {"colmap", {{"qvec", {q[0], q[1], q[2], q[3]}}, {"tvec", Vec(t)}}}});
    if (!s.rooms.empty()) images.back()["room"] = p.room;
  }
  j["images"] = images;
  ordered_json objects = ordered_json::array();
  for (const auto& o : s.objects) {
    ordered_json boxes = ordered_json::array();
    for (int b : o.boxes) {
      const Box& box = s.boxes[static_cast<std::size_t>(b)];
      boxes.push_back({{"center", Vec(box.center)}, {"half_size", Vec(box.half)}, {"yaw", box.yaw},
                       {"shape", box.cylinder ? "cylinder" : "box"}});
    }
    objects.push_back({{"class", FurnitureClassName(o.cls)}, {"top_height", o.top_height},
                       {"position", Vec(o.position)}, {"yaw", o.yaw}, {"parts", boxes}});
  }
  j["objects"] = objects;
  if (!s.rooms.empty()) FlatJson(s, j);
  return j;
}

}  // namespace

void WriteSynthDataset(const SynthConfig& cfg, const fs::path& out) {
  const SynthScene scene = GenerateScene(cfg);
  fs::create_directories(out / "images");
  const std::string ext = cfg.jpeg_quality > 0 ? ".jpg" : ".png";
  std::vector<int> params;
  if (cfg.jpeg_quality > 0) params = {cv::IMWRITE_JPEG_QUALITY, cfg.jpeg_quality};

  cv::VideoWriter video;
  const fs::path video_tmp = out / "video.tmp.mp4";
  if (cfg.path == CapturePath::kVideo) {
    video.open(video_tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), cfg.video_fps, cv::Size(cfg.width, cfg.height));
    if (!video.isOpened()) throw Error(ErrorKind::kInternal, video_tmp.string() + ": OpenCV cannot write MP4 video");
  }
  Progress progress("synth: render", scene.poses.size());
  for (std::size_t i = 0; i < scene.poses.size(); ++i) {
    RenderedImage img = RenderView(scene, cfg, i);
    const cv::Mat mat(img.height, img.width, CV_8UC3, img.bgr.data());
    std::vector<std::uint8_t> encoded;
    if (!cv::imencode(ext, mat, encoded, params)) throw Error(ErrorKind::kInternal, "synth: image encoding failed");
    WriteFileAtomically(out / "images" / (scene.poses[i].name + ext), [&](std::ofstream& f) {
      f.write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(encoded.size()));
    });
    if (video.isOpened()) video.write(mat);
    progress.Advance();
  }
  progress.Finish();
  if (video.isOpened()) {
    video.release();
    fs::rename(video_tmp, out / "video.mp4");
  }
  WriteFileAtomically(out / "truth.json", [&](std::ofstream& f) { f << TruthJson(cfg, scene, ext).dump(1) << "\n"; }, false);
  WritePly(SampleScan(scene, cfg.scan_spacing), out / "scan.ply");
}

}  // namespace metricsfm
