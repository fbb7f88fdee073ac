#include "render/plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace qocsim::render {
namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                    "#9467bd", "#8c564b", "#e377c2", "#17becf"};
constexpr int kLeft = 70, kRight = 20, kTop = 48, kBottom = 56;

std::string TickLabel(double v) {
  if (v == 0.0) return "0";
  const double a = std::abs(v);
  if (a >= 1e4 || a < 1e-3) return fmt::format("{:.0e}", v);
  return fmt::format("{:.6g}", v);
}

struct Axis {
  double lo, hi;
  bool log;
  double Map(double v, double p0, double p1) const {
    const double a = log ? std::log10(lo) : lo, b = log ? std::log10(hi) : hi;
    const double t = ((log ? std::log10(v) : v) - a) / (b - a);
    return p0 + t * (p1 - p0);
  }
};

void Extent(const Panel& panel, double& x0, double& x1, double& y0, double& y1) {
  x0 = y0 = std::numeric_limits<double>::infinity();
  x1 = y1 = -std::numeric_limits<double>::infinity();
  auto take_y = [&](double v) {
    if (!std::isfinite(v) || (panel.log_y && v <= 0.0)) return;
    y0 = std::min(y0, v);
    y1 = std::max(y1, v);
  };
  for (const Series& s : panel.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      take_y(s.y[i]);
      if (!s.lo.empty()) take_y(s.lo[i]);
      if (!s.hi.empty()) take_y(s.hi[i]);
    }
  }
  if (!(x0 <= x1)) x0 = 0, x1 = 1;
  if (std::any_of(panel.series.begin(), panel.series.end(),
                  [](const Series& s) { return s.bars; })) {
    x0 -= 0.5, x1 += 0.5;  // room for the outer bars
  }
  if (panel.y_from_zero && !panel.log_y) y0 = std::min(y0, 0.0);
  if (!(y0 <= y1)) y0 = panel.log_y ? 0.1 : 0, y1 = 1;
  if (x0 == x1) x0 -= 0.5, x1 += 0.5;
  if (panel.log_y) {
    y0 = std::pow(10.0, std::floor(std::log10(y0)));
    y1 = std::pow(10.0, std::ceil(std::log10(y1)));
    if (y0 == y1) y1 *= 10.0;
  } else {
    if (y0 == y1) y0 -= 0.5, y1 += 0.5;
    const auto ticks = NiceTicks(y0, y1);
    y0 = std::min(y0, ticks.front());
    y1 = std::max(y1, ticks.back());
  }
}

// Viridis at t in [0, 1], by linear interpolation of five stops.
std::string Viridis(double t) {
  static constexpr double kStops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  int rgb[3];
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<int>(std::lround(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c])));
  }
  return fmt::format("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2]);
}

// The colour bar at x: the colours from lo to hi (log10 values on a log scale) with its ends and
// middle labelled, the good end yellow.
void DrawColourBar(const Heatmap& h, double x, double py0, double py1, double lo, double hi,
                   std::string& svg) {
  constexpr int kStrips = 40;
  const double strip = (py0 - py1) / kStrips;
  for (int k = 0; k < kStrips; ++k) {
    const double t = (k + 0.5) / kStrips;  // bottom (lo) to top (hi)
    svg += fmt::format("<rect x='{:.2f}' y='{:.2f}' width='14' height='{:.2f}' fill='{}'/>", x,
                       py0 - (k + 1) * strip, strip + 0.5, Viridis(h.low_is_good ? 1 - t : t));
  }
  svg += fmt::format(
      "<rect x='{:.2f}' y='{:.2f}' width='14' height='{:.2f}' fill='none' stroke='#444'/>\n", x,
      py1, py0 - py1);
  if (!(hi >= lo)) return;
  for (double f : {0.0, 0.5, 1.0}) {
    const double v = lo + f * (hi - lo);
    svg += fmt::format("<text x='{:.2f}' y='{:.2f}' font-size='11'>{:.3g}</text>\n", x + 18,
                       py0 - f * (py0 - py1) + 4, h.log_scale ? std::pow(10.0, v) : v);
  }
  svg += fmt::format(
      "<text transform='translate({:.2f},{:.2f}) rotate(90)' text-anchor='middle' "
      "font-size='11'>{}</text>\n",
      x + 62, (py0 + py1) / 2, XmlEscape(h.value_label + (h.log_scale ? " (log)" : "")));
}

