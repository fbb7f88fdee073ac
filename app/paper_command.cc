// qocsim paper: the paper's whole evaluation, with results, figures and the claims report.
#include <fmt/format.h>

#include <filesystem>
#include <map>

#include "api/requests.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/field_flags.h"
#include "core/atomic_file.h"
#include "render/plot.h"
#include "sim/resources.h"
#include "studies/paper.h"
#include "viz/html_report.h"

namespace qocsim::app {
namespace {

struct PaperOptions {
  studies::PaperConfig config;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  std::string out = "out/paper";
  bool force = false;
};

using studies::PaperCase;
using studies::PaperResults;

// One bar at x: a case's simulated mean QoC with its 95% CI.
void AddQocBar(render::Series& s, double x, const PaperCase& c) {
  s.x.push_back(x);
  s.y.push_back(c.eval.qoc_sim_mean);
  s.lo.push_back(c.eval.qoc_sim_mean - c.eval.qoc_sim_ci95);
  s.hi.push_back(c.eval.qoc_sim_mean + c.eval.qoc_sim_ci95);
}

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

int RunPaperCommand(const PaperOptions& o) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  const studies::PaperConfig& config = o.config;
  if (auto st = sim::ValidateScenario(config.base); !st.ok()) {
    return ReportError(AsFlag(st.error()));
  }
  if (auto st = core::CheckResources(studies::EstimatePaper(config), o.force, "--runs"); !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  Progress progress("qocsim paper", "cases");
  auto results = studies::RunPaper(
      config, [&](std::size_t done, std::size_t total) { progress.Update(done, total); });
  if (!results.ok()) return ReportError(results.error());
  const std::vector<studies::Claim> claims = studies::EvaluateClaims(*results);
  const std::string results_json = studies::PaperCasesJson(*results, claims);
  const std::string report_md = studies::PaperReport(*results, claims);
  std::vector<core::Status> staged{outputs->Write("results.json", results_json),
                                   outputs->Write("results.csv", studies::PaperCasesCsv(*results)),
                                   outputs->Write("report.md", report_md)};
  viz::HtmlReport report;
  report.title = "qocsim paper: the paper's evaluation";
  report.command_line = viz::CommandLine();
  report.seed =
      std::to_string(config.base.table.seed);  // the tables and closed loops derive theirs
  report.text_title = "Claims and cases (report.md)";
  report.text = report_md;
  const auto all = nlohmann::ordered_json::parse(results_json);
  if (all.contains("claims")) report.metrics = {{"claims", all.at("claims")}};
  for (auto rule : config.rules) {
    const std::string name = scheduler::ToString(rule);
    const std::pair<std::string, render::Figure> figures[] = {
        {"qoc_per_scheme_" + name, QocPerScheme(*results, rule)},
        {"delay_per_robot_" + name, DelayPerRobot(*results, rule)},
        {"qoc_vs_pattern_" + name, QocVsPattern(*results, rule)}};
    for (const auto& [file, figure] : figures) {
      const std::string svg = render::RenderSvg(figure);
      staged.push_back(outputs->Write(file + ".svg", svg));
      report.figures.emplace_back(file + ".svg", svg);
    }
  }
  staged.push_back(outputs->Write("report.html", viz::RenderHtmlReport(report)));
  for (const auto& st : staged) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  std::printf("wrote %s/results.json, results.csv, report.md and 6 figures (%zu cases)\n",
              o.out.c_str(), results->cases.size());
  return 0;
}

}  // namespace

CommandRunner RegisterPaperCommand(CLI::App& app) {
  auto o = std::make_shared<PaperOptions>();
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  AddForceFlag(app, o->force);
  FlagBinder binder(app, o->flag_error, api::kPaperKeysSwept);
  api::Fields(binder, o->config);
  return [o] { return RunPaperCommand(*o); };
}

}  // namespace qocsim::app
