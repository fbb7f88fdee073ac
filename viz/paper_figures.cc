#include "viz/paper_figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace qocsim::viz {

using studies::PaperCase;
using studies::PaperResults;

namespace {

// One bar at x: a case's simulated mean QoC with its 95% CI.
void AddQocBar(render::Series& s, double x, const PaperCase& c) {
  s.x.push_back(x);
  s.y.push_back(c.eval.qoc_sim_mean);
  s.lo.push_back(c.eval.qoc_sim_mean - c.eval.qoc_sim_ci95);
  s.hi.push_back(c.eval.qoc_sim_mean + c.eval.qoc_sim_ci95);
}

}  // namespace

// Mean QoC per scheme, one panel per distribution, one bar series per pattern.
render::Figure QocPerScheme(const PaperResults& r, scheduler::ReliabilityRule rule) {
  render::Figure fig;
  fig.title = fmt::format("Mean QoC per scheme (closed loop, {} rule)", scheduler::ToString(rule));
  for (const char* dist : {"d1", "d2"}) {
    render::Panel panel{
        fmt::format("{} (sigma {})", dist, std::string(dist) == "d1" ? "0.25 ms" : "1 ms"),
        "scheme",
        "mean QoC",
        false,
        {}};
    panel.y_from_zero = true;
    panel.x_ticks = {{1, "1 max QoC"}, {2, "2 min delay"}, {3, "3 max delay"}, {4, "4 SOTA"}};
    for (const auto& pattern : r.config.patterns) {
      render::Series s;
      s.name = pattern;
      s.bars = true;
      for (const PaperCase& c : r.cases) {
        if (c.rule != rule || c.distribution != dist || c.pattern != pattern) continue;
        AddQocBar(s, c.scheme, c);
      }
      panel.series.push_back(std::move(s));
    }
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

// Planned delay of every robot (sorted) per scheme, d2, one panel per pattern.
render::Figure DelayPerRobot(const PaperResults& r, scheduler::ReliabilityRule rule) {
  render::Figure fig;
  fig.title = fmt::format("Delay per robot, d2 ({} rule)", scheduler::ToString(rule));
  for (const auto& pattern : r.config.patterns) {
    render::Panel panel{pattern, "robot (sorted by delay)", "d_e2e [ms]", false, {}};
    panel.y_from_zero = true;
    for (const PaperCase& c : r.cases) {
      if (c.rule != rule || c.distribution != "d2" || c.pattern != pattern) continue;
      render::Series s;
      s.name = fmt::format("scheme {} (mean {:.2f} ms)", c.scheme, c.eval.delay_mean_ms);
      s.markers = false;
      std::vector<double> d = c.robot_delay_ms;
      std::sort(d.begin(), d.end());
      for (std::size_t i = 0; i < d.size(); ++i) s.x.push_back(i + 1), s.y.push_back(d[i]);
      panel.series.push_back(std::move(s));
    }
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

// Mean QoC per scheme against the TDD pattern, d2.
render::Figure QocVsPattern(const PaperResults& r, scheduler::ReliabilityRule rule) {
  render::Figure fig;
  fig.title = fmt::format("QoC per scheme vs TDD pattern, d2 ({} rule)", scheduler::ToString(rule));
  render::Panel panel{"", "TDD pattern", "mean QoC", false, {}};
  panel.y_from_zero = true;
  for (std::size_t k = 0; k < r.config.patterns.size(); ++k) {
    panel.x_ticks.emplace_back(k + 1, r.config.patterns[k]);
  }
  for (int scheme = 1; scheme <= 4; ++scheme) {
    render::Series s;
    s.name = fmt::format("scheme {}", scheme);
    s.bars = true;
    for (std::size_t k = 0; k < r.config.patterns.size(); ++k) {
      for (const PaperCase& c : r.cases) {
        if (c.rule == rule && c.distribution == "d2" && c.pattern == r.config.patterns[k] &&
            c.scheme == scheme) {
          AddQocBar(s, k + 1, c);
        }
      }
    }
    panel.series.push_back(std::move(s));
  }
  fig.panels.push_back(std::move(panel));
  return fig;
}

}  // namespace qocsim::viz
