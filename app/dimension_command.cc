// qocsim dimension: PRBs per robot, slots per period and the largest fleet that fits;
// qocsim tbs: the transport block of one allocation.
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/field_flags.h"
#include "app/requests.h"
#include "network/link_loss.h"

namespace qocsim::app {

core::Result<DimensionReport> Dimension(const DimensionRequest& request) {
  DimensionReport report{request.cell, {}, std::nullopt};
  network::DimensioningConfig& c = report.config;
  if (request.sinr_db) {  // the SINR picks the MCS
    auto mcs = network::HighestMcsFor(c.link.mcs_table, *request.sinr_db, request.target_bler);
    if (!mcs.ok()) {
      return core::BadInput(mcs.error().message,
                            mcs.error().where == "target_bler" ? "target_bler" : "sinr");
    }
    c.link.mcs = *mcs;
  }
  auto r = network::Dimension(c);
  if (!r.ok()) return r.error();
  report.result = std::move(*r);
  if (request.sinr_db) {
    report.block_error = *network::BlockErrorRate(c.link.mcs_table, c.link.mcs, *request.sinr_db);
  }
  return report;
}

nlohmann::ordered_json ToJson(const DimensionReport& report) {
  const network::DimensioningConfig& c = report.config;
  const network::DimensioningResult& r = report.result;
  nlohmann::ordered_json suggestions = nlohmann::ordered_json::array();
  for (const auto& s : r.suggestions) {
    suggestions.push_back({{"field", s.field}, {"value", s.value}, {"detail", s.detail}});
  }
  return {{"method", network::ToString(c.method)},
          {"robots", c.robots},
          {"mcs", c.link.mcs},
          {"block_error", report.block_error ? nlohmann::ordered_json(*report.block_error)
                                             : nlohmann::ordered_json(nullptr)},
          {"prb_capacity", r.prb_capacity},
          {"prb_exact_ul", r.ul.prb_exact},
          {"prb_exact_dl", r.dl.prb_exact},
          {"prb_per_robot_ul", r.ul.prb_per_robot},
          {"prb_per_robot_dl", r.dl.prb_per_robot},
          {"tbs_ul", r.ul.tbs_bits},
          {"tbs_dl", r.dl.tbs_bits},
          {"robots_per_slot_ul", r.ul.robots_per_slot},
          {"robots_per_slot_dl", r.dl.robots_per_slot},
          {"ul_slots_per_period", r.ul.slots_needed},
          {"dl_slots_per_period", r.dl.slots_needed},
          {"ul_slots_available", r.ul.slots_available},
          {"dl_slots_available", r.dl.slots_available},
          {"max_robots", r.max_robots},
          {"feasible", r.feasible},
          {"suggestions", suggestions}};
}

core::Result<TbsReport> Tbs(const TbsRequest& o) {
  network::TbsParams p;
  if (o.mcs >= 0) {
    if (o.qm != 0 || o.rate_x1024 != 0) {
      return core::BadInput("give either --mcs or --qm with --rate, not both", "mcs");
    }
    auto table = network::ParseMcsTable(o.mcs_table);
    if (!table.ok()) return core::BadInput(table.error().message, "mcs_table");
    auto m = network::LookupMcs(*table, o.mcs);
    if (!m.ok()) return m.error();
    p.qm = m->qm;
    p.rate = m->rate();
  } else {
    if (o.qm == 0 || o.rate_x1024 == 0) {
      return core::BadInput("give --mcs, or --qm with --rate (R x 1024)", "mcs");
    }
    p.qm = o.qm;
    p.rate = o.rate_x1024 / 1024.0;
  }
  p.prbs = o.prbs;
  p.symbols = o.symbols;
  p.dmrs_re = o.dmrs_re;
  p.overhead_re = o.overhead_re;
  p.layers = o.layers;
  p.scaling = o.scaling;
  auto r = network::ComputeTbs(p);
  if (!r.ok()) {
    core::Error e = r.error();
    if (e.where == "rate") e.message += " (--rate is R x 1024)";
    return e;
  }
  return TbsReport{p, *r};
}

nlohmann::ordered_json ToJson(const TbsReport& report) {
  const network::TbsResult& r = report.result;
  const network::TbsParams& p = report.params;
  return {{"tbs", r.tbs},
          {"n_info", r.n_info},
          {"n_info_quantized", r.n_info_quantized},
          {"n_re", r.n_re},
          {"code_blocks", r.code_blocks},
          {"base_graph", r.base_graph},
          {"qm", p.qm},
          {"rate", p.rate},
          {"prbs", p.prbs},
          {"layers", p.layers}};
}

namespace {

struct DimensionOptions {
  DimensionRequest request;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  bool json = false;
};

int RunDimension(const DimensionOptions& o) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  auto report = Dimension(o.request);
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
  TbsRequest request;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  bool json = false;
};

int RunTbs(const TbsOptions& o) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  auto report = Tbs(o.request);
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
