// The QoC-table kernel: one Monte-Carlo run (N robots, 200 periods) per iteration, lossless and
// lossy. Counters report nanoseconds per robot-period, the unit of work of the table.
#include <benchmark/benchmark.h>

#include "control/consensus.h"
#include "control/qoc_table.h"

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

// The per-packet (timed) kernel on the same work as deterministic_3ms above: a constant loop of
// 3 ms (1 + 1 + 1 ms), which gives the same numbers (tests/control/timed_loop_test.cc); its
// ratio to deterministic_3ms is the cost of drawing and queueing every packet. `measured_5g` is
// the shipped 5G data (loop 13.9 ms, apply_if_newer).
void BM_TimedRun(benchmark::State& state, bool measured) {
  control::ConsensusConfig c;
  c.robots = static_cast<int>(state.range(0));
  c.kappa = 1.0 / (c.robots * 0.010);
  c.late_command = control::LateCommand::kApplyIfNewer;
  const auto model = *control::ConsensusModel::Make(c);
  core::RandomStream layout(1, {});
  const auto initial = control::UniformSquareLayout(c.robots, 20.0, layout);
  const std::vector<control::LoopParams> loops{control::LoopParams::SingleP(0, 1.0)};
  auto law = [](network::DelayLawConfig d) { return *network::MakeDelayLaw(d); };
  network::DelayLawConfig one_ms;
  one_ms.kind = network::DelayLawKind::kConstant;
  one_ms.mean_ns = 1'000'000;
  control::MeasuredLink link{law(one_ms), law(one_ms), law(one_ms), 1.0, 1.0};
  if (measured) {
    const std::string data = std::string(QOCSIM_SOURCE_DIR) + "/assets/data/deterministic6g/";
    network::DelayLawConfig d;
    d.kind = network::DelayLawKind::kEmpirical;
    d.unit = network::TimeUnit::kMs;
    d.histogram_csv = data + "PD-Wireless-5G-2a/raw/5G-midband-Uplink_PD-Wireless-5G-2a.csv";
    link.uplink = law(d);
    d.histogram_csv = data + "PD-Wireless-5G-2a/raw/5G-midband-Downlink_PD-Wireless-5G-2a.csv";
    link.downlink = law(d);
    d.unit = network::TimeUnit::kUs;
    d.histogram_csv =
        data + "ProcessingDelayDistribution2/raw/cloud_application_latency_histogram_fifo.csv";
    link.backhaul = law(d);
    link.q_ul = link.q_dl = 0.99;
  }
  std::uint64_t run = 0;
  for (auto _ : state) {
    core::RandomLanes rng(1, {run++});
    benchmark::DoNotOptimize(
        control::SimulateTimedRun(model, {&initial, nullptr, &loops}, link, rng));
  }
  const double robot_periods = static_cast<double>(state.iterations()) * c.robots * 200;
  state.counters["time_per_robot_period"] =
      benchmark::Counter(robot_periods, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_TimedRun, constant_3ms, false)->Arg(80)->Arg(1000);
BENCHMARK_CAPTURE(BM_TimedRun, measured_5g, true)->Arg(80)->Arg(1000);

// The paper-size table (deterministic, reliability and stochastic curves on the 0.5 ms grid,
// N = 80, T = 2 s, 63 points) on one core, by the exact method and by qocsim's own Monte-Carlo
// with 1000 runs: the same points in one run, so their ratio is the exact method's speed-up.
void BM_PaperTable(benchmark::State& state, control::TableMethod method) {
  control::QocTableConfig c;
  c.method = method;
  c.threads = 1;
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

}  // namespace

BENCHMARK_MAIN();
