// Inline SVG charts and the page frame shared by the evaluation and run reports.
#include "html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace metricsfm::report {
namespace {

constexpr double kW = 640, kH = 260, kLeft = 60, kRight = 20, kTop = 20, kBottom = 45;

std::string F(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", x);
  return b;
}

// A "nice" axis step (1, 2 or 5 times a power of ten) for about `n` ticks over `range`.
double NiceStep(double range, int n) {
  if (!(range > 0)) return 1;
  const double raw = range / n, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string Axes(double x0, double x1, double y0, double y1, const std::string& xl, const std::string& yl) {
  std::string s;
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  s += "<line x1='" + F(kLeft) + "' y1='" + F(kTop + ph) + "' x2='" + F(kLeft + pw) + "' y2='" + F(kTop + ph) + "' class='axis'/>";
  s += "<line x1='" + F(kLeft) + "' y1='" + F(kTop) + "' x2='" + F(kLeft) + "' y2='" + F(kTop + ph) + "' class='axis'/>";
  const double xs = NiceStep(x1 - x0, 8), ys = NiceStep(y1 - y0, 5);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    const double px = kLeft + (x - x0) / (x1 - x0) * pw;
    s += "<line x1='" + F(px) + "' y1='" + F(kTop + ph) + "' x2='" + F(px) + "' y2='" + F(kTop + ph + 4) + "' class='axis'/>";
    s += "<text x='" + F(px) + "' y='" + F(kTop + ph + 16) + "' text-anchor='middle'>" + Num(x, "%g") + "</text>";
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9; y += ys) {
    const double py = kTop + ph - (y - y0) / (y1 - y0) * ph;
    s += "<line x1='" + F(kLeft - 4) + "' y1='" + F(py) + "' x2='" + F(kLeft + pw) + "' y2='" + F(py) + "' class='grid'/>";
    s += "<text x='" + F(kLeft - 6) + "' y='" + F(py + 4) + "' text-anchor='end'>" + Num(y, "%g") + "</text>";
  }
  s += "<text x='" + F(kLeft + pw / 2) + "' y='" + F(kH - 8) + "' text-anchor='middle'>" + Escape(xl) + "</text>";
  s += "<text x='14' y='" + F(kTop + ph / 2) + "' text-anchor='middle' transform='rotate(-90 14 " + F(kTop + ph / 2) + ")'>" + Escape(yl) + "</text>";
  return s;
}

std::string SvgOpen() {
  return "<svg xmlns='http://www.w3.org/2000/svg' width='" + F(kW) + "' height='" + F(kH) + "' viewBox='0 0 " + F(kW) + " " + F(kH) + "'>";
}

}  // namespace

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string Num(double x, const char* fmt) {
  if (!std::isfinite(x)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, fmt, x);
  return b;
}

std::string Page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'><title>" + Escape(title) +
         "</title>\n<style>\n"
         "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;margin:24px;color:#222;background:#fff;max-width:980px}\n"
         "h1{font-size:22px;border-bottom:3px solid #4a78b5;padding-bottom:6px}h2{font-size:17px;margin-top:28px;color:#2d4f80}\n"
         "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #bbb;padding:4px 10px;text-align:left;font-size:13px}\n"
         "th{background:#e8eef7}td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
         ".note{background:#fff6d6;border-left:4px solid #e0a800;padding:6px 10px;margin:8px 0}\n"
         ".bad{background:#fde2e2;border-left:4px solid #c62828;padding:6px 10px;margin:8px 0}\n"
         "svg{background:#fafafa;border:1px solid #ddd;margin:6px 0}svg text{font-size:11px;fill:#333}\n"
         ".axis{stroke:#333;stroke-width:1}.grid{stroke:#ddd;stroke-width:1}.marker{stroke:#c62828;stroke-width:1.5;stroke-dasharray:4 3}\n"
         ".legend{font-size:12px}\n"
         "</style></head><body>\n" +
         body + "\n</body></html>\n";
}

std::string BarChart(const std::vector<double>& counts, double x0, double bin, const std::string& x_label,
                     const std::string& y_label, const std::vector<Marker>& markers, const std::string& color) {
  const double x1 = x0 + bin * static_cast<double>(std::max<std::size_t>(1, counts.size()));
  double ymax = 0;
  for (double c : counts) ymax = std::max(ymax, c);
  if (ymax <= 0) ymax = 1;
  ymax *= 1.1;
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  std::string s = SvgOpen() + Axes(x0, x1, 0, ymax, x_label, y_label);
  const double bw = pw / static_cast<double>(std::max<std::size_t>(1, counts.size()));
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] <= 0) continue;
    const double h = counts[i] / ymax * ph;
    s += "<rect x='" + F(kLeft + static_cast<double>(i) * bw) + "' y='" + F(kTop + ph - h) + "' width='" + F(std::max(0.5, bw - 0.5)) +
         "' height='" + F(h) + "' fill='" + color + "'/>";
  }
  for (std::size_t k = 0; k < markers.size(); ++k) {
    const auto& m = markers[k];
    if (m.x < x0 || m.x > x1) continue;
    const double px = kLeft + (m.x - x0) / (x1 - x0) * pw;
    s += "<line x1='" + F(px) + "' y1='" + F(kTop) + "' x2='" + F(px) + "' y2='" + F(kTop + ph) + "' class='marker'/>";
    s += "<text x='" + F(px + 3) + "' y='" + F(kTop + 12 + 12 * static_cast<double>(k % 4)) + "' fill='#c62828'>" + Escape(m.label) + "</text>";
  }
  return s + "</svg>";
}

