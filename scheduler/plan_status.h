#pragma once
// How a solve ended: the same four outcomes for a slot plan and for the MILP behind it.
namespace qocsim::scheduler {

enum class PlanStatus {
  kOptimal,     // proven optimal
  kFeasible,    // a valid plan, optimality not proven (time limit)
  kInfeasible,  // proven: no plan meets the capacities
  kNoSolution,  // no valid plan found (time limit, or the solver's answer failed the check)
};

inline const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOptimal:
      return "optimal";
    case PlanStatus::kFeasible:
      return "feasible";
    case PlanStatus::kInfeasible:
      return "infeasible";
    case PlanStatus::kNoSolution:
      return "no_solution";
  }
  return "unknown";
}

// Whether the solve produced a plan that can be run.
inline bool HasPlan(PlanStatus status) {
  return status == PlanStatus::kOptimal || status == PlanStatus::kFeasible;
}

}  // namespace qocsim::scheduler
