#include "viz/sweep_figure.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "sim/run_io.h"

namespace qocsim::viz {

namespace {

// A metric's axis label with its unit, from the fleet metrics' field list: "fleet_auc [s]".
std::string MetricLabel(const std::string& metric) {
  for (const auto& c : sim::FleetMetricColumns()) {
    if (c.name == metric) {
      return c.unit.empty() ? metric : fmt::format("{} [{}]", metric, c.unit);
    }
  }
  return metric;
}

// The unit an axis's values carry after their number ("10ms": "ms"; "0.5": none).
std::string ValueUnit(const std::string& value) {
  char* end = nullptr;
  std::strtod(value.c_str(), &end);
  return end && *end ? std::string(end) : std::string();
}

}  // namespace

render::Figure SweepFigure(const batch::SweepSpec& spec, const batch::SweepSummary& summary) {
  const batch::SweepAxis& first = spec.axes.front();
  const std::size_t n0 = first.values.size(), rest = spec.points() / n0;
  std::vector<double> x(n0);
  bool numeric = true;
  for (std::size_t i = 0; i < n0; ++i) {
    char* end = nullptr;
    x[i] = std::strtod(first.values[i][0].c_str(), &end);
    numeric = numeric && end != first.values[i][0].c_str() && std::isfinite(x[i]);
  }
  const auto keys = spec.AxisKeys();
  render::Figure fig;
  fig.title = fmt::format("Sweep over {} ({} points, {} seeds each)", first.keys[0], spec.points(),
                          spec.runs());
  for (std::size_t m = 0; m < std::min<std::size_t>(2, spec.metrics.size()); ++m) {
    const std::string unit = numeric ? ValueUnit(first.values[0][0]) : "";
    render::Panel panel{spec.metrics[m],
                        unit.empty() ? first.keys[0] : fmt::format("{} [{}]", first.keys[0], unit),
                        MetricLabel(spec.metrics[m]) + " (mean, 95% CI)",
                        false,
                        {}};
    panel.log_y = spec.metrics[m].find("auc") != std::string::npos;
    for (std::size_t r = 0; r < rest; ++r) {
      render::Series s;
      const auto values = spec.PointValues(r);  // point r: first axis at its first value
      for (std::size_t k = first.keys.size(); k < keys.size(); ++k) {
        const std::string leaf = keys[k].substr(keys[k].rfind('.') + 1);  // q_ul, not network.q_ul
        s.name += (s.name.empty() ? "" : ", ") + leaf + " " + values[k];
      }
      if (s.name.empty()) s.name = spec.metrics[m];
      for (std::size_t i = 0; i < n0; ++i) {
        const std::size_t p = i * rest + r;
        const double mean = summary.mean[p][m], ci = summary.ci95[p][m];
        if (!std::isfinite(mean)) continue;  // a point with no mean (a diverged run)
        s.x.push_back(numeric ? x[i] : static_cast<double>(i + 1));
        s.y.push_back(mean);
        s.lo.push_back(std::isfinite(ci) ? mean - ci : mean);
        s.hi.push_back(std::isfinite(ci) ? mean + ci : mean);
      }
      panel.series.push_back(std::move(s));
    }
    if (!numeric) {
      for (std::size_t i = 0; i < n0; ++i) panel.x_ticks.emplace_back(i + 1.0, first.values[i][0]);
    }
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

}  // namespace qocsim::viz
