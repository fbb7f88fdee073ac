// qocsim stability: the mean-square stability region in the (delay, reliability) plane, as CSV
// and a figure, with the reliability a backhaul law gives overlaid.
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/field_flags.h"
#include "control/stability.h"
#include "core/atomic_file.h"
#include "render/plot.h"
#include "sim/resources.h"
#include "viz/stability_figure.h"

namespace qocsim::app {
namespace {

struct StabilityOptions {
  control::StabilityConfig config;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  std::string out = "out/stability";
  bool force = false;
};

int RunStability(StabilityOptions& o, const std::string& command_line) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  if (auto st =
          core::CheckResources(sim::EstimateStability(o.config), o.force, core::AtFlag("--gains"));
      !st.ok()) {
    return ReportError(st.error());
  }
  auto rows = control::ComputeStability(o.config);
  if (!rows.ok()) return ReportError(AsFlag(rows.error()));
  const std::string described =
      (*network::MakeDelayLaw(network::BackhaulWithinPeriod(o.config.backhaul, o.config.period_ns)))
          ->Describe();
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  nlohmann::ordered_json json_rows = nlohmann::ordered_json::array();
  for (const auto& r : *rows) {
    json_rows.push_back({{"gain", r.gain},
                         {"d_ms", core::ToMs(r.delay_ns)},
                         {"p_star", std::isnan(r.p_star) ? nlohmann::ordered_json(nullptr)
                                                         : nlohmann::ordered_json(r.p_star)},
                         {"p_law", r.p_law},
                         {"rho_law", r.rho_law}});
  }
  const std::string json = nlohmann::ordered_json{{"qocsim_version", QOCSIM_VERSION},
                                                  {"command", command_line},
                                                  {"backhaul", described},
                                                  {"rows", json_rows}}
                               .dump(2) +
                           "\n";
  for (const auto& st :
       {outputs->Write("stability.csv", core::Csv(control::StabilityColumns(), *rows)),
        outputs->Write("stability.json", json),
        outputs->Write("stability.svg",
                       render::RenderSvg(viz::StabilityFigure(*rows, o.config, described)))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  std::printf("wrote %s/stability.csv, stability.json, stability.svg (%zu points)\n", o.out.c_str(),
              rows->size());
  return 0;
}

}  // namespace

CommandRunner RegisterStabilityCommand(CLI::App& app, const std::string& command_line) {
  auto o = std::make_shared<StabilityOptions>();
  FlagBinder binder(app, o->flag_error);
  control::Fields(binder, o->config);
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  AddForceFlag(app, o->force);
  return [o, command_line] { return RunStability(*o, command_line); };
}

}  // namespace qocsim::app
