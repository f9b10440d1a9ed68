// WS/aligned/: alignment.json, segments.json, segments.ply, cloud.ply (docs/formats.md,
// docs/align_segment.md).
#include <Eigen/LU>
#include <cmath>
#include <nlohmann/json.hpp>

#include "metricsfm/error.hpp"
#include "metricsfm/internal/json.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/io/point_cloud.hpp"
#include "metricsfm/pipeline/artifacts.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace metricsfm {
namespace {

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json AlignmentJson(const Alignment& a) {
  json rot = json::array();
  for (int r = 0; r < 3; ++r) rot.push_back(json::array({a.rotation(r, 0), a.rotation(r, 1), a.rotation(r, 2)}));
  json j = {{"rotation", rot},
            {"floor_offset", a.floor_offset},
            {"up", Vec(a.up_input)},
            {"confidence", a.confidence},
            {"floor_found", a.floor_found},
            {"floor_share", a.floor_share},
            {"up_source", a.up_source},
            {"points", a.points},
            {"nonfinite_points", a.nonfinite_points},
            {"cameras", a.cameras},
            {"warnings", a.warnings}};
  if (a.camera_plane_angle_deg >= 0) j["camera_plane_angle_deg"] = a.camera_plane_angle_deg;
  if (a.vertical_lines > 0)
    j["vertical_lines"] = {{"lines", a.vertical_lines},
                           {"images", a.vertical_line_images},
                           {"sigma_deg", a.vertical_lines_sigma_deg},
                           {"angle_to_planes_deg", a.line_plane_angle_deg}};
  if (a.cameras > 0)
    j["camera_height"] = {{"min", a.min_camera_height}, {"max", a.max_camera_height}, {"mean", a.mean_camera_height}};
  return j;
}

json SegmentsJson(const Segmentation& seg) {
  json list = json::array();
  for (const auto& s : seg.segments)
    list.push_back({{"id", s.id},
                    {"class", SegmentClassName(s.kind)},
                    {"normal", Vec(s.normal)},
                    {"centroid", Vec(s.centroid)},
                    {"height", s.height},
                    {"height_spread", s.height_spread},
                    {"extent", Vec(s.extent)},
                    {"area", s.area},
                    {"num_points", s.num_points},
                    {"is_floor", s.is_floor},
                    {"is_ceiling", s.is_ceiling},
                    {"thickness", s.thickness},
                    {"side_cover", s.side_cover}});
  json j = {{"segments", list}, {"point_spacing", seg.point_spacing}, {"voxel_size", seg.voxel_size}};
  j["ceiling_height"] = seg.ceiling_height ? json(*seg.ceiling_height) : json(nullptr);
  return j;
}

json Parse(const fs::path& file) {
  const std::string text = ReadFileToString(file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    ThrowBadInput(file.string(), "", std::string("not valid JSON: ") + e.what());
  }
}

Eigen::Vector3d ReadVec(const json& j, const std::string& key, const fs::path& file, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    ThrowBadInput(file.string(), where, "\"" + key + "\" must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[key][static_cast<std::size_t>(i)].is_number())
      ThrowBadInput(file.string(), where, "\"" + key + "\" must be an array of 3 numbers");
    v(i) = j[key][static_cast<std::size_t>(i)].get<double>();
  }
  return v;
}

template <typename T>
T Get(const json& j, const std::string& key, const fs::path& file, const std::string& where) {
  if (!j.contains(key)) ThrowBadInput(file.string(), where, "missing \"" + key + "\"");
  try {
    return j[key].get<T>();
  } catch (const json::exception&) {
    ThrowBadInput(file.string(), where, "\"" + key + "\" has the wrong type");
  }
}

}  // namespace

void WriteAlignedOutputs(const fs::path& dir, const Alignment& alignment, const PointCloud& aligned,
                         const Segmentation& segmentation) {
  if (segmentation.labels.size() != aligned.size())
    throw Error(ErrorKind::kInternal, "aligned outputs: " + std::to_string(segmentation.labels.size()) +
                                          " labels for " + std::to_string(aligned.size()) + " points");
  fs::create_directories(dir);
  WritePly(aligned, dir / "cloud.ply");
  WritePly(SegmentsCloud(aligned, segmentation), dir / "segments.ply");
  json_util::WriteJsonFile(dir / "segments.json", SegmentsJson(segmentation), 1);
  json_util::WriteJsonFile(dir / "alignment.json", AlignmentJson(alignment), 1);
}

void WriteAlignedScene(const fs::path& dir, const AlignedScene& scene) {
  WriteAlignedOutputs(dir, scene.alignment, scene.cloud, scene.segmentation);
}

AlignedScene ReadAlignedScene(const fs::path& dir) {
  AlignedScene s;
  s.alignment = ReadAlignmentJson(dir / "alignment.json");
  s.segmentation.segments = ReadSegmentsJson(dir / "segments.json");
  s.segmentation.ceiling_height = ReadCeilingHeight(dir / "segments.json");
  s.segmentation.point_spacing = ReadPointSpacing(dir / "segments.json");
  s.cloud = ReadPly(dir / "cloud.ply");
  const PointCloud labelled = ReadPly(dir / "segments.ply");
  const ScalarField* f = labelled.FindField("segment");
  if (!f || labelled.size() != s.cloud.size())
    ThrowBadInput((dir / "segments.ply").string(), "", "needs a \"segment\" field with one value per point of cloud.ply");
  s.segmentation.labels.reserve(f->values.size());
  const int n = static_cast<int>(s.segmentation.segments.size());
  for (double v : f->values) {
    const int l = static_cast<int>(std::lround(v));
    if (l < -1 || l >= n) ThrowBadInput((dir / "segments.ply").string(), "", "segment label " + std::to_string(l) + " out of range");
    s.segmentation.labels.push_back(l);
  }
  return s;
}

