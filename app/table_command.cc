// qocsim table: the Monte-Carlo QoC table of docs/model.md §7, as CSV, JSON and a figure.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "api/requests.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/field_flags.h"
#include "control/qoc_table.h"
#include "control/qoc_table_io.h"
#include "core/atomic_file.h"
#include "render/plot.h"
#include "sim/experiment.h"
#include "sim/resources.h"
#include "viz/table_figure.h"

namespace qocsim::app {

namespace {

struct TableOptions {
  api::TableRequest request;  // the flags write straight into its config
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  std::string out = "out/table";
  bool force = false;
};

int RunTable(TableOptions& o, const std::string& command_line) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  // Everything is validated before any output exists.
  auto model = api::CompileTable(o.request);
  if (!model.ok()) return ReportError(AsFlag(model.error()));
  const control::QocTableConfig* config = &model->config;
  if (config->normalisation == control::AucNormalisation::kRobot) {
    std::fprintf(stderr,
                 "qocsim table: warning: the per-robot mean AUC has no finite expectation for "
                 "p < 1 (robots that start near x_C); it grows with --runs. The median and p90 "
                 "are reported beside it; --normalisation fleet is well posed.\n");
  }
  const core::WorkEstimate work = sim::EstimateTable(*config, model->points.size());
  if (auto st = core::CheckResources(
          work, o.force, core::AtFlag(work.field.rfind("--", 0) == 0 ? work.field : "--curve"));
      !st.ok()) {
    return ReportError(st.error());
  }
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());

  // The exact method computes points; Monte-Carlo (and the Monte-Carlo half of both) runs.
  Progress progress("qocsim table",
                    model->config.method == control::TableMethod::kExact ? "points" : "runs");
  const control::QocTable table = control::ComputeQocTable(*model, progress.Callback());

  for (const auto& st :
       {outputs->Write("table.csv", control::TableToCsv(table)),
        outputs->Write("table.json", control::TableToJson(table, *config, command_line)),
        outputs->Write("table.svg", render::RenderSvg(viz::TableFigure(table, *config)))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  if (std::all_of(table.rows.begin(), table.rows.end(),
                  [](const control::TableRow& r) { return r.unstable_fraction >= 1.0; })) {
    std::fprintf(stderr,
                 "qocsim table: warning: every point is unstable (infinite AUC, QoC 0): the gain "
                 "kappa, the fleet or the delay is beyond the stability boundary (qocsim "
                 "stability); lower --kappa or --robots\n");
  }
  std::printf("wrote %s/table.csv, table.json, table.svg (%zu points, AUC_max %.6g s)\n",
              o.out.c_str(), table.rows.size(), table.auc_max);
  return 0;
}

}  // namespace

CommandRunner RegisterTableCommand(CLI::App& app, const std::string& command_line) {
  auto o = std::make_shared<TableOptions>();
  FlagBinder binder(app, o->flag_error);
  control::Fields(binder, o->request.config);
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  AddForceFlag(app, o->force);
  app.add_option("--scene", o->request.scene,
                 "Compute the table of this scene (its curves, link, period and gain; "
                 "scheduler.table_runs runs) instead of the flags'");
  app.add_option("--set", o->request.set, "With --scene: override a scene value, key.path=value");
  CLI::App* self = &app;
  return [o, command_line, self] {
    for (const CLI::Option* opt : self->get_options()) {
      const std::string name = opt->get_name();
      if (opt->count() > 0 && name != "--scene" && name != "--set" && name != "--out" &&
          name != "--force" && name != "--help" && name != "--quiet") {
        o->request.fields_given.push_back(name);
      }
    }
    return RunTable(*o, command_line);
  };
}

}  // namespace qocsim::app
