#pragma once
// The paper's whole evaluation (§IV, docs/model.md §10): for both reliability rules, the delay
// distributions d1 (sigma 0.25 ms) and d2 (sigma 1 ms), the TDD patterns UDUUD, UUDUD, UUUDD and
// schemes 1-4: plan, then run the closed loop with every robot's planned delay and reliability.
#include <functional>
#include <string>
#include <vector>

#include "core/columns.h"
#include "core/resources.h"
#include "scheduler/solvers.h"
#include "sim/scenario.h"
#include "studies/plan_evaluation.h"

namespace qocsim::studies {

struct PaperConfig {
  sim::ScenarioConfig base;  // the paper's cell and table defaults
  std::vector<std::string> patterns{"UDUUD", "UUDUD", "UUUDD"};
  std::vector<core::TimeNs> sigmas{250 * core::kNsPerUs, 1 * core::kNsPerMs};  // d1, d2
  std::vector<scheduler::ReliabilityRule> rules{scheduler::ReliabilityRule::kAlloc,
                                                scheduler::ReliabilityRule::kE2e};
  int sim_runs = 200;  // closed-loop runs per case
  scheduler::SolveOptions solve;
};

struct PaperCase {
  scheduler::ReliabilityRule rule = scheduler::ReliabilityRule::kAlloc;
  std::string distribution;  // d1, d2
  core::TimeNs sigma_ns = 0;
  std::string pattern;
  int scheme = 1;
  std::string solver;
  scheduler::PlanStatus status = scheduler::PlanStatus::kNoSolution;
  double solve_ms = 0.0;
  PlanEvaluation eval;
  std::vector<double> robot_delay_ms;  // planned d_e2e per robot
};

struct PaperResults {
  std::vector<PaperCase> cases;
  // Per distribution (d1, d2): the deterministic, reliability and stochastic curves of the
  // e2e table, for the AUC-curve claim.
  std::vector<std::pair<std::string, control::QocTable>> curves;
  PaperConfig config;
  // One AUC_max for the whole evaluation: the largest stable AUC over every table it computed, so
  // Q is comparable across patterns, distributions and rules.
  double auc_max = 0.0;
};

core::Result<PaperResults> RunPaper(
    const PaperConfig& config, const std::function<void(std::size_t, std::size_t)>& progress = {});

// A claim of the paper (docs/model.md §10) decided on one evaluation: the paper's words, the test
// that decides it, the numbers it was decided on, and the verdict.
// Inconclusive: the noise (the CIs) is larger than the margin by which the test passes or fails.
enum class Verdict { kHolds, kDoesNotHold, kInconclusive };
const char* ToString(Verdict verdict);

struct ClaimNumber {
  std::string name;
  double value = 0.0;
  std::string unit;  // "" for QoC and ratios
};

struct Claim {
  std::string id;         // stable name, e.g. "d2.scheme1_best"
  std::string statement;  // as the paper words it
  std::string test;       // what qocsim checks
  scheduler::ReliabilityRule rule;
  std::string scope;  // the TDD pattern it was checked on, or "all"
  // The QoC it was decided on: robot, the paper's mean of Q_i; fleet, Q of the fleet AUC.
  control::AucNormalisation normalisation = control::AucNormalisation::kRobot;
  std::vector<ClaimNumber> numbers;
  Verdict verdict = Verdict::kDoesNotHold;
  std::string note;  // e.g. how a number compares with the paper's ("exceeds the paper's 32%")
};

// Every claim under every reliability rule of the evaluation, decided on the paper's per-robot
// metric and then on the fleet metric (the same claims in the same order).
std::vector<Claim> EvaluateClaims(const PaperResults& results);

// The claims (of the paper's metric) whose verdict differs under the fleet metric.
std::vector<const Claim*> VerdictChanges(const std::vector<Claim>& claims);

std::string PaperCasesJson(const PaperResults& results, const std::vector<Claim>& claims);
// cases.csv and the JSON cases (which add robot_delay_ms) follow these columns.
const core::Columns<PaperCase>& PaperCaseColumns();
std::string PaperCasesCsv(const PaperResults& results);
// report.md: the cases, then every claim with its test, numbers and verdict.
std::string PaperReport(const PaperResults& results, const std::vector<Claim>& claims);

// Its work (sim/resources.h): a table per (rule, law, pattern), then per scheme a plan and its
// runs.
core::WorkEstimate EstimatePaper(const PaperConfig& config);
}  // namespace qocsim::studies
