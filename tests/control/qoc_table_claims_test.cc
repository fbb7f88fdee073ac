// The paper's QoC-curve claims (docs/model.md §10) at paper size: N = 80, 1000 runs. Slow: labelled
// extensive, run with `ctest -L extensive`.
#include <gtest/gtest.h>

#include "control/qoc_table.h"

namespace qocsim::control {
namespace {

class PaperSize : public ::testing::TestWithParam<TableMethod> {};

TEST_P(PaperSize, CurvesHaveThePapersShapesWithConfidence) {
  QocTableConfig c;  // defaults are the paper's: 80 robots, 1000 runs, sigma 1 ms
  c.method = GetParam();
  const auto t = ComputeQocTable(c);
  ASSERT_TRUE(t.ok());
  std::vector<TableRow> det, sto;
  for (const auto& r : t->rows) {
    if (r.curve == Curve::kDeterministic) det.push_back(r);
    if (r.curve == Curve::kStochastic) sto.push_back(r);
  }
  for (std::size_t j = 1; j < det.size(); ++j) EXPECT_GT(det[j].auc_mean, det[j - 1].auc_mean);
  // The stochastic curve has an interior minimum: relaxing delay first pays, then costs.
  std::size_t best = 0;
  for (std::size_t j = 0; j < sto.size(); ++j) {
    if (sto[j].auc_mean < sto[best].auc_mean) best = j;
  }
  EXPECT_GT(best, 2u);
  EXPECT_LT(best, 10u);
  EXPECT_LT(sto[best].auc_mean + sto[best].auc_ci95, sto[2].auc_mean - sto[2].auc_ci95);
  EXPECT_LT(sto[best].auc_mean + sto[best].auc_ci95, sto[19].auc_mean - sto[19].auc_ci95);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, PaperSize,
                         ::testing::Values(TableMethod::kMonteCarlo, TableMethod::kExact));

}  // namespace
}  // namespace qocsim::control
