#include "app/scenario_options.h"

#include <fmt/format.h>

#include "app/cli_util.h"

namespace qocsim::app {

void AddScenarioOptions(CLI::App& app, ScenarioOptions& o, bool with_pattern_and_sigma) {
  app.add_option("--robots", o.robots, "Fleet size")->capture_default_str();
  app.add_option("--bandwidth", o.bandwidth, "Channel bandwidth, e.g. 50MHz")
      ->capture_default_str();
  app.add_option("--mu", o.mu, "NR numerology")->capture_default_str();
  app.add_option("--mcs", o.mcs, "MCS index")->capture_default_str();
  app.add_option("--mcs-table", o.mcs_table, "1: 64QAM, 2: 256QAM")->capture_default_str();
  app.add_option("--payload", o.payload, "Packet per robot per period and direction")
      ->capture_default_str();
  app.add_option("--period", o.period, "Control period")->capture_default_str();
  app.add_option("--method", o.method, "PRB dimensioning: rate | tbs")->capture_default_str();
  if (with_pattern_and_sigma) {
    app.add_option("--pattern", o.pattern, "TDD pattern over U/D/S")->capture_default_str();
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
  network::DimensioningConfig& cell = c.cell;
  cell.robots = o.robots;
  auto bw = core::ParseFrequency(o.bandwidth);
  if (!bw.ok()) return core::BadInput(bw.error().message, "--bandwidth");
  cell.bandwidth_hz = *bw;
  auto period = ParseDurationFlag(o.period, "--period");
  if (!period.ok()) return period.error();
  cell.grid = {o.mu, *period, o.pattern};
  auto method = network::ParseDimensioningMethod(o.method);
  if (!method.ok()) return core::BadInput(method.error().message, "--method");
  cell.method = *method;
  auto table = network::ParseMcsTable(o.mcs_table);
  if (!table.ok()) return core::BadInput(table.error().message, "--mcs-table");
  cell.link.mcs_table = *table;
  cell.link.mcs = o.mcs;
  auto payload = core::ParseDataSize(o.payload);
  if (!payload.ok()) return core::BadInput(payload.error().message, "--payload");
  cell.link.payload_bits = *payload;

  control::QocTableConfig& t = c.table;
  t.runs = o.table_runs;
  t.seed = o.seed;
  t.threads = o.threads;
  t.q_ul = o.q_ul;
  t.q_dl = o.q_dl;
  t.consensus.kappa = o.kappa;
  auto horizon = ParseDurationFlag(o.horizon, "--horizon");
  if (!horizon.ok()) return horizon.error();
  t.consensus.horizon_ns = *horizon;
  auto sigma = ParseDurationFlag(o.sigma, "--sigma");
  if (!sigma.ok()) return sigma.error();
  t.backhaul.sigma_ns = *sigma;
  auto mean = ParseDurationFlag(o.mean, "--mean");
  if (!mean.ok()) return mean.error();
  t.backhaul.mean_ns = *mean;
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
  auto limit = ParseDurationFlag(o.time_limit, "--time-limit");
  if (!limit.ok()) return limit.error();
  s.time_limit_s = core::ToSeconds(*limit);
  return s;
}

}  // namespace qocsim::app
