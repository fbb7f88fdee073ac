#include "scheduler/plan_io.h"

#include <nlohmann/json.hpp>

namespace qocsim::scheduler {

std::string PlanToJson(const SlotProblem& problem, const SlotPlan& plan,
                       const std::string& parameters_json) {
  using nlohmann::ordered_json;
  const core::TimeNs h = problem.grid.slot_ns();
  auto allocations = [](const std::vector<Allocation>& list) {
    ordered_json a = ordered_json::array();
    for (const Allocation& x : list) a.push_back({{"slot", x.slot}, {"prbs", x.prbs}});
    return a;
  };
  ordered_json robots = ordered_json::array();
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const RobotPlan& r = plan.robots[i];
    robots.push_back({{"robot", i},
                      {"ul", allocations(r.ul)},
                      {"dl", allocations(r.dl)},
                      {"d_e2e_ms", core::ToMs(r.d_e2e_ns)},
                      {"d_alloc_ms", core::ToMs(r.d_alloc_ns)},
                      {"p", r.p},
                      {"q", r.q}});
  }
  ordered_json table = ordered_json::array();
  for (const auto& [key, entry] : problem.qoc.entries()) {
    table.push_back({{"d_e2e_ms", core::ToMs(key.first * h)},
                     {"d_alloc_ms", key.second < 0 ? ordered_json(nullptr)
                                                   : ordered_json(core::ToMs(key.second * h))},
                     {"q", entry.q},
                     {"p", entry.p}});
  }
  ordered_json doc = {{"qocsim_version", QOCSIM_VERSION},
                      {"scheme", static_cast<int>(problem.scheme)},
                      {"scheme_name", ToString(problem.scheme)},
                      {"reliability_rule", ToString(problem.qoc.rule())},
                      {"pattern", problem.grid.config().pattern},
                      {"slot_ms", core::ToMs(h)},
                      {"capacity_prbs", problem.capacity},
                      {"allow_split", problem.allow_split},
                      {"objective", plan.objective},
                      {"solver", plan.solver},
                      {"status", ToString(plan.status)},
                      {"reason", plan.reason},
                      {"gap", plan.gap},
                      {"solve_ms", plan.solve_ms},
                      {"s0", plan.s0},
                      {"su", plan.su},
                      {"parameters", ordered_json::parse(parameters_json)},
                      {"robots", robots},
                      {"table", table}};
  return doc.dump(2) + "\n";
}

}  // namespace qocsim::scheduler
