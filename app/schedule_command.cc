// qocsim schedule: one slot plan for one scheme, as plan.json.
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "api/requests.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/field_flags.h"
#include "core/atomic_file.h"
#include "scheduler/plan_io.h"
#include "sim/scenario.h"

namespace qocsim::app {

namespace {

struct ScheduleOptions {
  api::ScheduleRequest request;  // the flags write straight into it
  std::shared_ptr<core::Status> flag_error = std::make_shared<core::Status>(core::Ok{});
  std::string out = "out/plan.json";
};

int RunSchedule(const ScheduleOptions& o, const std::string& command_line) {
  if (!o.flag_error->ok()) return ReportError(o.flag_error->error());
  // The scheme and the fields are checked before the output file.
  if (auto scheme = scheduler::ParseScheme(o.request.scheme); !scheme.ok()) {
    return ReportError(core::BadInput(scheme.error().message, core::AtFlag("--scheme")));
  }
  if (auto st = sim::ValidateScenario(o.request.config); !st.ok())
    return ReportError(AsFlag(st.error()));
  const std::filesystem::path out(o.out);
  if (auto st = core::CheckOutputFile(out, "--out"); !st.ok()) return ReportError(st.error());
  auto report = api::Schedule(o.request);
  if (!report.ok()) return ReportError(AsFlag(report.error()));
  const sim::ScenarioConfig& config = report->config;
  const scheduler::SlotPlan* plan = &report->plan;
  const auto scheme = config.scheme;
  if (auto st = core::WriteFileAtomically(out, api::PlanJson(*report, command_line)); !st.ok()) {
    return ReportError(st.error());
  }
  std::printf(
      "scheme %d (%s), %s rule, pattern %s: %s by %s in %.2f ms, objective %.6g; wrote %s\n",
      o.request.scheme, scheduler::ToString(scheme), scheduler::ToString(config.rule),
      config.cell.grid.pattern.c_str(), ToString(plan->status), plan->solver.c_str(),
      plan->solve_ms, plan->objective, o.out.c_str());
  if (!plan->reason.empty()) std::printf("reason: %s\n", plan->reason.c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterScheduleCommand(CLI::App& app, const std::string& command_line) {
  auto o = std::make_shared<ScheduleOptions>();
  app.add_option("--scheme", o->request.scheme,
                 "1 max QoC | 2 min delay | 3 max delay | 4 min delay with Q > 0")
      ->capture_default_str();
  FlagBinder binder(app, o->flag_error);
  sim::Fields(binder, o->request.config);
  scheduler::Fields(binder, o->request.solve);
  app.add_option("--out", o->out, "Plan file")->capture_default_str();
  return [o, command_line] { return RunSchedule(*o, command_line); };
}

}  // namespace qocsim::app
