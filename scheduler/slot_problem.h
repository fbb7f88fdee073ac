#pragma once
// The slot-plan problem of the paper's §IV (docs/model.md §4, §8): given the TDD grid, each robot's
// UL and DL PRB needs, the slot capacity R and the QoC table, give every robot UL PRBs in UL
// slots and DL PRBs in DL slots of the period. All delays here are in slots:
//   s0 = first UL slot used by any robot, sU = last UL slot used by any robot,
//   f_i / l_i = first / last DL slot of robot i (DL only after sU),
//   e2e_i = l_i + 1 - s0, alloc_i = f_i - sU - 1.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "control/qoc_table.h"
#include "core/enum_names.h"
#include "core/result.h"
#include "network/delay_law.h"
#include "network/slot_grid.h"
#include "scheduler/plan_status.h"

namespace qocsim::scheduler {

enum class Scheme {
  kMaxQoc = 1,          // max sum Q_i (the paper's proposal)
  kMinDelay = 2,        // min sum d_e2e_i
  kMaxDelay = 3,        // max sum d_e2e_i
  kMinDelayStable = 4,  // min sum d_e2e_i subject to Q_i > 0 (the paper's SOTA)
};

// Which backhaul deadline sets the loop reliability (docs/model.md §4).
enum class ReliabilityRule {
  kAlloc,  // p = q_ul F(d_alloc) q_dl, Q = G(d_e2e, d_alloc)
  kE2e,    // p = q_ul F(d_e2e) q_dl,   Q = G(d_e2e) (the paper's QoC-table abstraction)
};
inline constexpr core::EnumName<ReliabilityRule> kRuleNames[] = {{ReliabilityRule::kAlloc, "alloc"},
                                                                 {ReliabilityRule::kE2e, "e2e"}};

// QoC and reliability per delay pair, from a QoC table.
class QocLookup {
 public:
  struct Entry {
    double q = 0.0;  // QoC
    double p = 0.0;  // loop reliability
  };
  QocLookup() = default;
  // From a table computed with the grid curve (alloc rule) or the stochastic curve (e2e rule).
  static core::Result<QocLookup> FromTable(const control::QocTable& table, ReliabilityRule rule,
                                           core::TimeNs slot_ns);
  // Direct entries, keyed by (e2e, alloc) in slots; alloc is ignored (use -1) under kE2e.
  void Set(int e2e, int alloc, Entry entry) { entries_[Key(e2e, alloc)] = entry; }
  std::optional<Entry> Find(int e2e, int alloc) const;
  ReliabilityRule rule() const { return rule_; }
  void set_rule(ReliabilityRule rule) { rule_ = rule; }
  const std::map<std::pair<int, int>, Entry>& entries() const { return entries_; }

 private:
  std::pair<int, int> Key(int e2e, int alloc) const {
    return {e2e, rule_ == ReliabilityRule::kE2e ? -1 : alloc};
  }
  ReliabilityRule rule_ = ReliabilityRule::kAlloc;
  std::map<std::pair<int, int>, Entry> entries_;
};

struct RobotDemand {
  int ul_prbs = 2;
  int dl_prbs = 2;
};

struct SlotProblem {
  network::SlotGrid grid;
  int capacity = 133;  // R: PRBs per slot
  std::vector<RobotDemand> robots;
  QocLookup qoc;
  Scheme scheme = Scheme::kMaxQoc;
  bool allow_split = true;  // a robot may spread its PRBs over several slots
};

core::Status Validate(const SlotProblem& problem);

struct Allocation {
  int slot = 0;
  int prbs = 0;
};

struct RobotPlan {
  std::vector<Allocation> ul, dl;  // in slot order
  int e2e_slots = 0, alloc_slots = 0;
  core::TimeNs d_e2e_ns = 0, d_alloc_ns = 0;
  double p = 0.0;  // planned loop reliability
  double q = 0.0;  // predicted QoC
};

struct SlotPlan {
  std::vector<RobotPlan> robots;
  int s0 = -1, su = -1;    // first and last UL slot used
  double objective = 0.0;  // the scheme's: sum Q (1), sum d_e2e in ms (2, 3, 4)
  std::string solver;
  PlanStatus status = PlanStatus::kNoSolution;
  double gap = 0.0;
  double solve_ms = 0.0;
  std::string reason;  // why infeasible, when it is
};

// The scheme's value of one robot ending with delays (e2e, alloc), or nullopt when the scheme
// forbids that pair (scheme 4: Q = 0; any scheme: a pair missing from the table).
std::optional<double> RobotObjective(const SlotProblem& problem, int e2e, int alloc);
// Whether the scheme maximises its objective.
bool Maximises(Scheme scheme);

// Fills delays, p, q and the objective of a plan from its allocations.
core::Status Evaluate(const SlotProblem& problem, SlotPlan& plan);

// Independent check of a plan: capacity per slot, every demand met, UL only in UL slots, DL
// only in DL slots after sU, each robot's delays as defined, Q and p read from the table, the
// objective as reported, and (without splitting) one slot per robot and direction.
core::Status CheckPlan(const SlotProblem& problem, const SlotPlan& plan);

const char* ToString(Scheme scheme);
core::Result<Scheme> ParseScheme(int number);
const char* ToString(ReliabilityRule rule);
core::Result<ReliabilityRule> ParseReliabilityRule(const std::string& text);

}  // namespace qocsim::scheduler
