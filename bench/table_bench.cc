// The QoC-table kernel: one Monte-Carlo run (N robots, 200 periods) per iteration, lossless and
// lossy. Counters report nanoseconds per robot-period, the unit of work of the table.
#include <benchmark/benchmark.h>

#include "control/consensus.h"
#include "control/late_moments.h"
#include "control/moments.h"
#include "control/qoc_table.h"
#include "network/delay_sum.h"

namespace {
using namespace qocsim;

void BM_Run(benchmark::State& state, control::LoopParams loop) {
  control::ConsensusConfig c;
  c.robots = static_cast<int>(state.range(0));
  c.kappa = 1.0 / (c.robots * 0.010);
  const auto model = *control::ConsensusModel::Make(c);
  core::RandomStream layout(1, {});
  const auto initial = control::UniformSquareLayout(c.robots, 20.0, layout);
  const std::vector<control::LoopParams> loops{loop};
  std::uint64_t run = 0;
  for (auto _ : state) {
    core::RandomLanes rng(1, {run++});
    benchmark::DoNotOptimize(control::SimulateRun(model, {&initial, nullptr, &loops}, rng));
  }
  const double robot_periods = static_cast<double>(state.iterations()) * c.robots * 200;
  state.counters["time_per_robot_period"] =
      benchmark::Counter(robot_periods, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(BM_Run, deterministic_3ms, control::LoopParams::SingleP(3'000'000, 1.0))
    ->Arg(80)
    ->Arg(1000);
BENCHMARK_CAPTURE(BM_Run, stochastic_3ms,
                  control::LoopParams::Decomposed(3'000'000, 0.99, 0.9713, 0.99))
    ->Arg(80)
    ->Arg(1000);

// The shipped 5G data: one-way uplink and downlink of PD-Wireless-5G-2a, D_back of the cloud
// application (loop 13.9 ms on average), q_ul = q_dl = 0.99.
control::MeasuredLink ShippedLink() {
  auto law = [](network::DelayLawConfig d) { return *network::MakeDelayLaw(d); };
  const std::string data = std::string(QOCSIM_SOURCE_DIR) + "/assets/data/deterministic6g/";
  network::DelayLawConfig d;
  d.kind = network::DelayLawKind::kEmpirical;
  d.unit = network::TimeUnit::kMs;
  control::MeasuredLink link;
  d.histogram_csv = data + "PD-Wireless-5G-2a/raw/5G-midband-Uplink_PD-Wireless-5G-2a.csv";
  link.uplink = law(d);
  d.histogram_csv = data + "PD-Wireless-5G-2a/raw/5G-midband-Downlink_PD-Wireless-5G-2a.csv";
  link.downlink = law(d);
  d.unit = network::TimeUnit::kUs;
  d.histogram_csv =
      data + "ProcessingDelayDistribution2/raw/cloud_application_latency_histogram_fifo.csv";
  link.backhaul = law(d);
  link.q_ul = link.q_dl = 0.99;
  return link;
}

control::ConsensusModel PaperFleet(int robots, control::LateCommand late,
                                   core::TimeNs deadline_ns = 0) {
  control::ConsensusConfig c;
  c.robots = robots;
  c.kappa = 1.0 / (c.robots * 0.010);
  c.late_command = late;
  c.command_deadline_ns = deadline_ns;
  return *control::ConsensusModel::Make(c);
}

// The per-packet (timed) kernel on the same work as deterministic_3ms above: a constant loop of
// 3 ms (1 + 1 + 1 ms), which gives the same numbers (tests/control/timed_loop_test.cc); its
// ratio to deterministic_3ms is the cost of drawing and queueing every packet. `measured_5g` is
// the shipped 5G data under apply_if_newer, `measured_5g_drop` under drop (the shipped scene).
void BM_TimedRun(benchmark::State& state, bool measured, control::LateCommand late,
                 core::TimeNs deadline_ns = 0) {
  const auto model = PaperFleet(static_cast<int>(state.range(0)), late, deadline_ns);
  const int n = model.config().robots;
  core::RandomStream layout(1, {});
  const auto initial = control::UniformSquareLayout(n, 20.0, layout);
  const std::vector<control::LoopParams> loops{control::LoopParams::SingleP(0, 1.0)};
  network::DelayLawConfig one_ms;
  one_ms.kind = network::DelayLawKind::kConstant;
  one_ms.mean_ns = 1'000'000;
  const auto ms = *network::MakeDelayLaw(one_ms);
  const control::MeasuredLink link =
      measured ? ShippedLink() : control::MeasuredLink{ms, ms, ms, 1.0, 1.0};
  std::uint64_t run = 0;
  for (auto _ : state) {
    core::RandomLanes rng(1, {run++});
    benchmark::DoNotOptimize(
        control::SimulateTimedRun(model, {&initial, nullptr, &loops}, link, rng));
  }
  const double robot_periods = static_cast<double>(state.iterations()) * n * 200;
  state.counters["time_per_robot_period"] =
      benchmark::Counter(robot_periods, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_TimedRun, constant_3ms, false, control::LateCommand::kApplyIfNewer)
    ->Arg(80)
    ->Arg(1000);
BENCHMARK_CAPTURE(BM_TimedRun, measured_5g, true, control::LateCommand::kApplyIfNewer)
    ->Arg(80)
    ->Arg(1000);
BENCHMARK_CAPTURE(BM_TimedRun, measured_5g_drop, true, control::LateCommand::kDrop)->Arg(80);
BENCHMARK_CAPTURE(BM_TimedRun, measured_5g_deadline_20ms, true, control::LateCommand::kApplyIfNewer,
                  20 * core::kNsPerMs)
    ->Arg(80);

// The shipped scene's measured point exactly (drop, N = 80, T = 2 s): the loop law from the
// three files' partial moments, then the recursion. Against measured_5g_drop/80 above, one
// Monte-Carlo run of the same point: the exact point replaces (its time / one run's) runs.
void BM_MeasuredPointExact(benchmark::State& state) {
  const auto model = PaperFleet(80, control::LateCommand::kDrop);
  const control::MeasuredLink link = ShippedLink();
  for (auto _ : state) {
    const auto law = control::MeasuredLoopLaw(model.config(), link);
    benchmark::DoNotOptimize(control::ExactFleetAuc(model, *law, 20.0));
  }
}
BENCHMARK(BM_MeasuredPointExact)->Unit(benchmark::kMillisecond);

// The same point under apply_if_newer with a 20 ms deadline (97% of the commands applied in the
// next period), by the late form (control/late_moments.h). Against measured_5g_deadline_20ms/80
// above, one Monte-Carlo run of the same point.
void BM_MeasuredLatePointExact(benchmark::State& state) {
  const auto model = PaperFleet(80, control::LateCommand::kApplyIfNewer, 20 * core::kNsPerMs);
  const control::MeasuredLink link = ShippedLink();
  for (auto _ : state) {
    const auto law = control::MeasuredLateLoopLaw(model.config(), link);
    benchmark::DoNotOptimize(control::ExactModalFleetAuc(model, *law, 20.0));
  }
}
BENCHMARK(BM_MeasuredLatePointExact)->Unit(benchmark::kMillisecond);

// Its first part alone: the loop law (partial moments of the sum of the three files' laws).
void BM_MeasuredLoopLaw(benchmark::State& state) {
  const auto model = PaperFleet(80, control::LateCommand::kDrop);
  const control::MeasuredLink link = ShippedLink();
  for (auto _ : state) {
    const auto law = control::MeasuredLoopLaw(model.config(), link);
    benchmark::DoNotOptimize(law->instants(0.010));
  }
}
BENCHMARK(BM_MeasuredLoopLaw)->Unit(benchmark::kMillisecond);

// One partial moment of the shipped loop delay (network/delay_sum.h), at the late form's range
// of instants (10 to 20 ms, 101 of them a round); the knots are built once, outside the loop.
void BM_MeasuredLoopBelow(benchmark::State& state) {
  const control::MeasuredLink link = ShippedLink();
  const network::DelaySum sum(*control::LoopPieces(link));
  for (auto _ : state) {
    for (int k = 0; k <= 100; ++k) benchmark::DoNotOptimize(sum.Below(0.010 + 1e-4 * k));
  }
  state.counters["per_query"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 101,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MeasuredLoopBelow)->Unit(benchmark::kMicrosecond);

// The paper-size table (deterministic, reliability and stochastic curves on the 0.5 ms grid,
// N = 80, T = 2 s, 63 points) on one core, by the exact method and by qocsim's own Monte-Carlo
// with 1000 runs: the same points in one run, so their ratio is the exact method's speed-up.
// Under hold, and under on_loss timeout with `held` periods (the reduced form's command slots).
void BM_PaperTable(benchmark::State& state, control::TableMethod method, int held = -1) {
  control::QocTableConfig c;
  c.method = method;
  c.threads = 1;
  if (held >= 0) {
    c.consensus.on_loss.mode = control::OnLossConfig::Mode::kTimeout;
    c.consensus.on_loss.timeout_periods = held;
  }
  const auto model = *control::CompileQocTable(c);
  for (auto _ : state) benchmark::DoNotOptimize(control::ComputeQocTable(model));
  state.counters["points"] = static_cast<double>(model.points.size());
}

// The scheduler's grid G(d_e2e, d_alloc) of one pattern, exactly, on one core.
void BM_GridTable(benchmark::State& state) {
  control::QocTableConfig c;
  c.method = control::TableMethod::kExact;
  c.curves = {control::Curve::kGrid};
  c.slot_grid.pattern = "UDUUD";
  c.threads = 1;
  const auto model = *control::CompileQocTable(c);
  for (auto _ : state) benchmark::DoNotOptimize(control::ComputeQocTable(model));
  state.counters["points"] = static_cast<double>(model.points.size());
}
BENCHMARK(BM_GridTable)->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_PaperTable, exact, control::TableMethod::kExact)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperTable, montecarlo_1000_runs, control::TableMethod::kMonteCarlo)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PaperTable, exact_timeout_3, control::TableMethod::kExact, 3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperTable, exact_timeout_8, control::TableMethod::kExact, 8)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperTable, montecarlo_1000_runs_timeout_3, control::TableMethod::kMonteCarlo,
                  3)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
