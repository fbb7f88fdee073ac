#include "viz/benchmark_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "render/plot.h"
#include "viz/html_report.h"

namespace qocsim::viz {
namespace {

// Each benchmark's largest metric deviation in tolerances (above 1: regressed), as bars over the
// benchmarks' numbers in the tables.
std::string DeviationSvg(const std::vector<batch::BenchmarkVerdict>& verdicts) {
  render::Series worst{.name = "largest deviation", .bars = true};
  render::Series limit{
      .name = "regression threshold", .color = "#c0392b", .dashed = true, .markers = false};
  render::Panel panel{.title = "Each benchmark's metrics against the reference",
                      .x_label = "benchmark (# in the tables)",
                      .y_label = "deviation [tolerances]",
                      .y_from_zero = true};
  for (std::size_t k = 0; k < verdicts.size(); ++k) {
    double deviation = 0;
    for (const auto& m : verdicts[k].metrics) deviation = std::max(deviation, m.Deviation());
    const double x = static_cast<double>(k + 1);
    worst.x.push_back(x), worst.y.push_back(std::min(deviation, 10.0));  // undefined: off scale
    panel.x_ticks.emplace_back(x, std::to_string(k + 1));
  }
  limit.x = {0.5, verdicts.size() + 0.5}, limit.y = {1.0, 1.0};
  panel.series = {worst, limit};
  return render::RenderSvg({.title = "qocsim benchmark", .panels = {panel}, .panel_width = 900});
}

}  // namespace

// benchmark.html: the verdicts as tables, the deviations' figure, and benchmark.md.
std::string BenchmarkHtml(const std::vector<batch::BenchmarkVerdict>& verdicts,
                          const std::string& title, const std::string& markdown) {
  nlohmann::ordered_json benchmarks = nlohmann::ordered_json::array(),
                         metrics = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < verdicts.size(); ++k) {
    const batch::BenchmarkVerdict& v = verdicts[k];
    benchmarks.push_back({{"#", k + 1},
                          {"benchmark", v.result.name},
                          {"verdict", v.regressed ? "regressed" : "ok"},
                          {"robots", v.result.robots},
                          {"seeds", v.result.seeds},
                          {"real_time_factor", v.result.real_time_factor},
                          {"real_time_factor_ratio", v.rtf_ratio},
                          {"peak_rss_mib", v.result.peak_rss_mib}});
    for (const auto& m : v.metrics) {
      metrics.push_back({{"#", k + 1},
                         {"metric", m.metric},
                         {"now", m.now.mean},
                         {"reference", m.reference.mean},
                         {"tolerance", m.tolerance},
                         {"deviation", m.Deviation()},
                         {"verdict", m.regressed ? "regressed" : "ok"}});
    }
  }
  HtmlReport report;
  report.title = "qocsim benchmark: " + title;
  report.command_line = CommandLine();
  report.seed = "1 to each benchmark's seeds";
  report.metrics = {{"benchmarks", benchmarks}, {"metrics", metrics}};
  report.figures = {
      {"The largest deviation of each benchmark's metrics, in tolerances (the "
       "combined 95% CIs): 0 is the reference to the bit, above 1 a regression",
       DeviationSvg(verdicts)}};
  report.text_title = "benchmark.md";
  report.text = markdown;
  return RenderHtmlReport(report);
}

}  // namespace qocsim::viz
