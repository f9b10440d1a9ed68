// The run page's 3D view: the metric cloud packed into the page (10 bytes a point: positions as
// 16-bit steps of the bounding box, colour, class), drawn by cloud_view.js over three.js.
#include "cloud_view.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "html.hpp"

namespace metricsfm {
namespace {

// The script is kept in its own file (cloud_view.js) and compiled in as a string.
const char* const kViewScript =
#include "cloud_view_js.inc"
    ;

struct ClassStyle {
  const char* name;
  const char* color;
};
// Indexed by the ViewClass value.
constexpr ClassStyle kClassStyles[] = {
    {"unsegmented", "#b0b0b0"}, {"floor", "#6f8fb8"}, {"ceiling", "#c9b6e4"}, {"walls and other vertical surfaces", "#e8c26a"},
    {"horizontal surfaces (tops)", "#d9553b"}, {"other segments", "#5aa469"}};
static_assert(sizeof(kClassStyles) / sizeof(kClassStyles[0]) == static_cast<std::size_t>(ViewClass::kOther) + 1);

// A script's text made safe inside <script>: the HTML parser ends the element at "</script" and
// enters its escaped state at "<!--"; both are spelled with a JavaScript escape instead.
std::string ScriptSafe(std::string js) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"</script", "<\\/script"}, {"<!--", "<\\!--"}}) {
    for (std::size_t at = js.find(from); at != std::string::npos; at = js.find(from, at + to.size())) js.replace(at, from.size(), to);
  }
  return js;
}

void AppendUint16(std::string& out, unsigned v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>((v >> 8) & 0xff));
}

// Positions as steps of `step` metres from the box's corner, then colours, then classes.
std::string PackPoints(const ViewCloud& c, const Eigen::Vector3f& origin, double step) {
  const std::size_t n = c.positions.size();
  std::string out;
  out.reserve(10 * n);
  for (const auto& p : c.positions)
    for (int k = 0; k < 3; ++k) AppendUint16(out, static_cast<unsigned>(std::clamp(std::lround((p[k] - origin[k]) / step), 0L, 65535L)));
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) out.push_back(static_cast<char>(c.colors.empty() ? 160 : c.colors[i][k]));
  for (std::size_t i = 0; i < n; ++i) out.push_back(static_cast<char>(c.classes.empty() ? 0 : static_cast<int>(c.classes[i])));
  return out;
}

}  // namespace

ViewCloud SubsampleViewCloud(const ViewCloud& cloud, std::size_t max_points) {
  const std::size_t n = cloud.positions.size();
  ViewCloud out = cloud;
  out.source_points = cloud.source_points ? cloud.source_points : n;
  if (n <= max_points) return out;
  // A fixed seed: the same cloud always gives the same page.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(20150901);
  for (std::size_t i = 0; i < max_points; ++i) std::swap(order[i], order[i + rng() % (n - i)]);
  order.resize(max_points);
  std::sort(order.begin(), order.end());
  out.positions.clear();
  out.colors.clear();
  out.classes.clear();
  for (std::size_t i : order) {
    out.positions.push_back(cloud.positions[i]);
    if (!cloud.colors.empty()) out.colors.push_back(cloud.colors[i]);
    if (!cloud.classes.empty()) out.classes.push_back(cloud.classes[i]);
  }
  return out;
}

double FloorPointSigma(const ViewCloud& cloud) {
  std::vector<double> z;
  for (std::size_t i = 0; i < cloud.classes.size() && i < cloud.positions.size(); ++i)
    if (cloud.classes[i] == ViewClass::kFloor) z.push_back(cloud.positions[i].z());
  if (z.size() < 100) return 0;
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double m = median(z);
  for (double& v : z) v = std::abs(v - m);
  return 1.4826 * median(z);
}

namespace report {

std::string Base64(const std::string& bytes) {
  static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t left = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k) v = (v << 8) | (k < left ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out.push_back(k <= left ? kAlphabet[(v >> (18 - 6 * k)) & 63] : '=');
  }
  return out;
}

std::string CloudViewSection(const ViewCloud& cloud, const std::string& three_js, const std::string& reason) {
  std::string b = "<h2>3D view</h2>";
  if (cloud.positions.empty() || three_js.empty()) {
    const std::string why = !reason.empty()               ? reason
                            : cloud.positions.empty() ? "the metric cloud (WS/metric/segments.ply) is absent"
                                                      : "three.js (Debian package libjs-three) was not found";
    return b + "<p class='note' id='view3d-status'>No 3D view: " + Escape(why) + ".</p>";
  }
  Eigen::Vector3f lo = cloud.positions[0], hi = cloud.positions[0];
  for (const auto& p : cloud.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double step = std::max(1e-4, static_cast<double>((hi - lo).maxCoeff()) / 65535.0);
  const double point_sigma = cloud.point_sigma_m > 0 ? cloud.point_sigma_m : FloorPointSigma(cloud);
  nlohmann::ordered_json meta = {{"points", cloud.positions.size()},
                                 {"source_points", cloud.source_points ? cloud.source_points : cloud.positions.size()},
                                 {"origin", {lo.x(), lo.y(), lo.z()}},
                                 {"step", step},
                                 {"min", {lo.x(), lo.y(), lo.z()}},
                                 {"max", {hi.x(), hi.y(), hi.z()}},
                                 {"has_colors", !cloud.colors.empty()},
                                 {"scale_rel_sigma", cloud.scale_rel_sigma},
                                 {"point_sigma_m", point_sigma}};
  for (const auto& s : kClassStyles) meta["classes"].push_back({{"name", s.name}, {"color", s.color}});
  b += "<div id='view3d'><div class='view3d-bar'><button type='button' id='view3d-colour'>colour by class</button> "
       "<label><input type='checkbox' id='view3d-grid' checked> floor grid, 1 m</label> "
       "<button type='button' id='view3d-clear'>clear the points</button> "
       "<span>drag: orbit, right-drag: pan, wheel: zoom, click two points: their distance</span></div>"
       "<canvas id='view3d-canvas' style='width:940px;height:560px;border:1px solid #ddd;display:block'></canvas>"
       "<div id='view3d-legend' class='legend'>";
  for (const auto& s : kClassStyles)
    b += "<span style='margin-right:12px'><span style='display:inline-block;width:10px;height:10px;background:" + std::string(s.color) +
         "'></span> " + s.name + "</span>";
  b += "</div><p id='view3d-readout'>Click two points to read their distance.</p><p id='view3d-status'>" +
       std::to_string(cloud.positions.size()) + " points shown" +
       (meta["source_points"].get<std::size_t>() > cloud.positions.size()
            ? " of " + std::to_string(meta["source_points"].get<std::size_t>()) + " (an even subsample)"
            : std::string()) +
       "; a distance's 95 % error bar combines the scale's " + Num(100 * cloud.scale_rel_sigma, "%.2f") + " % with " +
       Num(1000 * point_sigma, "%.1f") + " mm of noise per point (the floor's spread).</p></div>";
  b += "<script type='application/json' id='view3d-meta'>" + ScriptSafe(meta.dump()) + "</script>";
  b += "<script type='application/octet-stream' id='view3d-points'>" + Base64(PackPoints(cloud, lo, step)) + "</script>";
  b += "<script>" + ScriptSafe(three_js) + "</script><script>" + ScriptSafe(kViewScript) + "</script>";
  return b;
}

}  // namespace report
}  // namespace metricsfm
