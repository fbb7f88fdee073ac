#pragma once
// How a solve ended: the same four outcomes for a slot plan and for the MILP behind it.
#include "core/enum_names.h"

namespace qocsim::scheduler {

enum class PlanStatus {
  kOptimal,     // proven optimal
  kFeasible,    // a valid plan, optimality not proven (time limit)
  kInfeasible,  // proven: no plan meets the capacities
  kNoSolution,  // no valid plan found (time limit, or the solver's answer failed the check)
};

inline constexpr core::EnumName<PlanStatus> kPlanStatusNames[] = {
    {PlanStatus::kOptimal, "optimal"},
    {PlanStatus::kFeasible, "feasible"},
    {PlanStatus::kInfeasible, "infeasible"},
    {PlanStatus::kNoSolution, "no_solution"}};
inline const char* ToString(PlanStatus status) { return core::NameOf(kPlanStatusNames, status); }

// Whether the solve produced a plan that can be run.
inline bool HasPlan(PlanStatus status) {
  return status == PlanStatus::kOptimal || status == PlanStatus::kFeasible;
}

}  // namespace qocsim::scheduler
