#include "app/scenario_options.h"

#include <fmt/format.h>

#include "app/cli_util.h"

namespace qocsim::app {

void AddScenarioOptions(CLI::App& app, ScenarioOptions& o, bool with_pattern_and_sigma) {
  AddCellOptions(app, o.cell, with_pattern_and_sigma);
  if (with_pattern_and_sigma) {
    app.add_option("--sigma", o.sigma, "Backhaul delay standard deviation")->capture_default_str();
  }
  app.add_option("--mean", o.mean, "Backhaul delay mean")->capture_default_str();
  app.add_option("--law", o.law, "truncate | clip")->capture_default_str();
  app.add_option("--rule", o.rule,
                 "Reliability rule: alloc (slot-accurate) | e2e (the paper's table)")
      ->capture_default_str();
  app.add_option("--solver", o.solver, "auto | greedy | class | milp")->capture_default_str();
  app.add_option("--time-limit", o.time_limit, "Wall-clock limit per CBC solve")
      ->capture_default_str();
  app.add_flag("--no-split", o.no_split, "A robot's PRBs stay in one slot per direction");
  app.add_option("--table-runs", o.table_runs, "Monte-Carlo runs per QoC-table point")
      ->capture_default_str();
  app.add_option("--kappa", o.kappa, "Consensus gain [1/s]")->capture_default_str();
  app.add_option("--horizon", o.horizon, "Horizon T")->capture_default_str();
  app.add_option("--q-ul", o.q_ul, "Uplink success probability")->capture_default_str();
  app.add_option("--q-dl", o.q_dl, "Downlink success probability")->capture_default_str();
  app.add_option("--threads", o.threads, "Worker threads (0: one per core)")->capture_default_str();
  app.add_option("--seed", o.seed, "Base seed")->capture_default_str();
}

core::Result<sim::ScenarioConfig> ToScenarioConfig(const ScenarioOptions& o) {
  sim::ScenarioConfig c;
  auto cell = ToCellConfig(o.cell);
  if (!cell.ok()) return cell.error();
  c.cell = *cell;

  control::QocTableConfig& t = c.table;
  t.runs = o.table_runs;
  t.seed = o.seed;
  t.threads = o.threads;
  t.q_ul = o.q_ul;
  t.q_dl = o.q_dl;
  t.consensus.kappa = o.kappa;
  QOCSIM_TRY(ReadDurationFlag(o.horizon, "--horizon", t.consensus.horizon_ns));
  QOCSIM_TRY(ReadDurationFlag(o.sigma, "--sigma", t.backhaul.sigma_ns));
  QOCSIM_TRY(ReadDurationFlag(o.mean, "--mean", t.backhaul.mean_ns));
  auto bound = network::ParseBoundMode(o.law);
  if (!bound.ok()) return core::BadInput(bound.error().message, "--law");
  t.backhaul.bound = *bound;
  auto rule = scheduler::ParseReliabilityRule(o.rule);
  if (!rule.ok()) return core::BadInput(rule.error().message, "--rule");
  c.rule = *rule;
  c.allow_split = !o.no_split;
  // The cell and everything the table needs, checked before any work starts.
  if (auto dim = network::Dimension(c.cell); !dim.ok()) return AsFlag(dim.error());
  if (auto st = control::ValidateQocTableConfig(sim::TableConfigFor(c)); !st.ok()) {
    core::Error e = AsFlag(st.error());
    if (e.where == "--runs") e.where = "--table-runs";
    return e;
  }
  return c;
}

core::Result<scheduler::SolveOptions> ToSolveOptions(const ScenarioOptions& o) {
  scheduler::SolveOptions s;
  auto kind = scheduler::ParseSolverKind(o.solver);
  if (!kind.ok()) return core::BadInput(kind.error().message, "--solver");
  s.solver = *kind;
  core::TimeNs limit = 0;
  QOCSIM_TRY(ReadDurationFlag(o.time_limit, "--time-limit", limit));
  s.time_limit_s = core::ToSeconds(limit);
  return s;
}

}  // namespace qocsim::app
