#pragma once
// A slot plan as JSON: per robot its UL/DL slots and PRBs, delays, p and q; the objective,
// solver, status and timing; and the QoC table it used.
#include <string>

#include "scheduler/slot_problem.h"

namespace qocsim::scheduler {

std::string PlanToJson(const SlotProblem& problem, const SlotPlan& plan,
                       const std::string& parameters_json = "{}");

}  // namespace qocsim::scheduler
