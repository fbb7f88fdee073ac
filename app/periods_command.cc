// qocsim periods: a measured link's fleet AUC against the control period under both
// late-command policies, the gain scaled to keep kappa N tau, beside a perfect network at each
// period (docs/model.md §4b, docs/measured_networks.md).
#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "control/qoc_table.h"
#include "core/atomic_file.h"
#include "render/plot.h"
#include "studies/periods.h"
#include "viz/periods_figure.h"

namespace qocsim::app {
namespace {

struct PeriodsOptions {
  std::string scene, out = "out/periods";
  std::vector<std::string> set;
  std::string periods = "10ms,12ms,14ms,16ms,20ms,25ms,30ms";
  double gain_product = 0.0;  // kappa N tau; 0: the scene's
  bool force = false;
};

int RunPeriods(const PeriodsOptions& o) {
  auto scene = LoadSceneWithFlags(o.scene, o.set, "", "");
  if (!scene.ok()) return ReportError(scene.error());
  const core::TimeNs slot = network::SlotLengthNs(scene->scenario.cell.grid.mu);
  auto periods = ParsePeriodList(o.periods, slot, "--periods");
  if (!periods.ok()) return ReportError(periods.error());
  if (o.gain_product < 0 || !std::isfinite(o.gain_product)) {
    return ReportError(
        core::BadInput("must be > 0 (0: the scene's kappa N tau)", core::AtFlag("--gain-product")));
  }
  const double product = o.gain_product > 0 ? o.gain_product : studies::GainProduct(*scene);
  if (auto st = studies::CheckMeasuredScene(*scene, *periods, "periods"); !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  std::vector<studies::PeriodRow> rows;
  Progress progress("qocsim periods", "points");
  const std::size_t total = 2 * periods->size();
  for (core::TimeNs p : *periods) {
    for (auto late : {control::LateCommand::kDrop, control::LateCommand::kApplyIfNewer}) {
      auto row = studies::ComputeRow(*scene, p, product, late);
      if (!row.ok()) return ReportError(row.error());
      rows.push_back(*row);
      progress.Update(rows.size(), total);
    }
  }
  const std::string title = fmt::format(
      "{}: measured link against the period (N = {}, kappa N tau = {:.3g}, "
      "Monte-Carlo {} runs)",
      o.scene, scene->robots_count(), product, scene->scenario.table.runs);
  for (const auto& st :
       {outputs->Write("periods.csv", studies::PeriodsCsv(rows)),
        outputs->Write("periods.svg",
                       render::RenderSvg(viz::PeriodsFigure(
                           rows, title, scene->scenario.table.consensus.unstable_auc)))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  std::printf("wrote %s/periods.csv, periods.svg (%zu points)\n", o.out.c_str(), rows.size());
  return 0;
}

}  // namespace

CommandRunner RegisterPeriodsCommand(CLI::App& app) {
  auto o = std::make_shared<PeriodsOptions>();
  app.add_option("scene", o->scene, "Scene with network.link: measured")->required();
  app.add_option("--periods", o->periods, "Control periods, comma-separated")
      ->capture_default_str();
  app.add_option("--gain-product", o->gain_product,
                 "kappa N tau kept at every period (0: the scene's)")
      ->capture_default_str();
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  AddForceFlag(app, o->force);
  return [o] { return RunPeriods(*o); };
}

}  // namespace qocsim::app