std::string LineChart(const std::vector<Series>& series, const std::string& x_label, const std::string& y_label, double y_max) {
  double x0 = 0, x1 = 0, ymax = y_max;
  bool first = true;
  for (const auto& se : series)
    for (std::size_t i = 0; i < se.x.size(); ++i) {
      if (first) x0 = x1 = se.x[i];
      first = false;
      x0 = std::min(x0, se.x[i]);
      x1 = std::max(x1, se.x[i]);
      if (y_max <= 0) ymax = std::max(ymax, se.y[i]);
    }
  if (!(x1 > x0)) x1 = x0 + 1;
  if (ymax <= 0) ymax = 1;
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  std::string s = SvgOpen() + Axes(x0, x1, 0, ymax, x_label, y_label);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& se = series[k];
    std::string pts;
    for (std::size_t i = 0; i < se.x.size() && i < se.y.size(); ++i)
      pts += F(kLeft + (se.x[i] - x0) / (x1 - x0) * pw) + "," + F(kTop + ph - std::min(se.y[i], ymax) / ymax * ph) + " ";
    s += "<polyline fill='none' stroke='" + se.color + "' stroke-width='2' points='" + pts + "'/>";
    s += "<rect x='" + F(kLeft + pw - 150) + "' y='" + F(kTop + ph - 40 + 16 * static_cast<double>(k)) + "' width='12' height='4' fill='" + se.color + "'/>";
    s += "<text class='legend' x='" + F(kLeft + pw - 134) + "' y='" + F(kTop + ph - 35 + 16 * static_cast<double>(k)) + "'>" + Escape(se.name) + "</text>";
  }
  return s + "</svg>";
}

std::string ScatterChart(const std::vector<double>& x, const std::vector<double>& y, const std::vector<std::string>& labels,
                         const std::string& x_label, const std::string& y_label, const std::vector<Guide>& guides) {
  double x1 = 0, y1 = 0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    x1 = std::max(x1, x[i]);
    y1 = std::max(y1, y[i]);
  }
  x1 = x1 > 0 ? x1 * 1.15 : 1;
  y1 = y1 > 0 ? y1 * 1.15 : 1;
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  auto px = [&](double v) { return kLeft + std::min(v, x1) / x1 * pw; };
  auto py = [&](double v) { return kTop + ph - std::min(v, y1) / y1 * ph; };
  std::string s = SvgOpen() + Axes(0, x1, 0, y1, x_label, y_label);
  for (const auto& g : guides) {
    // The line from the origin to where it leaves the plot, at the top or at the right.
    const double xe = g.slope * x1 > y1 ? y1 / g.slope : x1;
    s += "<line x1='" + F(px(0)) + "' y1='" + F(py(0)) + "' x2='" + F(px(xe)) + "' y2='" + F(py(g.slope * xe)) + "' class='marker'/>";
    s += "<text x='" + F(px(xe) - 4) + "' y='" + F(py(g.slope * xe) + 12) + "' text-anchor='end'>" + Escape(g.label) + "</text>";
  }
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    s += "<circle cx='" + F(px(x[i])) + "' cy='" + F(py(y[i])) + "' r='4' fill='#4a78b5'><title>" +
         Escape(i < labels.size() ? labels[i] : "") + "</title></circle>";
  }
  return s + "</svg>";
}

std::string HBarChart(const std::vector<std::string>& labels, const std::vector<double>& values, const std::string& unit) {
  double vmax = 0;
  for (double v : values) vmax = std::max(vmax, v);
  if (vmax <= 0) vmax = 1;
  const double row = 22, h = 20 + row * static_cast<double>(labels.size()), left = 120, width = kW - left - 90;
  std::string s = "<svg xmlns='http://www.w3.org/2000/svg' width='" + F(kW) + "' height='" + F(h) + "' viewBox='0 0 " + F(kW) + " " + F(h) + "'>";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const double y = 10 + row * static_cast<double>(i);
    const double w = std::max(1.0, values[i] / vmax * width);
    s += "<text x='" + F(left - 6) + "' y='" + F(y + 14) + "' text-anchor='end'>" + Escape(labels[i]) + "</text>";
    s += "<rect x='" + F(left) + "' y='" + F(y + 3) + "' width='" + F(w) + "' height='15' fill='#6a9a4a'/>";
    s += "<text x='" + F(left + w + 5) + "' y='" + F(y + 14) + "'>" + Num(values[i], "%.1f") + " " + Escape(unit) + "</text>";
  }
  return s + "</svg>";
}

std::string KeyValueTable(const std::vector<std::pair<std::string, std::string>>& rows, const std::string& id) {
  std::string s = id.empty() ? "<table>" : "<table id='" + Escape(id) + "'>";
  for (const auto& [k, v] : rows) s += "<tr><th>" + Escape(k) + "</th><td class='num'>" + v + "</td></tr>";
  return s + "</table>";
}

}  // namespace metricsfm::report
