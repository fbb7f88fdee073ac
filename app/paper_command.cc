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
#include "viz/paper_figures.h"

namespace qocsim::app {
namespace {

struct PaperOptions {
  studies::PaperConfig config;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  std::string out = "out/paper";
  bool force = false;
};

int RunPaperCommand(const PaperOptions& o) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  const studies::PaperConfig& config = o.config;
  if (auto st = sim::ValidateScenario(config.base); !st.ok()) {
    return ReportError(AsFlag(st.error()));
  }
  if (auto st =
          core::CheckResources(studies::EstimatePaper(config), o.force, core::AtFlag("--runs"));
      !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  Progress progress("qocsim paper", "cases");
  auto results = studies::RunPaper(config, progress.Callback());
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
        {"qoc_per_scheme_" + name, viz::QocPerScheme(*results, rule)},
        {"delay_per_robot_" + name, viz::DelayPerRobot(*results, rule)},
        {"qoc_vs_pattern_" + name, viz::QocVsPattern(*results, rule)}};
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
