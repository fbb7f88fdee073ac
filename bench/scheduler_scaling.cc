// Solve time vs fleet size for every solver and scheme, written as CSV (stdout or argv[1]).
// The QoC table is the paper's d2 grid for UUUDD (alloc rule) and its stochastic curve (e2e
// rule). The slot capacity grows with the fleet (133 PRBs per 80 robots), so every size is
// feasible; the per-robot MILP runs until it first fails to prove optimality in 10 s.
#include <fmt/format.h>

#include <cstdio>
#include <fstream>

#include "bench/bench_csv.h"
#include "scheduler/solvers.h"
#include "sim/scenario.h"

using namespace qocsim;

namespace {
struct Row {
  scheduler::ReliabilityRule rule;
  int scheme;
  scheduler::SolverKind solver;
  const scheduler::SlotProblem* problem;
  const scheduler::SlotPlan* plan;
};

const core::Columns<Row>& Columns() {
  using core::Cell, core::CellKind;
  static const core::Columns<Row> columns = {
      {"rule", "", CellKind::kText, "",
       [](const Row& r) { return Cell(std::string(scheduler::ToString(r.rule))); }},
      {"scheme", "", CellKind::kInteger, "", [](const Row& r) { return core::Integer(r.scheme); }},
      {"solver", "", CellKind::kText, "",
       [](const Row& r) { return Cell(std::string(scheduler::ToString(r.solver))); }},
      {"robots", "", CellKind::kInteger, "",
       [](const Row& r) { return core::Integer(r.problem->robots.size()); }},
      {"capacity", "", CellKind::kInteger, "",
       [](const Row& r) { return core::Integer(r.problem->capacity); }},
      {"status", "", CellKind::kText, "",
       [](const Row& r) { return Cell(std::string(scheduler::ToString(r.plan->status))); }},
      {"solve_ms", "ms", CellKind::kNumber, "",
       [](const Row& r) { return bench::Rounded(r.plan->solve_ms, 3); }},
      {"objective", "", CellKind::kNumber, "",
       [](const Row& r) { return Cell(r.plan->objective); }},
      {"gap", "", CellKind::kNumber, "", [](const Row& r) { return Cell(r.plan->gap); }},
  };
  return columns;
}
}  // namespace

int main(int argc, char** argv) {
  std::string csv = core::CsvHeader(Columns()) + "\n";
  for (auto rule : {scheduler::ReliabilityRule::kAlloc, scheduler::ReliabilityRule::kE2e}) {
    sim::ScenarioConfig sc;
    sc.table.runs = 100;
    sc.rule = rule;
    auto base = sim::BuildScenario(sc);
    if (!base.ok()) {
      std::fprintf(stderr, "%s\n", base.error().What().c_str());
      return 1;
    }
    for (int scheme = 1; scheme <= 4; ++scheme) {
      bool milp_alive = true;
      for (int n : {2, 4, 6, 8, 10, 12, 16, 20, 40, 80, 160, 500, 1000, 2000, 5000, 10000}) {
        scheduler::SlotProblem p = base->problem;
        p.scheme = static_cast<scheduler::Scheme>(scheme);
        p.robots.assign(n, {2, 2});
        p.capacity = std::max(133, (133 * n + 79) / 80);
        for (auto solver : {scheduler::SolverKind::kGreedy, scheduler::SolverKind::kClass,
                            scheduler::SolverKind::kMilp}) {
          if (solver == scheduler::SolverKind::kGreedy && scheme != 2) continue;
          if (solver == scheduler::SolverKind::kMilp && !milp_alive) continue;
          auto plan = scheduler::Solve(p, {solver, 10.0});
          if (!plan.ok()) {
            std::fprintf(stderr, "%s\n", plan.error().What().c_str());
            return 1;
          }
          csv += core::CsvLine(Columns(), Row{rule, scheme, solver, &p, &*plan}) + "\n";
          std::fprintf(stderr, "%s scheme %d %s N=%d: %s %.1f ms\n", scheduler::ToString(rule),
                       scheme, scheduler::ToString(solver), n, scheduler::ToString(plan->status),
                       plan->solve_ms);
          if (solver == scheduler::SolverKind::kMilp &&
              plan->status != scheduler::PlanStatus::kOptimal)
            milp_alive = false;
        }
      }
    }
  }
  if (argc > 1) {
    std::ofstream(argv[1]) << csv;
  } else {
    std::fputs(csv.c_str(), stdout);
  }
  return 0;
}
