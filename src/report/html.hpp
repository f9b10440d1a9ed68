// Internal to src/report: HTML escaping, number formatting, the page frame, and inline SVG
// charts (bar histograms with labelled markers, line charts).
#pragma once

#include <string>
#include <vector>

namespace metricsfm::report {

std::string Escape(const std::string& s);
// printf-style number, or "n/a" for NaN / infinity.
std::string Num(double x, const char* fmt = "%.3g");

// <!DOCTYPE html> ... with the shared stylesheet; `body` is inserted as is.
std::string Page(const std::string& title, const std::string& body);

struct Marker {
  double x = 0;
  std::string label;
};

struct Series {
  std::string name;
  std::string color;
  std::vector<double> x, y;
};

// Histogram: counts[i] covers [x0 + i*bin, x0 + (i+1)*bin).
std::string BarChart(const std::vector<double>& counts, double x0, double bin, const std::string& x_label,
                     const std::string& y_label, const std::vector<Marker>& markers = {},
                     const std::string& color = "#4a78b5");
std::string LineChart(const std::vector<Series>& series, const std::string& x_label, const std::string& y_label,
                      double y_max = 0);
// Points (x[i], y[i]) with their labels as tooltips, and dashed guide lines y = slope * x.
struct Guide {
  double slope = 1;
  std::string label;
};
std::string ScatterChart(const std::vector<double>& x, const std::vector<double>& y, const std::vector<std::string>& labels,
                         const std::string& x_label, const std::string& y_label, const std::vector<Guide>& guides = {});
// Horizontal bars, one per label (timings).
std::string HBarChart(const std::vector<std::string>& labels, const std::vector<double>& values, const std::string& unit);

// A two-column table of (name, value) rows; values are inserted as HTML.
std::string KeyValueTable(const std::vector<std::pair<std::string, std::string>>& rows, const std::string& id = "");

}  // namespace metricsfm::report
