// qocsim dimension: PRBs per robot, slots per period and the largest fleet that fits;
// qocsim tbs: the transport block of one allocation.
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <optional>

#include "api/requests.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/field_flags.h"
#include "network/link_loss.h"

namespace qocsim::app {

namespace {

struct DimensionOptions {
  api::DimensionRequest request;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  bool json = false;
};

int RunDimension(const DimensionOptions& o) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  auto report = api::Dimension(o.request);
  if (!report.ok()) return ReportError(AsFlag(report.error()));
  if (o.json) {
    std::printf("%s\n", ToJson(*report).dump(2).c_str());
    return 0;
  }
  const network::DimensioningConfig* config = &report->config;
  const network::DimensioningResult* r = &report->result;
  const std::optional<double>& bler = report->block_error;
  std::printf(
      "%d robots, %s, mu %d, %s period, pattern %s, MCS %d (table %d), %s per packet, "
      "method %s\n",
      config->robots, fmt::format("{}MHz", config->bandwidth_hz / 1e6).c_str(), config->grid.mu,
      core::FormatDuration(config->grid.period_ns).c_str(), config->grid.pattern.c_str(),
      config->link.mcs, static_cast<int>(config->link.mcs_table),
      fmt::format("{}bit", config->link.payload_bits).c_str(), network::ToString(config->method));
  if (bler) {
    std::printf("MCS %d chosen for %.2f dB: block error %.3g (link success %.6f)\n",
                config->link.mcs, *o.request.sinr_db, *bler, 1.0 - *bler);
  }
  std::printf("PRBs per slot (R): %d\n\n", r->prb_capacity);
  std::printf("%-28s %10s %10s\n", "", "uplink", "downlink");
  auto row = [](const char* name, auto ul, auto dl) {
    std::printf("%-28s %10s %10s\n", name, fmt::format("{}", ul).c_str(),
                fmt::format("{}", dl).c_str());
  };
  row("PRBs per robot (exact)", fmt::format("{:.3f}", r->ul.prb_exact),
      fmt::format("{:.3f}", r->dl.prb_exact));
  row("PRBs per robot", r->ul.prb_per_robot, r->dl.prb_per_robot);
  if (config->method == network::DimensioningMethod::kTbs)
    row("TBS [bit]", r->ul.tbs_bits, r->dl.tbs_bits);
  row("robots per slot", r->ul.robots_per_slot, r->dl.robots_per_slot);
  row("slots needed per period", r->ul.slots_needed, r->dl.slots_needed);
  row("slots in a period", r->ul.slots_available, r->dl.slots_available);
  row("largest fleet", r->ul.max_robots, r->dl.max_robots);
  std::printf("\n%s: %d robots fit at most.\n", r->feasible ? "feasible" : "NOT feasible",
              r->max_robots);
  for (const auto& s : r->suggestions) {
    std::printf("  would fit with %s %s (%s)\n", s.field.c_str(), s.value.c_str(),
                s.detail.c_str());
  }
  return 0;
}

struct TbsOptions {
  api::TbsRequest request;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  bool json = false;
};

int RunTbs(const TbsOptions& o) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  auto report = api::Tbs(o.request);
  if (!report.ok()) return ReportError(AsFlag(report.error()));
  if (o.json) {
    std::printf("%s\n", ToJson(*report).dump(2).c_str());
    return 0;
  }
  const network::TbsResult* r = &report->result;
  std::printf("TBS %lld bits (N_info %.4f -> %.0f, N_RE %d, %d code block%s, LDPC BG%d)\n",
              static_cast<long long>(r->tbs), r->n_info, r->n_info_quantized, r->n_re,
              r->code_blocks, r->code_blocks == 1 ? "" : "s", r->base_graph);
  return 0;
}

}  // namespace

CommandRunner RegisterDimensionCommand(CLI::App& app) {
  auto o = std::make_shared<DimensionOptions>();
  FlagBinder binder(app, o->flag_error);
  Fields(binder, o->request);
  app.add_option("--sinr", o->request.sinr_db,
                 "SINR [dB]: picks the highest MCS meeting --target-bler");
  app.add_option("--target-bler", o->request.target_bler, "Block error target for --sinr")
      ->capture_default_str();
  app.add_flag("--json", o->json, "Print a JSON object");
  return [o] { return RunDimension(*o); };
}

CommandRunner RegisterTbsCommand(CLI::App& app) {
  auto o = std::make_shared<TbsOptions>();
  FlagBinder binder(app, o->flag_error);
  Fields(binder, o->request);
  app.add_flag("--json", o->json, "Print a JSON object");
  return [o] { return RunTbs(*o); };
}

}  // namespace qocsim::app
