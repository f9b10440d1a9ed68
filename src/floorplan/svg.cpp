// The floor plan as an SVG page: metres to pixels with +y up, dimension lines with ticks.
#include <cmath>
#include <cstdio>

#include "drawing.hpp"

namespace metricsfm {
namespace {

constexpr double kMargin = 40;  // pixels

// Escaped for XML, with the labels' "+-" as the plus-minus sign.
std::string Escape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '+' && i + 1 < s.size() && s[i + 1] == '-') {
      out += "\u00b1";
      ++i;
      continue;
    }
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '\'') out += "&#39;";
    else out += c;
  }
  return out;
}

std::string F(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

struct Frame {
  const FloorPlan& plan;
  double s;
  double X(const Eigen::Vector2d& p) const { return kMargin + (p.x() - plan.min.x()) * s; }
  double Y(const Eigen::Vector2d& p) const { return kMargin + (plan.max.y() - p.y()) * s; }
  std::string Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& cls) const {
    return "<line class='" + cls + "' x1='" + F(X(a)) + "' y1='" + F(Y(a)) + "' x2='" + F(X(b)) + "' y2='" + F(Y(b)) + "'/>\n";
  }
  std::string Text(const Eigen::Vector2d& at, double height_m, double angle_deg, const std::string& text) const {
    const std::string x = F(X(at)), y = F(Y(at));
    return "<text x='" + x + "' y='" + y + "' font-size='" + F(std::max(9.0, height_m * s)) +
           "' text-anchor='middle' dominant-baseline='middle' transform='rotate(" + F(-angle_deg) + " " + x + " " + y + ")'>" +
           Escape(text) + "</text>\n";
  }
};

const char* LineClass(PlanLayer layer) {
  switch (layer) {
    case PlanLayer::kWallSeen: return "wall";
    case PlanLayer::kWallExtrapolated: return "wall extrapolated";
    case PlanLayer::kOpenSide: return "open";
    case PlanLayer::kDoorOpening: return "opening";
    case PlanLayer::kDoor: return "door";
    default: return "dim";
  }
}

}  // namespace

std::string FloorPlanSvg(const FloorPlan& plan, const std::string& title, double px_per_m) {
  const Frame f{plan, px_per_m};
  const double w = std::max(620.0, (plan.max.x() - plan.min.x()) * px_per_m + 2 * kMargin);  // the legend fits
  const double h = (plan.max.y() - plan.min.y()) * px_per_m + 2 * kMargin + 40;
  std::string s = "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" + F(w) +
                  "' height='" + F(h) + "' viewBox='0 0 " + F(w) + " " + F(h) + "'>\n<title>" + Escape(title) + "</title>\n";
  s += "<style>line{stroke-linecap:round}.wall{stroke:#222;stroke-width:6}.extrapolated{stroke:#777;stroke-dasharray:14 8}"
       ".open{stroke:#c62828;stroke-width:2;stroke-dasharray:3 6}.opening{stroke:#fff;stroke-width:8}.door{stroke:#8a5a2b;stroke-width:1.5}.dim{stroke:#2d4f80;stroke-width:1}"
       "text{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;fill:#222}.dimtext{fill:#2d4f80}</style>\n";
  s += "<rect x='0' y='0' width='" + F(w) + "' height='" + F(h) + "' fill='#fff'/>\n";
  for (const auto& l : plan.lines) s += f.Line(l.a, l.b, LineClass(l.layer));
  for (const auto& d : plan.dimensions) {
    const floorplan::DimensionDrawing dd = floorplan::DrawDimension(d);
    for (const auto& [a, b] : dd.lines) s += f.Line(a, b, "dim");
    s += "<g class='dimtext'>" + f.Text(dd.label_at, dd.kLabelHeight, dd.label_angle_deg, d.label) + "</g>";
  }
  for (const auto& t : plan.texts) s += f.Text(t.at, t.height, t.angle_deg, t.text);
  // A 1 m scale bar and the legend under the plan.
  const double y = h - 28, x0 = kMargin;
  s += "<line class='wall' x1='" + F(x0) + "' y1='" + F(y) + "' x2='" + F(x0 + px_per_m) + "' y2='" + F(y) + "' style='stroke-width:3'/>";
  s += "<text x='" + F(x0 + px_per_m + 8) + "' y='" + F(y + 4) + "' font-size='12'>1 m</text>";
  s += "<text x='" + F(x0) + "' y='" + F(y + 20) +
       "' font-size='12'>solid: wall seen; dashed: extrapolated; red dots: no wall found (the part seen); brown: doors</text>\n";
  return s + "</svg>\n";
}

}  // namespace metricsfm