Alignment ReadAlignmentJson(const fs::path& file) {
  const json j = Parse(file);
  if (!j.is_object()) ThrowBadInput(file.string(), "", "expected a JSON object");
  Alignment a;
  if (!j.contains("rotation") || !j["rotation"].is_array() || j["rotation"].size() != 3)
    ThrowBadInput(file.string(), "", "\"rotation\" must be 3 rows of 3 numbers");
  for (int r = 0; r < 3; ++r) {
    const json& row = j["rotation"][static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 3) ThrowBadInput(file.string(), "", "\"rotation\" must be 3 rows of 3 numbers");
    for (int c = 0; c < 3; ++c) {
      if (!row[static_cast<std::size_t>(c)].is_number())
        ThrowBadInput(file.string(), "", "\"rotation\" must be 3 rows of 3 numbers");
      a.rotation(r, c) = row[static_cast<std::size_t>(c)].get<double>();
    }
  }
  if ((a.rotation * a.rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || a.rotation.determinant() < 0)
    ThrowBadInput(file.string(), "", "\"rotation\" is not a rotation matrix");
  a.floor_offset = Get<double>(j, "floor_offset", file, "");
  a.up_input = ReadVec(j, "up", file, "");
  a.confidence = Get<double>(j, "confidence", file, "");
  a.floor_found = Get<bool>(j, "floor_found", file, "");
  if (j.contains("floor_share")) a.floor_share = Get<double>(j, "floor_share", file, "");
  a.up_source = Get<std::string>(j, "up_source", file, "");
  a.points = Get<std::size_t>(j, "points", file, "");
  if (j.contains("nonfinite_points")) a.nonfinite_points = Get<std::size_t>(j, "nonfinite_points", file, "");
  if (j.contains("cameras")) a.cameras = Get<std::size_t>(j, "cameras", file, "");
  if (j.contains("camera_plane_angle_deg")) a.camera_plane_angle_deg = Get<double>(j, "camera_plane_angle_deg", file, "");
  if (j.contains("vertical_lines") && j["vertical_lines"].is_object()) {
    const json& v = j["vertical_lines"];
    a.vertical_lines = Get<std::size_t>(v, "lines", file, "vertical_lines");
    a.vertical_line_images = Get<std::size_t>(v, "images", file, "vertical_lines");
    a.vertical_lines_sigma_deg = Get<double>(v, "sigma_deg", file, "vertical_lines");
    a.line_plane_angle_deg = Get<double>(v, "angle_to_planes_deg", file, "vertical_lines");
  }
  if (j.contains("camera_height") && j["camera_height"].is_object()) {
    a.min_camera_height = Get<double>(j["camera_height"], "min", file, "camera_height");
    a.max_camera_height = Get<double>(j["camera_height"], "max", file, "camera_height");
    a.mean_camera_height = Get<double>(j["camera_height"], "mean", file, "camera_height");
  }
  if (j.contains("warnings")) a.warnings = Get<std::vector<std::string>>(j, "warnings", file, "");
  return a;
}

std::vector<PlaneSegment> ReadSegmentsJson(const fs::path& file) {
  const json j = Parse(file);
  if (!j.is_object() || !j.contains("segments") || !j["segments"].is_array())
    ThrowBadInput(file.string(), "", "expected an object with a \"segments\" array");
  std::vector<PlaneSegment> out;
  for (std::size_t i = 0; i < j["segments"].size(); ++i) {
    const json& e = j["segments"][i];
    const std::string where = "segment " + std::to_string(i);
    if (!e.is_object()) ThrowBadInput(file.string(), where, "expected an object");
    PlaneSegment s;
    s.id = Get<int>(e, "id", file, where);
    const std::string cls = Get<std::string>(e, "class", file, where);
    if (cls == "horizontal")
      s.kind = SegmentClass::kHorizontal;
    else if (cls == "vertical")
      s.kind = SegmentClass::kVertical;
    else if (cls == "other")
      s.kind = SegmentClass::kOther;
    else
      ThrowBadInput(file.string(), where, "unknown class \"" + cls + "\"");
    s.normal = ReadVec(e, "normal", file, where);
    s.centroid = ReadVec(e, "centroid", file, where);
    s.height = Get<double>(e, "height", file, where);
    s.height_spread = Get<double>(e, "height_spread", file, where);
    s.extent = ReadVec(e, "extent", file, where);
    s.area = Get<double>(e, "area", file, where);
    s.num_points = Get<std::size_t>(e, "num_points", file, where);
    s.is_floor = Get<bool>(e, "is_floor", file, where);
    s.is_ceiling = Get<bool>(e, "is_ceiling", file, where);
    if (e.contains("thickness")) s.thickness = Get<double>(e, "thickness", file, where);
    if (e.contains("side_cover")) s.side_cover = Get<double>(e, "side_cover", file, where);
    out.push_back(s);
  }
  return out;
}

std::optional<double> ReadCeilingHeight(const fs::path& file) {
  const json j = Parse(file);
  if (!j.is_object() || !j.contains("ceiling_height")) ThrowBadInput(file.string(), "", "missing \"ceiling_height\"");
  if (j["ceiling_height"].is_null()) return std::nullopt;
  return Get<double>(j, "ceiling_height", file, "");
}

double ReadPointSpacing(const fs::path& file) {
  const json j = Parse(file);
  if (!j.is_object()) ThrowBadInput(file.string(), "", "expected a JSON object");
  return Get<double>(j, "point_spacing", file, "");
}

}  // namespace metricsfm
