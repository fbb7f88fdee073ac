#include "api/requests.h"

#include <fmt/format.h>

#include <optional>

#include "core/resources.h"
#include "network/link_loss.h"
#include "scheduler/plan_io.h"
#include "sim/experiment.h"
#include "studies/ablation.h"

namespace qocsim::api {

// With a scene the table is the scene's (its curves, the measured link, tau, gain, runs from
// scheduler.table_runs); set changes it, and table fields would silently fight the scene.
core::Result<control::QocTableModel> CompileTable(const TableRequest& request) {
  control::QocTableConfig config = request.config;
  if (request.scene.empty() && !request.set.empty()) {
    return core::BadInput(fmt::format("needs {}: it changes a scene's keys", request.scene_name),
                          core::AtFlag(request.set_name));
  }
  if (!request.scene.empty()) {
    if (!request.fields_given.empty()) {
      return core::BadInput(fmt::format("is not used with {0}: set it in the scene or with {1} "
                                        "(e.g. {1} scheduler.table_runs=1000)",
                                        request.scene_name, request.set_name),
                            core::AtFlag(request.fields_given.front()));
    }
    auto scene = sim::LoadScene(request.scene, request.set);
    if (!scene.ok() && scene.error().where == request.scene) {  // the file, not a line in it
      return core::BadInput(fmt::format("{}: {}", request.scene, scene.error().message),
                            core::AtFlag(request.scene_name));
    }
    if (!scene.ok()) return scene.error();
    return sim::SceneTableModel(*scene);
  }
  config.backhaul = network::BackhaulWithinPeriod(config.backhaul, config.consensus.period_ns);
  return control::CompileQocTable(config);
}

core::Result<DimensionReport> Dimension(const DimensionRequest& request) {
  DimensionReport report{request.cell, {}, std::nullopt};
  network::DimensioningConfig& c = report.config;
  if (request.sinr_db) {  // the SINR picks the MCS
    auto mcs = network::HighestMcsFor(c.link.mcs_table, *request.sinr_db, request.target_bler);
    if (!mcs.ok()) {
      return core::BadInput(
          mcs.error().message,
          core::AtKey(mcs.error().where == "target_bler" ? "target_bler" : "sinr"));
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
      return core::BadInput("give either --mcs or --qm with --rate, not both", core::AtKey("mcs"));
    }
    auto table = network::ParseMcsTable(o.mcs_table);
    if (!table.ok()) return core::BadInput(table.error().message, core::AtKey("mcs_table"));
    auto m = network::LookupMcs(*table, o.mcs);
    if (!m.ok()) return m.error();
    p.qm = m->qm;
    p.rate = m->rate();
  } else {
    if (o.qm == 0 || o.rate_x1024 == 0) {
      return core::BadInput("give --mcs, or --qm with --rate (R x 1024)", core::AtKey("mcs"));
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

core::Result<ScheduleReport> Schedule(const ScheduleRequest& request) {
  sim::ScenarioConfig config = request.config;
  auto scheme = scheduler::ParseScheme(request.scheme);
  if (!scheme.ok()) return core::BadInput(scheme.error().message, core::AtKey("scheme"));
  config.scheme = *scheme;
  if (auto st = sim::ValidateScenario(config); !st.ok()) return st.error();
  auto scenario = sim::BuildScenario(config);
  if (!scenario.ok()) return scenario.error();
  auto plan = scheduler::Solve(scenario->problem, request.solve);
  if (!plan.ok()) return plan.error();
  return ScheduleReport{config, std::move(*scenario), std::move(*plan)};
}

std::string PlanJson(const ScheduleReport& report, const std::string& command) {
  const sim::ScenarioConfig& config = report.config;
  const std::string parameters =
      nlohmann::ordered_json{{"command", command},
                             {"robots", config.cell.robots},
                             {"ul_prbs", report.scenario.dimensioning.ul.prb_per_robot},
                             {"dl_prbs", report.scenario.dimensioning.dl.prb_per_robot},
                             {"sigma", core::FormatDuration(config.table.backhaul.sigma_ns)},
                             {"table_runs", config.table.runs},
                             {"seed", config.table.seed},
                             {"auc_max", report.scenario.table.auc_max}}
          .dump();
  return scheduler::PlanToJson(report.scenario.problem, report.plan, parameters);
}

core::Status CheckAblation(const sim::Experiment& experiment, int seeds, bool force,
                           const std::string& seeds_name) {
  if (seeds < 2)
    return core::BadInput(fmt::format("must be >= 2, got {}", seeds), core::AtFlag(seeds_name));
  return core::CheckResources(studies::EstimateAblation(experiment.scene, seeds), force,
                              core::AtFlag(seeds_name));
}

}  // namespace qocsim::api