void DrawHeatmap(const Panel& panel, int ox, int width, int height, std::string& svg) {
  const Heatmap& h = *panel.heatmap;
  constexpr int kColourBar = 76;  // the bar, its numbers and its label, right of the cells
  const double px0 = ox + kLeft, px1 = ox + width - kRight - kColourBar;
  const double py0 = height - kBottom, py1 = kTop;
  const std::size_t nc = std::max<std::size_t>(1, h.columns.size());
  const std::size_t nr = std::max<std::size_t>(1, h.rows.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto scaled = [&](double v) { return h.log_scale ? std::log10(v) : v; };
  for (double v : h.values) {
    if (!std::isfinite(v) || (h.log_scale && v <= 0.0)) continue;
    lo = std::min(lo, scaled(v));
    hi = std::max(hi, scaled(v));
  }
  const double cw = (px1 - px0) / nc, ch = (py0 - py1) / nr;
  for (std::size_t r = 0; r < h.rows.size(); ++r) {
    for (std::size_t c = 0; c < h.columns.size(); ++c) {
      const std::size_t k = r * h.columns.size() + c;
      const double v = k < h.values.size() ? h.values[k] : std::nan("");
      const bool ok = std::isfinite(v) && (!h.log_scale || v > 0.0);
      const double f = ok && hi > lo ? (scaled(v) - lo) / (hi - lo) : 0.5;
      const double t = h.low_is_good ? 1.0 - f : f;  // where on viridis: 1 is yellow
      const double x = px0 + c * cw, y = py0 - (r + 1) * ch;
      svg += fmt::format("<rect x='{:.2f}' y='{:.2f}' width='{:.2f}' height='{:.2f}' fill='{}'/>",
                         x, y, cw, ch, ok ? Viridis(t) : "#bbbbbb");
      svg += fmt::format(
          "<text x='{:.2f}' y='{:.2f}' text-anchor='middle' font-size='11' fill='{}'>{}</text>\n",
          x + cw / 2, y + ch / 2 + 4, t > 0.6 ? "#000" : "#fff",
          k < h.text.size() && !h.text[k].empty() ? h.text[k]
          : ok                                    ? fmt::format("{:.3g}", v)
                                                  : "–");
    }
  }
  for (std::size_t k = 0; k < h.marked.size() && k < h.values.size(); ++k) {
    if (!h.marked[k]) continue;
    const std::size_t r = k / h.columns.size(), c = k % h.columns.size();
    svg += fmt::format(
        "<rect x='{:.2f}' y='{:.2f}' width='{:.2f}' height='{:.2f}' fill='none' stroke='#e6194b' "
        "stroke-width='3'/>\n",
        px0 + c * cw + 1.5, py0 - (r + 1) * ch + 1.5, cw - 3, ch - 3);
  }
  for (std::size_t c = 0; c < h.columns.size(); ++c) {
    svg += fmt::format("<text x='{:.2f}' y='{}' text-anchor='middle'>{}</text>\n",
                       px0 + (c + 0.5) * cw, py0 + 16, XmlEscape(h.columns[c]));
  }
  for (std::size_t r = 0; r < h.rows.size(); ++r) {
    svg += fmt::format("<text x='{}' y='{:.2f}' text-anchor='end'>{}</text>\n", px0 - 6,
                       py0 - (r + 0.5) * ch + 4, XmlEscape(h.rows[r]));
  }
  DrawColourBar(h, px1 + 12, py0, py1, lo, hi, svg);
  svg += fmt::format("<text x='{}' y='{}' text-anchor='middle' font-weight='bold'>{}</text>\n",
                     (px0 + px1) / 2, kTop - 14, XmlEscape(panel.title));
  svg += fmt::format(
      "<text x='{}' y='{}' text-anchor='middle'>{}</text>\n", (px0 + px1) / 2, height - 14,
      XmlEscape(panel.x_label +
                (h.mark_legend.empty() ? "" : "   (outlined: " + h.mark_legend + ")")));
  svg +=
      fmt::format("<text transform='translate({},{}) rotate(-90)' text-anchor='middle'>{}</text>\n",
                  ox + 18, (py0 + py1) / 2, XmlEscape(panel.y_label));
}

void DrawPanel(const Panel& panel, int ox, int width, int height, std::string& svg) {
  if (panel.heatmap) return DrawHeatmap(panel, ox, width, height, svg);
  double x0, x1, y0, y1;
  Extent(panel, x0, x1, y0, y1);
  const Axis ax{x0, x1, false}, ay{y0, y1, panel.log_y};
  const double px0 = ox + kLeft, px1 = ox + width - kRight;
  const double py0 = height - kBottom, py1 = kTop;
  auto X = [&](double v) { return ax.Map(v, px0, px1); };
  auto Y = [&](double v) { return ay.Map(v, py0, py1); };

  svg += fmt::format("<rect x='{}' y='{}' width='{}' height='{}' fill='white' stroke='#333'/>\n",
                     px0, py1, px1 - px0, py0 - py1);
  std::vector<std::pair<double, std::string>> xticks = panel.x_ticks;
  if (xticks.empty()) {
    for (double t : NiceTicks(x0, x1)) xticks.emplace_back(t, TickLabel(t));
  }
  for (const auto& [t, label] : xticks) {
    if (t < x0 - 1e-12 || t > x1 + 1e-12) continue;
    svg += fmt::format(
        "<line x1='{0:.2f}' y1='{1}' x2='{0:.2f}' y2='{2}' stroke='#ddd'/>"
        "<text x='{0:.2f}' y='{3}' text-anchor='middle'>{4}</text>\n",
        X(t), py0, py1, py0 + 16, XmlEscape(label));
  }
  std::vector<double> yticks;
  if (panel.log_y) {
    // Decades; over fewer than three of them, 2 and 5 times each decade too (one decade would
    // carry two labels only).
    const bool few = y1 / y0 < 1e3 * 1.0001;
    for (double t = y0; t <= y1 * 1.0001; t *= 10.0) {
      for (double m : {1.0, 2.0, 5.0}) {
        if (m == 1.0 || few) yticks.push_back(t * m);
      }
    }
  } else {
    yticks = NiceTicks(y0, y1);
  }
  for (double t : yticks) {
    if (t < y0 * (1 - 1e-12) - 1e-300 || t > y1 * (1 + 1e-12) + 1e-300) continue;
    svg += fmt::format(
        "<line x1='{0}' y1='{1:.2f}' x2='{2}' y2='{1:.2f}' stroke='#ddd'/>"
        "<text x='{3}' y='{4:.2f}' text-anchor='end'>{5}</text>\n",
        px0, Y(t), px1, px0 - 6, Y(t) + 4, TickLabel(t));
  }
  svg += fmt::format("<text x='{}' y='{}' text-anchor='middle' font-weight='bold'>{}</text>\n",
                     (px0 + px1) / 2, kTop - 14, XmlEscape(panel.title));
  svg += fmt::format("<text x='{}' y='{}' text-anchor='middle'>{}</text>\n", (px0 + px1) / 2,
                     height - 14, XmlEscape(panel.x_label));
  svg +=
      fmt::format("<text transform='translate({},{}) rotate(-90)' text-anchor='middle'>{}</text>\n",
                  ox + 18, (py0 + py1) / 2, XmlEscape(panel.y_label));

  auto visible = [&](double y) { return std::isfinite(y) && (!panel.log_y || y > 0.0); };
  int colour_index = 0;
  int legend_row = 0;
  bool any_diverged = false;
  const int bar_series = static_cast<int>(std::count_if(panel.series.begin(), panel.series.end(),
                                                        [](const Series& s) { return s.bars; }));
  int bar_index = 0;
  for (const Series& s : panel.series) {
    const std::string colour =
        s.color.empty() ? kPalette[colour_index++ % std::size(kPalette)] : s.color;
    if (s.bars) {
      const double slot = (X(1.0) - X(0.0)) * 0.8 / std::max(1, bar_series);
      const double offset = (bar_index++ - 0.5 * (bar_series - 1)) * slot;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!visible(s.y[i])) continue;
        const double cx = X(s.x[i]) + offset, top = Y(s.y[i]), base = Y(std::max(y0, 0.0));
        svg += fmt::format("<rect x='{:.2f}' y='{:.2f}' width='{:.2f}' height='{:.2f}' fill='{}'/>",
                           cx - slot / 2, std::min(top, base), slot * 0.95, std::abs(base - top),
                           colour);
        if (!s.lo.empty() && !s.hi.empty() && std::isfinite(s.lo[i]) && std::isfinite(s.hi[i])) {
          svg += fmt::format(
              "<line x1='{0:.2f}' y1='{1:.2f}' x2='{0:.2f}' y2='{2:.2f}' stroke='#222'/>", cx,
              Y(s.lo[i]), Y(s.hi[i]));
        }
      }
      svg += "\n";
    } else if (!s.lo.empty() && !s.hi.empty()) {
      // One band polygon per run of consecutive finite points.
      std::size_t i = 0;
      while (i < s.x.size()) {
        std::size_t j = i;
        while (j < s.x.size() && visible(s.hi[j]) && std::isfinite(s.lo[j])) ++j;
        if (j - i >= 2) {
          std::string band;
          for (std::size_t k = i; k < j; ++k) {
            band += fmt::format("{:.2f},{:.2f} ", X(s.x[k]), Y(std::min(s.hi[k], y1)));
          }
          for (std::size_t k = j; k-- > i;) {
            const double lo = panel.log_y && s.lo[k] <= y0 ? y0 : std::max(s.lo[k], y0);
            band += fmt::format("{:.2f},{:.2f} ", X(s.x[k]), Y(lo));
          }
          svg += fmt::format("<polygon points='{}' fill='{}' fill-opacity='0.18' stroke='none'/>\n",
                             band, colour);
        }
        i = std::max(j, i + 1);
      }
    }
    // A missing value breaks the line; a non-finite one (a diverged point) is marked with a
    // triangle on the top edge so it is not mistaken for a gap in the data.
    std::vector<std::string> runs(1);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (visible(s.y[i])) {
        runs.back() += fmt::format("{:.2f},{:.2f} ", X(s.x[i]), Y(s.y[i]));
        continue;
      }
      if (!runs.back().empty()) runs.emplace_back();
      if (std::isinf(s.y[i]) && s.y[i] > 0) {
        any_diverged = true;
        const double tx = X(s.x[i]);
        svg += fmt::format(
            "<path d='M{:.2f},{:.2f} l-4,8 h8 z' fill='{}'><title>{}: diverged at "
            "x = {}</title></path>\n",
            tx, py1, colour, XmlEscape(s.name), s.x[i]);
      }
    }
    for (const std::string& run : runs) {
      if (run.empty() || s.bars) continue;
      svg += fmt::format("<polyline points='{}' fill='none' stroke='{}' stroke-width='2'{}/>\n",
                         run, colour, s.dashed ? " stroke-dasharray='6,4'" : "");
    }
    if (s.markers && !s.bars) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (visible(s.y[i])) {
          svg += fmt::format("<circle cx='{:.2f}' cy='{:.2f}' r='2.5' fill='{}'/>", X(s.x[i]),
                             Y(s.y[i]), colour);
        }
      }
      svg += "\n";
    }
    // The legend's width from its longest name (about 7 px a character at 12 px), so no name
    // runs out of the box or the panel.
    std::size_t longest = 0;
    for (const Series& other : panel.series) longest = std::max(longest, other.name.size());
    const double box = std::min(px1 - px0, 44.0 + 7.0 * static_cast<double>(longest));
    if (legend_row == 0) {  // a white box keeps the legend readable over the data
      svg += fmt::format(
          "<rect x='{:.1f}' y='{}' width='{:.1f}' height='{}' fill='white' "
          "fill-opacity='0.85' stroke='#ccc'/>\n",
          px1 - box + 2, py1 + 4, box, 18 * panel.series.size() + 6);
    }
    const double ly = py1 + 16 + 18 * legend_row++;
    svg += fmt::format(
        "<line x1='{:.1f}' y1='{}' x2='{:.1f}' y2='{}' stroke='{}' stroke-width='2'{}/>"
        "<text x='{:.1f}' y='{}'>{}</text>\n",
        px1 - box + 8, ly, px1 - box + 32, ly, colour, s.dashed ? " stroke-dasharray='6,4'" : "",
        px1 - box + 38, ly + 4, XmlEscape(s.name));
  }
  if (any_diverged) {
    svg += fmt::format("<text x='{}' y='{}' font-size='11'>&#9650; diverged (infinite)</text>\n",
                       px0 + 6, py0 - 6);
  }
}

}  // namespace

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::floor(lo / step) * step; t <= hi + step * 0.999; t += step) {
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
    if (ticks.back() >= hi) break;
  }
  return ticks;
}

std::string RenderSvg(const Figure& figure) {
  const int panels = std::max<int>(1, static_cast<int>(figure.panels.size()));
  // Wide enough for the title at ~10 px per character (15 px bold).
  const int width =
      std::max(figure.panel_width * panels, static_cast<int>(10 * figure.title.size()));
  const int title_h = figure.title.empty() ? 0 : 28;
  std::string svg = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' viewBox='0 0 {0} {1}' "
      "font-family='DejaVu Sans, Arial, sans-serif' font-size='12'>\n"
      "<rect width='100%' height='100%' fill='white'/>\n",
      width, figure.height + title_h);
  if (title_h) {
    svg += fmt::format(
        "<text x='{}' y='20' text-anchor='middle' font-size='15' "
        "font-weight='bold'>{}</text>\n",
        width / 2, XmlEscape(figure.title));
  }
  svg += fmt::format("<g transform='translate(0,{})'>\n", title_h);
  const int panel_width = width / panels;
  for (int p = 0; p < static_cast<int>(figure.panels.size()); ++p) {
    DrawPanel(figure.panels[p], p * panel_width, panel_width, figure.height, svg);
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

}  // namespace qocsim::render
