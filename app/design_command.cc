// qocsim design: the period, gain and late policy that minimise a measured network's fleet AUC
// (studies/design.h), and how far the scene's own choice is from them.
#include <fmt/format.h>

#include <sstream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/atomic_file.h"
#include "render/plot.h"
#include "studies/design.h"
#include "viz/design_figure.h"

namespace qocsim::app {
namespace {

struct DesignOptions {
  std::string scene, out = "out/design";
  std::vector<std::string> set;
  std::string periods = "10ms,12ms,14ms,16ms,18ms,20ms,25ms,30ms";
  std::string products = "0.1,0.2,0.3,0.4,0.5,0.6,0.8,1,1.2";
  std::string policies = "drop,apply_if_newer";
  int refine = 7;
  bool force = false;
};

// One line per policy: its best point and the scene's own, and their ratio.
void PrintSummary(const studies::Design& design) {
  for (const studies::PolicyDesign& p : design.policies) {
    const studies::PeriodRow& own = p.scene;
    const std::string scene_text =
        fmt::format("the scene's {:g} ms, kappa N tau {:.3g}: {:.4g} s{}",
                    core::ToMs(own.period_ns), own.product, own.measured.auc_mean,
                    studies::Stable(own, design.unstable_auc) ? "" : " (unstable)");
    if (!p.best) {
      std::printf("%s: no stable point on the grid; %s\n", control::ToString(p.late),
                  scene_text.c_str());
      continue;
    }
    const studies::PeriodRow& b = *p.best;
    std::printf(
        "%s (%s): best %g ms, kappa N tau %.3g (kappa %.4g /s): fleet AUC %.4g s; %s, "
        "%.3gx the best\n",
        control::ToString(p.late), control::ToString(b.measured.method), core::ToMs(b.period_ns),
        b.product, b.kappa, b.measured.auc_mean, scene_text.c_str(),
        own.measured.auc_mean / b.measured.auc_mean);
  }
}

// The grid and policies of the flags.
core::Result<studies::DesignConfig> ParseConfig(const DesignOptions& o, core::TimeNs slot) {
  studies::DesignConfig c;
  c.refine = o.refine;
  if (o.refine < 3 || o.refine % 2 == 0)
    return core::BadInput("must be odd and >= 3", core::AtFlag("--refine"));
  auto periods = ParsePeriodList(o.periods, slot, "--periods");
  if (!periods.ok()) return periods.error();
  c.periods = *periods;
  auto products = ParsePositiveList(o.products, "--gain-products");
  if (!products.ok()) return products.error();
  c.products = *products;
  std::istringstream in(o.policies);
  for (std::string item; std::getline(in, item, ',');) {
    auto late = control::ParseLateCommand(item);
    if (!late.ok()) return core::BadInput(late.error().message, core::AtFlag("--policies"));
    c.policies.push_back(*late);
  }
  if (c.policies.empty()) return core::BadInput("no policy given", core::AtFlag("--policies"));
  return c;
}

int RunDesign(const DesignOptions& o, const std::string& command_line) {
  auto scene = LoadSceneWithFlags(o.scene, o.set, "", "");
  if (!scene.ok()) return ReportError(scene.error());
  auto config = ParseConfig(o, network::SlotLengthNs(scene->scenario.cell.grid.mu));
  if (!config.ok()) return ReportError(config.error());
  const studies::DesignConfig& c = *config;
  if (auto st = studies::CheckMeasuredScene(*scene, c.periods, "design"); !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  Progress progress("qocsim design", "points");
  auto design = studies::ComputeDesign(*scene, c, progress.Callback());
  if (!design.ok()) return ReportError(design.error());
  const std::string title =
      fmt::format("{}: fleet AUC over the period and gain (N = {}; Monte-Carlo: {} runs)", o.scene,
                  scene->robots_count(), scene->scenario.table.runs);
  for (const auto& st :
       {outputs->Write("design.csv", studies::DesignCsv(*design)),
        outputs->Write("design.json", studies::DesignJson(*design, command_line)),
        outputs->Write("design.svg", render::RenderSvg(viz::DesignFigure(*design, c, title)))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  PrintSummary(*design);
  std::printf("wrote %s/design.csv, design.json, design.svg\n", o.out.c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterDesignCommand(CLI::App& app, const std::string& command_line) {
  auto o = std::make_shared<DesignOptions>();
  app.add_option("scene", o->scene, "Scene with network.link: measured")->required();
  app.add_option("--periods", o->periods, "The grid's control periods, increasing")
      ->capture_default_str();
  app.add_option("--gain-products", o->products, "The grid's kappa N tau values, increasing")
      ->capture_default_str();
  app.add_option("--policies", o->policies, "Late-command policies: drop, apply_if_newer")
      ->capture_default_str();
  app.add_option("--refine", o->refine,
                 "Points per axis of the finer grid around each policy's best (odd)")
      ->capture_default_str();
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  AddForceFlag(app, o->force);
  return [o, command_line] { return RunDesign(*o, command_line); };
}

}  // namespace qocsim::app
