#include "scheduler/milp.h"

#include <Cbc_C_Interface.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <map>
#include <mutex>

namespace qocsim::scheduler {
namespace {

std::mutex& CbcMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

int Milp::AddVariable(double lower, double upper, double objective, bool integer,
                      std::string name) {
  lower_.push_back(lower);
  upper_.push_back(upper);
  objective_.push_back(objective);
  integer_.push_back(integer ? 1 : 0);
  if (name.empty()) name = fmt::format("x{}", lower_.size() - 1);
  names_.push_back(std::move(name));
  return static_cast<int>(lower_.size()) - 1;
}

void Milp::AddConstraint(const std::vector<int>& columns, const std::vector<double>& coefficients,
                         Sense sense, double rhs) {
  // One entry per column (duplicates summed), no explicit zeros.
  std::map<int, double> merged;
  for (std::size_t k = 0; k < columns.size(); ++k) merged[columns[k]] += coefficients[k];
  Row row{{}, {}, sense, rhs};
  for (auto [column, coefficient] : merged) {
    if (coefficient != 0.0) {
      row.columns.push_back(column);
      row.coefficients.push_back(coefficient);
    }
  }
  rows_.push_back(std::move(row));
}

Milp::Solution Milp::Solve(const Options& options) const {
  std::lock_guard lock(CbcMutex());
  const auto start = std::chrono::steady_clock::now();
  Cbc_Model* model = Cbc_newModel();
  Cbc_setLogLevel(model, 0);
  // The whole matrix at once, column-major.
  const int ncols = static_cast<int>(lower_.size());
  const int nrows = static_cast<int>(rows_.size());
  std::vector<std::vector<std::pair<int, double>>> by_column(ncols);
  std::vector<double> row_lower(nrows), row_upper(nrows);
  constexpr double kInf = 1e30;
  for (int r = 0; r < nrows; ++r) {
    const Row& row = rows_[r];
    for (std::size_t k = 0; k < row.columns.size(); ++k) {
      by_column[row.columns[k]].emplace_back(r, row.coefficients[k]);
    }
    row_lower[r] = row.sense == Sense::kLessEqual ? -kInf : row.rhs;
    row_upper[r] = row.sense == Sense::kGreaterEqual ? kInf : row.rhs;
  }
  std::vector<CoinBigIndex> column_start(ncols + 1, 0);
  std::vector<int> index;
  std::vector<double> value;
  for (int c = 0; c < ncols; ++c) {
    for (auto [r, v] : by_column[c]) index.push_back(r), value.push_back(v);
    column_start[c + 1] = static_cast<CoinBigIndex>(index.size());
  }
  Cbc_loadProblem(model, ncols, nrows, column_start.data(), index.data(), value.data(),
                  lower_.data(), upper_.data(), objective_.data(), row_lower.data(),
                  row_upper.data());
  for (int c = 0; c < ncols; ++c) {
    if (integer_[c]) Cbc_setInteger(model, c);
  }
  Cbc_setObjSense(model, maximise_ ? -1.0 : 1.0);
  Cbc_setParameter(model, "timeMode", "elapsed");
  Cbc_setMaximumSeconds(model, options.time_limit_s);
  Cbc_setAllowableFractionGap(model, options.relative_gap);
  Cbc_setParameter(model, "threads", "0");
  if (!options.cuts) Cbc_setParameter(model, "cuts", "off");
  Cbc_solve(model);

  Solution s;
  // The best integer solution (Cbc_getColSolution is the last LP's, not necessarily integral).
  const double* x = Cbc_bestSolution(model);
  const bool have = x != nullptr && Cbc_numberSavedSolutions(model) > 0;
  if (Cbc_isProvenInfeasible(model)) {
    s.status = Solution::Status::kInfeasible;
  } else if (Cbc_isProvenOptimal(model) && have) {
    s.status = Solution::Status::kOptimal;
  } else if (have) {
    s.status = Solution::Status::kFeasible;
  } else {
    s.status = Solution::Status::kNoSolution;
  }
  if (have) {
    s.values.assign(x, x + lower_.size());
    for (std::size_t j = 0; j < lower_.size(); ++j) {
      if (integer_[j]) s.values[j] = std::round(s.values[j]);
    }
    // Trust but verify: a solution that breaks a row or a bound is counted and not used.
    for (std::size_t j = 0; j < lower_.size(); ++j) {
      const double tol = 1e-6 * std::max(1.0, std::abs(upper_[j]));
      s.violated += s.values[j] < lower_[j] - tol || s.values[j] > upper_[j] + tol;
    }
    for (const Row& r : rows_) {
      double lhs = 0.0;
      for (std::size_t k = 0; k < r.columns.size(); ++k)
        lhs += r.coefficients[k] * s.values[r.columns[k]];
      const double tol = 1e-6 * std::max(1.0, std::abs(r.rhs));
      const bool ok = r.sense == Sense::kLessEqual      ? lhs <= r.rhs + tol
                      : r.sense == Sense::kGreaterEqual ? lhs >= r.rhs - tol
                                                        : std::abs(lhs - r.rhs) <= tol;
      s.violated += !ok;
    }
    if (s.violated > 0) {
      s.status = Solution::Status::kNoSolution;
      s.values.clear();
    }
    s.objective = Cbc_getObjValue(model);
    s.bound = Cbc_getBestPossibleObjValue(model);
    s.gap = s.status == Solution::Status::kOptimal
                ? 0.0
                : std::abs(s.bound - s.objective) / std::max(1e-9, std::abs(s.objective));
  }
  Cbc_deleteModel(model);
  s.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return s;
}

}  // namespace qocsim::scheduler
