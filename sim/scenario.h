#pragma once
// One scheduling scenario (the paper's §IV set-up): the cell is dimensioned (PRBs per robot and
// per slot), the QoC table of the reliability rule is computed on the pattern's slot grid, and
// the slot problem is assembled from both.
#include "control/qoc_table.h"
#include "network/dimensioning.h"
#include "scheduler/slot_problem.h"

namespace qocsim::sim {

struct ScenarioConfig {
  network::DimensioningConfig cell;  // robots, bandwidth, mu, period, pattern, MCS, payload
  control::QocTableConfig table;     // consensus, runs, seed, backhaul, q_ul, q_dl
  scheduler::ReliabilityRule rule = scheduler::ReliabilityRule::kAlloc;
  scheduler::Scheme scheme = scheduler::Scheme::kMaxQoc;
  bool allow_split = true;
};

struct Scenario {
  network::DimensioningResult dimensioning;
  control::QocTable table;
  scheduler::SlotProblem problem;
};

// Dimensions the cell, computes the table (grid curve for alloc, stochastic curve for e2e) and
// builds the problem. `table_override`, when given, is used instead of computing one.
core::Result<Scenario> BuildScenario(const ScenarioConfig& config,
                                     const control::QocTable* table_override = nullptr);

// The QoC-table config a scenario computes: its curves for the rule, its pattern and period.
control::QocTableConfig TableConfigFor(const ScenarioConfig& config);

}  // namespace qocsim::sim
