// qocsim schedule: one slot plan for one scheme, as plan.json.
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/field_flags.h"
#include "core/atomic_file.h"
#include "scheduler/plan_io.h"
#include "sim/scenario.h"

namespace qocsim::app {
namespace {

struct ScheduleOptions {
  sim::ScenarioConfig config;  // the flags write straight into it
  scheduler::SolveOptions solve;
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  int scheme = 1;
  std::string out = "out/plan.json";
};

int RunSchedule(const ScheduleOptions& o, const std::string& command_line) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  sim::ScenarioConfig config = o.config;
  auto scheme = scheduler::ParseScheme(o.scheme);
  if (!scheme.ok()) return ReportError(core::BadInput(scheme.error().message, "--scheme"));
  config.scheme = *scheme;
  if (auto st = sim::ValidateScenario(config); !st.ok()) return ReportError(AsFlag(st.error()));
  const std::filesystem::path out(o.out);
  if (auto st = core::CheckOutputFile(out, "--out"); !st.ok()) return ReportError(st.error());
  auto scenario = sim::BuildScenario(config);
  if (!scenario.ok()) return ReportError(scenario.error());
  auto plan = scheduler::Solve(scenario->problem, o.solve);
  if (!plan.ok()) return ReportError(plan.error());
  const std::string parameters = nlohmann::ordered_json{
      {"command", command_line},
      {"robots", config.cell.robots},
      {"ul_prbs", scenario->dimensioning.ul.prb_per_robot},
      {"dl_prbs", scenario->dimensioning.dl.prb_per_robot},
      {"sigma", core::FormatDuration(config.table.backhaul.sigma_ns)},
      {"table_runs", config.table.runs},
      {"seed", config.table.seed},
      {"auc_max",
       scenario->table.auc_max}}.dump();
  if (auto st = core::WriteFileAtomically(
          out, scheduler::PlanToJson(scenario->problem, *plan, parameters));
      !st.ok()) {
    return ReportError(st.error());
  }
  std::printf(
      "scheme %d (%s), %s rule, pattern %s: %s by %s in %.2f ms, objective %.6g; wrote %s\n",
      o.scheme, scheduler::ToString(*scheme), scheduler::ToString(config.rule),
      config.cell.grid.pattern.c_str(), ToString(plan->status), plan->solver.c_str(),
      plan->solve_ms, plan->objective, o.out.c_str());
  if (!plan->reason.empty()) std::printf("reason: %s\n", plan->reason.c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterScheduleCommand(CLI::App& app, const std::string& command_line) {
  auto o = std::make_shared<ScheduleOptions>();
  app.add_option("--scheme", o->scheme,
                 "1 max QoC | 2 min delay | 3 max delay | 4 min delay with Q > 0")
      ->capture_default_str();
  FlagBinder binder(app, o->flag_error);
  sim::Fields(binder, o->config);
  scheduler::Fields(binder, o->solve);
  app.add_option("--out", o->out, "Plan file")->capture_default_str();
  return [o, command_line] { return RunSchedule(*o, command_line); };
}

}  // namespace qocsim::app
