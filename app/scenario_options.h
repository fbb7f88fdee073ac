#pragma once
// Options shared by `qocsim schedule` and `qocsim paper`: the cell, the QoC table behind the
// plan, and the closed loop.
#include <CLI/CLI.hpp>
#include <string>

#include "app/cell_options.h"
#include "core/result.h"
#include "scheduler/solvers.h"
#include "sim/scenario.h"

namespace qocsim::app {

struct ScenarioOptions {
  CellFlags cell;
  std::string sigma = "1ms", mean = "0.5ms", law = "truncate";
  std::string rule = "alloc", solver = "auto", time_limit = "10s";
  bool no_split = false;
  int table_runs = 1000;
  double kappa = 1.25, q_ul = 0.99, q_dl = 0.99;
  std::string horizon = "2s";
  unsigned threads = 0;
  std::uint64_t seed = 1;
};

// `with_pattern_and_sigma`: paper sweeps those itself.
void AddScenarioOptions(CLI::App& app, ScenarioOptions& o, bool with_pattern_and_sigma);

core::Result<sim::ScenarioConfig> ToScenarioConfig(const ScenarioOptions& o);
core::Result<scheduler::SolveOptions> ToSolveOptions(const ScenarioOptions& o);

}  // namespace qocsim::app
