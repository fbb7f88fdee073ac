// The safety layer's cost in the closed loop (docs/performance.md): formation_80_wheeled (80
// hinged-wheel AGVs, 5 s, collisions off so that the bodies' motion does not change Bullet's
// work) run with the safety layer off (the baseline), with scanner fields and with the barrier
// filter, in one process, alternating, best of 3 each. The least-gap measurement runs in every
// physical run, the baseline included. Prints CSV: mode,wall_s,ratio_to_off,safety_interventions
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "bench/bench_csv.h"
#include "sim/experiment.h"
#include "sim/run_io.h"
#include "sim/scene.h"

namespace {
using namespace qocsim;

double Time(const sim::Experiment& e, long* interventions) {
  const auto start = std::chrono::steady_clock::now();
  auto r = sim::RunExperiment(e, e.scene.robots.model, e.scene.seed(), 0, false);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!r.ok()) {
    std::fprintf(stderr, "safety_bench: %s\n", r.error().What().c_str());
    std::exit(1);
  }
  *interventions = sim::Summarise(*r).safety_interventions;
  return wall;
}

}  // namespace

int main() {
  auto scene =
      sim::LoadScene(std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/formation_80_wheeled.yaml",
                     {"simulation.horizon=5s", "robots.collisions=false"});
  if (!scene.ok()) return std::fprintf(stderr, "%s\n", scene.error().What().c_str()), 1;
  auto compiled = sim::CompileExperiment(*scene);
  if (!compiled.ok()) return std::fprintf(stderr, "%s\n", compiled.error().What().c_str()), 1;
  const char* names[] = {"off", "fields", "barrier"};
  const agv::SafetyMode modes[] = {agv::SafetyMode::kOff, agv::SafetyMode::kFields,
                                   agv::SafetyMode::kBarrier};
  double best[3] = {1e300, 1e300, 1e300};
  long interventions[3] = {0, 0, 0};
  for (int round = 0; round < 3; ++round) {
    for (int m = 0; m < 3; ++m) {
      sim::Experiment e = *compiled;
      e.loop.safety.mode = modes[m];
      best[m] = std::min(best[m], Time(e, &interventions[m]));
    }
  }
  struct Row {
    const char* mode;
    double wall_s, off_s;
    long interventions;
  };
  using bench::Rounded, core::CellKind;
  const core::Columns<Row> columns = {
      {"mode", "", CellKind::kText, "",
       [](const Row& r) { return core::Cell(std::string(r.mode)); }},
      {"wall_s", "s", CellKind::kNumber, "", [](const Row& r) { return Rounded(r.wall_s, 3); }},
      {"ratio_to_off", "", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.wall_s / r.off_s, 4); }},
      {"safety_interventions", "", CellKind::kInteger, "",
       [](const Row& r) { return core::Integer(r.interventions); }},
  };
  bench::PrintHeader(columns);
  for (int m = 0; m < 3; ++m) {
    bench::PrintRow(columns, Row{names[m], best[m], best[0], interventions[m]});
  }
  return 0;
}
