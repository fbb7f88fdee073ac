// qocsim table: the Monte-Carlo QoC table of MODEL.md §7, as CSV, JSON and a figure.
#include <fmt/format.h>

#include <filesystem>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/table_figure.h"
#include "control/qoc_table.h"
#include "control/qoc_table_io.h"
#include "core/atomic_file.h"
#include "render/plot.h"

namespace qocsim::app {
namespace {

struct TableOptions {
  std::vector<std::string> curves{"deterministic", "reliability", "stochastic"};
  std::string sigma = "1ms", mean = "0.5ms", law = "truncate", backhaul_law = "gaussian";
  std::string shift = "0ms", scale = "0.25ms", histogram;
  double shape = 2.0;
  std::string horizon = "2s", period = "10ms";
  std::string pattern = "UUUDD";
  std::string topology = "complete", on_loss = "hold";
  double radius = 5.0;
  int timeout_periods = 3;
  int runs = 1000, robots = 80, mu = 1, reliability_points = 21;
  double kappa = 1.25, q_ul = 0.99, q_dl = 0.99, square = 20.0, unstable_auc = 1.0;
  unsigned threads = 0;
  std::uint64_t seed = 1;
  std::string out = "out/table";
};

core::Result<control::QocTableConfig> ToConfig(const TableOptions& o) {
  control::QocTableConfig c;
  c.curves.clear();
  for (const std::string& name : o.curves) {
    auto curve = control::ParseCurve(name);
    if (!curve.ok()) return core::BadInput(curve.error().message, "--curve");
    c.curves.push_back(*curve);
  }
  control::ConsensusConfig& k = c.consensus;
  k.robots = o.robots;
  k.kappa = o.kappa;
  k.unstable_auc = o.unstable_auc;
  QOCSIM_TRY(ReadDurationFlag(o.horizon, "--horizon", k.horizon_ns));
  QOCSIM_TRY(ReadDurationFlag(o.period, "--period", k.period_ns));
  auto topology = control::ParseTopology(o.topology);
  if (!topology.ok()) return core::BadInput(topology.error().message, "--topology");
  k.topology = {*topology, o.radius};
  if (o.on_loss == "hold")
    k.on_loss.mode = control::OnLossConfig::Mode::kHold;
  else if (o.on_loss == "zero")
    k.on_loss.mode = control::OnLossConfig::Mode::kZero;
  else if (o.on_loss == "timeout")
    k.on_loss.mode = control::OnLossConfig::Mode::kTimeout;
  else
    return core::BadInput(fmt::format("'{}' is not hold, zero or timeout", o.on_loss), "--on-loss");
  k.on_loss.timeout_periods = o.timeout_periods;

  network::DelayLawConfig& b = c.backhaul;
  auto kind = network::ParseDelayLawKind(o.backhaul_law);
  if (!kind.ok()) return core::BadInput(kind.error().message, "--backhaul-law");
  b.kind = *kind;
  auto bound = network::ParseBoundMode(o.law);
  if (!bound.ok()) return core::BadInput(bound.error().message, "--law");
  b.bound = *bound;
  QOCSIM_TRY(ReadDurationFlag(o.sigma, "--sigma", b.sigma_ns));
  QOCSIM_TRY(ReadDurationFlag(o.mean, "--mean", b.mean_ns));
  QOCSIM_TRY(ReadDurationFlag(o.shift, "--shift", b.shift_ns));
  QOCSIM_TRY(ReadDurationFlag(o.scale, "--scale", b.scale_ns));
  b.shape = o.shape;
  b.histogram_csv = o.histogram;
  b.lo_ns = 0;
  b.hi_ns = k.period_ns;  // D_back confined to [0, tau]

  c.runs = o.runs;
  c.seed = o.seed;
  c.threads = o.threads;
  c.square_side = o.square;
  c.reliability_points = o.reliability_points;
  c.q_ul = o.q_ul;
  c.q_dl = o.q_dl;
  c.slot_grid.mu = o.mu;
  c.slot_grid.pattern = o.pattern;
  c.slot_grid.period_ns = k.period_ns;
  return c;
}

int RunTable(const TableOptions& o, const std::string& command_line) {
  auto config = ToConfig(o);
  if (!config.ok()) return ReportError(config.error());
  // Everything is validated before any output exists.
  if (auto st = control::ValidateQocTableConfig(*config); !st.ok()) return ReportError(st.error());
  const std::filesystem::path out_dir(o.out);
  if (auto st = core::EnsureDirectory(out_dir); !st.ok()) return ReportError(st.error());

  Progress progress("qocsim table", "runs");
  auto table = control::ComputeQocTable(
      *config, [&](std::size_t done, std::size_t total) { progress.Update(done, total); });
  if (!table.ok()) return ReportError(table.error());

  core::OutputSet outputs(out_dir);
  for (auto st : {outputs.Stage("table.csv", control::TableToCsv(*table)),
                  outputs.Stage("table.json", control::TableToJson(*table, *config, command_line)),
                  outputs.Stage("table.svg", render::RenderSvg(TableFigure(*table, *config)))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs.Commit(); !st.ok()) return ReportError(st.error());
  std::printf("wrote %s/table.csv, table.json, table.svg (%zu points, AUC_max %.6g s)\n",
              o.out.c_str(), table->rows.size(), table->auc_max);
  return 0;
}

}  // namespace

CommandRunner RegisterTableCommand(CLI::App& app, const std::string& command_line) {
  auto o = std::make_shared<TableOptions>();
  app.add_option("--curve", o->curves,
                 "Curves to compute: deterministic, reliability, stochastic, grid (repeatable)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--sigma", o->sigma, "Backhaul delay standard deviation (gaussian), e.g. 1ms")
      ->capture_default_str();
  app.add_option("--mean", o->mean,
                 "Backhaul delay mean (gaussian, exponential) or value (constant)")
      ->capture_default_str();
  app.add_option("--law", o->law, "How the gaussian is kept in [0, tau]: truncate | clip")
      ->capture_default_str();
  app.add_option(
         "--backhaul-law", o->backhaul_law,
         "Backhaul delay law: gaussian | constant | exponential | shifted_gamma | empirical")
      ->capture_default_str();
  app.add_option("--shift", o->shift, "Shift of the exponential / shifted_gamma law")
      ->capture_default_str();
  app.add_option("--scale", o->scale, "Scale of the shifted_gamma law")->capture_default_str();
  app.add_option("--shape", o->shape, "Shape of the shifted_gamma law")->capture_default_str();
  app.add_option("--histogram", o->histogram, "Empirical law: CSV lower_ms,upper_ms,weight");
  app.add_option("--runs", o->runs, "Monte-Carlo runs per table point")->capture_default_str();
  app.add_option("--robots", o->robots, "Number of robots N")->capture_default_str();
  app.add_option("--kappa", o->kappa, "Consensus gain kappa [1/s]")->capture_default_str();
  app.add_option("--horizon", o->horizon, "Horizon T, e.g. 2s")->capture_default_str();
  app.add_option("--period", o->period, "Control period tau, e.g. 10ms")->capture_default_str();
  app.add_option("--mu", o->mu, "NR numerology (slot = 1ms / 2^mu): the delay step")
      ->capture_default_str();
  app.add_option("--pattern", o->pattern, "TDD pattern over U/D, for --curve grid")
      ->capture_default_str();
  app.add_option("--q-ul", o->q_ul, "Uplink success probability")->capture_default_str();
  app.add_option("--q-dl", o->q_dl, "Downlink success probability")->capture_default_str();
  app.add_option("--reliability-points", o->reliability_points, "Points of the reliability curve")
      ->capture_default_str();
  app.add_option("--topology", o->topology, "complete | ring | grid | random_geometric")
      ->capture_default_str();
  app.add_option("--radius", o->radius, "random_geometric link radius [m]")->capture_default_str();
  app.add_option("--on-loss", o->on_loss, "On a missed command: hold | zero | timeout")
      ->capture_default_str();
  app.add_option("--timeout-periods", o->timeout_periods, "timeout: periods to hold")
      ->capture_default_str();
  app.add_option("--square", o->square, "Side of the initial square [m]")->capture_default_str();
  app.add_option("--unstable-auc", o->unstable_auc, "AUC [s] above which a robot is unstable")
      ->capture_default_str();
  app.add_option("--threads", o->threads, "Worker threads (0: one per core); results do not change")
      ->capture_default_str();
  app.add_option("--seed", o->seed, "Base seed")->capture_default_str();
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  return [o, command_line] { return RunTable(*o, command_line); };
}

}  // namespace qocsim::app
