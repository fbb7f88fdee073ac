#pragma once
// A small mixed-integer program and its solution by CBC. CBC types stay in milp.cc; solves are
// serialised (Debian's CBC is not built thread-safe), callers parallelise around them.
#include <string>
#include <vector>

#include "core/result.h"
#include "scheduler/plan_status.h"

namespace qocsim::scheduler {

class Milp {
 public:
  enum class Sense { kLessEqual, kGreaterEqual, kEqual };

  // Adds a column; returns its index.
  int AddVariable(double lower, double upper, double objective, bool integer,
                  std::string name = {});
  void AddConstraint(const std::vector<int>& columns, const std::vector<double>& coefficients,
                     Sense sense, double rhs);
  void Maximise(bool maximise) { maximise_ = maximise; }

  struct Options {
    double time_limit_s = 10.0;  // wall-clock
    double relative_gap = 1e-9;  // stop when (bound - incumbent) / |incumbent| is below this
    bool cuts = true;            // CBC root cuts (off is often faster on these models)
  };
  struct Solution {
    using Status = PlanStatus;
    Status status = Status::kNoSolution;
    double objective = 0.0;
    double bound = 0.0;  // best possible objective proven
    double gap = 0.0;    // relative
    double solve_ms = 0.0;
    std::vector<double> values;
    int violated = 0;  // rows and bounds CBC's solution broke; such a solution is not used
  };
  Solution Solve(const Options& options) const;

 private:
  struct Row {
    std::vector<int> columns;
    std::vector<double> coefficients;
    Sense sense;
    double rhs;
  };
  std::vector<double> lower_, upper_, objective_;
  std::vector<char> integer_;
  std::vector<std::string> names_;
  std::vector<Row> rows_;
  bool maximise_ = false;
};

}  // namespace qocsim::scheduler
