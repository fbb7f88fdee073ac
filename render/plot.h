#pragma once
// Line plots for people, as SVG: one path for every figure qocsim writes (QoC table, per-run
// disagreement curves, ablation, paper figures). No GL, no data knowledge.
#include <optional>
#include <string>
#include <vector>

namespace qocsim::render {

struct Series {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // optional band (same length as x), e.g. a 95% CI
  std::string color;           // CSS colour; empty: next of the palette
  bool dashed = false;
  bool markers = true;
  bool bars = false;  // draw as bars centred on x (bar series of a panel side by side)
};

// A heatmap drawn in a panel instead of its series: cells over labelled columns (x) and rows
// (y), coloured by value (viridis, log or linear) with a colour bar, each with its value written
// in it; marked cells get a bold outline (a region, e.g. where an approximation holds). Yellow
// is always the good end: `low_is_good` puts it at the low values, so panels of one figure
// agree on what a colour means.
struct Heatmap {
  std::vector<std::string> columns, rows;  // labels, x left to right, y bottom to top
  std::vector<double> values;              // row-major: values[row * columns.size() + column]
  std::vector<char> marked;                // empty, or one per value
  std::vector<std::string> text;           // empty, or one per value: shown instead of a number
  bool log_scale = false;
  bool low_is_good = false;
  std::string value_label;  // the colour bar's label, with its unit
  std::string mark_legend;  // what an outlined cell means
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_y = false;  // non-positive values are dropped on a log axis
  std::vector<Series> series;
  std::vector<std::pair<double, std::string>> x_ticks;  // labelled ticks instead of numbers
  bool y_from_zero = false;                             // linear axis starts at 0 (bars)
  std::optional<Heatmap> heatmap;                       // drawn instead of the series
};

struct Figure {
  std::string title;
  std::vector<Panel> panels;  // side by side
  int panel_width = 520;      // px
  int height = 420;           // px
};

// Self-contained SVG document.
std::string RenderSvg(const Figure& figure);

// Text as XML/HTML character data or an attribute value (& < > " escaped).
std::string XmlEscape(const std::string& text);

// "Nice" tick positions covering [lo, hi] (about `target` of them).
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

}  // namespace qocsim::render
