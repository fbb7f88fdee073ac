#pragma once
// The paper's whole evaluation (§IV, MODEL.md §10): for both reliability rules, the delay
// distributions d1 (sigma 0.25 ms) and d2 (sigma 1 ms), the TDD patterns UDUUD, UUDUD, UUUDD and
// schemes 1-4: plan, then run the closed loop with every robot's planned delay and reliability.
#include <functional>
#include <string>
#include <vector>

#include "scheduler/solvers.h"
#include "sim/plan_evaluation.h"
#include "sim/scenario.h"

namespace qocsim::sim {

struct PaperConfig {
  ScenarioConfig base;  // the paper's cell and table defaults
  std::vector<std::string> patterns{"UDUUD", "UUDUD", "UUUDD"};
  std::vector<core::TimeNs> sigmas{250 * core::kNsPerUs, 1 * core::kNsPerMs};  // d1, d2
  std::vector<scheduler::ReliabilityRule> rules{scheduler::ReliabilityRule::kAlloc,
                                                scheduler::ReliabilityRule::kE2e};
  int sim_runs = 200;  // closed-loop runs per case
  scheduler::SolveOptions solve;
};

struct PaperCase {
  scheduler::ReliabilityRule rule;
  std::string distribution;  // d1, d2
  core::TimeNs sigma_ns;
  std::string pattern;
  int scheme;
  std::string solver;
  scheduler::PlanStatus status = scheduler::PlanStatus::kNoSolution;
  double solve_ms = 0.0;
  PlanEvaluation eval;
  std::vector<double> robot_delay_ms;  // planned d_e2e per robot
};

struct PaperResults {
  std::vector<PaperCase> cases;
  PaperConfig config;
};

core::Result<PaperResults> RunPaper(
    const PaperConfig& config, const std::function<void(std::size_t, std::size_t)>& progress = {});

std::string PaperCasesJson(const PaperResults& results);
std::string PaperCasesCsv(const PaperResults& results);
// report.md: every claim of MODEL.md §10 under each rule, whether it holds, with the numbers.
std::string PaperReport(const PaperResults& results);

}  // namespace qocsim::sim
