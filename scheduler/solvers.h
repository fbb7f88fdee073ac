#pragma once
// Solvers of the slot-plan problem. All are exact for the problem they accept:
//  - greedy: scheme 2 (its objective depends only on the last DL slot): DL PRBs filled in time
//    order, smallest demand first, for each first UL slot. Needs splitting or equal demands.
//  - class: robots with equal needs aggregated into classes; for each first UL slot s0 (with the
//    smallest feasible last UL slot sU, which dominates) a small ILP over counts of robots per
//    (class, first DL slot, last DL slot) with exact window-capacity constraints, on CBC.
//  - milp: the paper's per-robot ILP (time-indexed: first/last slots by selector binaries in
//    place of the paper's big-M rows, same feasible set), on CBC. The reference for small fleets.
#include <string>

#include "core/enum_names.h"
#include "core/fields.h"
#include "core/result.h"
#include "scheduler/slot_problem.h"

namespace qocsim::scheduler {

enum class SolverKind { kAuto, kGreedy, kClass, kMilp };
inline constexpr core::EnumName<SolverKind> kSolverNames[] = {{SolverKind::kAuto, "auto"},
                                                              {SolverKind::kGreedy, "greedy"},
                                                              {SolverKind::kClass, "class"},
                                                              {SolverKind::kMilp, "milp"}};

struct SolveOptions {
  SolverKind solver = SolverKind::kAuto;  // auto: greedy where exact, else class
  double time_limit_s = 10.0;             // wall-clock, per CBC solve
};

// A plan (status optimal / feasible / infeasible with a reason), or an error for bad input or a
// solver that cannot take the problem.
core::Result<SlotPlan> Solve(const SlotProblem& problem, const SolveOptions& options = {});

const char* ToString(SolverKind kind);
core::Result<SolverKind> ParseSolverKind(const std::string& text);

// The solver's fields (scene section scheduler; the flags of schedule and paper).
template <typename A>
void Fields(A& a, SolveOptions& c) {
  namespace f = core::fields;
  a.Field("solver", c.solver, f::Choice(kSolverNames, "solver"), "auto | greedy | class | milp");
  a.Field("time_limit", c.time_limit_s, f::Seconds(), "wall-clock limit per CBC solve");
}

}  // namespace qocsim::scheduler
