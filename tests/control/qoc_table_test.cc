#include "control/qoc_table.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "control/qoc_table_io.h"

namespace qocsim::control {
namespace {

// A small Monte-Carlo table (the exact method has tests of its own).
QocTableConfig SmallConfig() {
  QocTableConfig c;
  c.method = TableMethod::kMonteCarlo;
  c.runs = 20;
  c.threads = 2;
  return c;
}

std::vector<TableRow> Rows(const QocTable& t, Curve curve) {
  std::vector<TableRow> out;
  for (const auto& r : t.rows) {
    if (r.curve == curve) out.push_back(r);
  }
  return out;
}

class PaperCurves : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto t = ComputeQocTable(SmallConfig());
    ASSERT_TRUE(t.ok()) << t.error().What();
    table_ = new QocTable(std::move(*t));
  }
  static void TearDownTestSuite() { delete table_; }
  static QocTable* table_;
};
QocTable* PaperCurves::table_ = nullptr;

TEST_F(PaperCurves, DeterministicCurveRisesWithDelay) {
  const auto det = Rows(*table_, Curve::kDeterministic);
  ASSERT_EQ(det.size(), 21u);  // 0..10 ms in 0.5 ms slots
  EXPECT_NEAR(det[0].auc_mean, 0.010 / 3, 1e-12);
  for (std::size_t j = 1; j < det.size(); ++j) {
    EXPECT_GT(det[j].auc_mean, det[j - 1].auc_mean) << j;
    EXPECT_EQ(det[j].p, 1.0);
  }
  // d = tau with kappa N tau = 1 is the marginal loop: past the 1 s instability threshold.
  EXPECT_GT(det.back().auc_mean, 1.0);
  EXPECT_EQ(det.back().qoc, 0.0);
}

TEST_F(PaperCurves, ReliabilityCurveFallsToTheNoLossValue) {
  const auto rel = Rows(*table_, Curve::kReliability);
  const auto det = Rows(*table_, Curve::kDeterministic);
  ASSERT_EQ(rel.size(), 21u);
  EXPECT_NEAR(rel.front().auc_mean, 2.0, 1e-12);         // p = 0: nobody moves, AUC = T
  EXPECT_EQ(rel.back().auc_mean, det.front().auc_mean);  // p = 1 is the d = 0 loop
  for (std::size_t j = 15; j < rel.size(); ++j) {        // p >= 0.75: the stable range
    EXPECT_LT(rel[j].auc_mean, rel[j - 1].auc_mean) << rel[j].p;
  }
}

TEST_F(PaperCurves, StochasticCurveIsHighAtSmallDelaysAndJoinsTheDeterministicOne) {
  const auto sto = Rows(*table_, Curve::kStochastic);
  const auto det = Rows(*table_, Curve::kDeterministic);
  ASSERT_EQ(sto.size(), det.size());
  EXPECT_NEAR(sto[0].p, 0.0, 1e-15);                 // F_back(0) = 0 under truncation
  EXPECT_GT(sto[2].auc_mean, 10 * det[2].auc_mean);  // 1 ms: p = 0.54
  for (std::size_t j = 10; j < 19; ++j) {            // 5..9 ms: p ~ 0.98, 2% losses left
    EXPECT_GT(sto[j].auc_mean, det[j].auc_mean);
    EXPECT_LT(sto[j].auc_mean, 1.3 * det[j].auc_mean) << core::ToMs(sto[j].d_e2e_ns);
  }
  // Reliability as the paper's eq. 2 with q_ul = q_dl = 0.99.
  EXPECT_NEAR(sto[1].p, 0.99 * 0.99 * 0.2768941, 1e-6);
}

TEST_F(PaperCurves, QocFromTheLargestStableAuc) {
  double largest = 0.0;
  for (const auto& r : table_->rows) {
    EXPECT_GE(r.qoc, 0.0);
    EXPECT_LE(r.qoc, 1.0);
    if (r.auc_mean > 1.0) {
      EXPECT_EQ(r.qoc, 0.0);
    }
    if (r.auc_mean <= 1.0) largest = std::max(largest, r.auc_mean);
  }
  EXPECT_EQ(table_->auc_max, largest);
  const auto det = Rows(*table_, Curve::kDeterministic);
  EXPECT_NEAR(det[0].qoc, (largest - 0.010 / 3) / largest, 1e-12);
}

TEST(QocTable, ByteIdenticalForOneAndTwoThreads) {
  QocTableConfig c = SmallConfig();
  c.runs = 8;
  c.curves = {Curve::kStochastic, Curve::kGrid};
  c.threads = 1;
  const auto one = ComputeQocTable(c);
  c.threads = 2;
  const auto two = ComputeQocTable(c);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(TableToCsv(*one), TableToCsv(*two));
  EXPECT_EQ(TableToJson(*one, c, ""), TableToJson(*two, c, ""));
}

// Any one Monte-Carlo sample can be drawn again from its key alone: the table's pooled mean of a
// lossy point is rebuilt to the bit from its runs replayed one by one, in reverse order.
TEST(QocTable, ReplaysOneSampleFromItsKey) {
  QocTableConfig c = SmallConfig();
  c.method = TableMethod::kMonteCarlo;
  c.normalisation = AucNormalisation::kRobot;  // the pooled mean of the robots' AUC
  c.runs = 3;
  c.curves = {Curve::kStochastic};
  const auto table = ComputeQocTable(c);
  ASSERT_TRUE(table.ok());
  const std::size_t point = 6;  // 3 ms: lossy
  ASSERT_LT(table->rows[point].p, 1.0);
  double auc_sum[3] = {0, 0, 0};
  int included[3] = {0, 0, 0};
  std::vector<float> aucs;
  for (int run = 2; run >= 0; --run) {
    const auto m = ReplayTableRun(c, point, run);
    ASSERT_TRUE(m.ok());
    for (const RobotMetrics& r : m->robots) {
      if (!r.excluded) auc_sum[run] += r.auc, ++included[run], aucs.push_back(float(r.auc));
    }
  }
  // The median and p90 are the lower order statistics: sorted[floor(q (n - 1))].
  std::sort(aucs.begin(), aucs.end());
  const auto at = [&](double q) { return aucs[std::size_t(q * double(aucs.size() - 1))]; };
  const auto above = [&](double q) {  // the next order statistic up, where floor != ceil
    return aucs[std::size_t(std::ceil(q * double(aucs.size() - 1)))];
  };
  ASSERT_TRUE(at(0.5) != above(0.5) || at(0.9) != above(0.9));  // the index matters here
  EXPECT_EQ(table->rows[point].auc_median, at(0.5));
  EXPECT_EQ(table->rows[point].auc_p90, at(0.9));
  EXPECT_NE(auc_sum[0], auc_sum[1]);  // different layouts and draws
  const double pooled = ((0.0 + auc_sum[0]) + auc_sum[1]) + auc_sum[2];
  EXPECT_EQ(table->rows[point].auc_mean, pooled / (included[0] + included[1] + included[2]));
  EXPECT_FALSE(ReplayTableRun(c, table->rows.size(), 0).ok());
}

// The exact method: the fleet AUC at every point, byte-identical for any thread count, monotone
// among the stable points (more time for the backhaul, d_alloc, at the same d_e2e raises p and
// lowers the AUC; below the stability boundary a small p diverges while p = 0 does not move),
// and refused where it does not apply.
TEST(QocTable, ExactMethodIsDeterministicMonotoneAndBounded) {
  QocTableConfig c;
  c.method = TableMethod::kExact;
  c.curves = {Curve::kGrid};
  c.slot_grid.pattern = "UDUUD";
  c.threads = 1;
  const auto one = ComputeQocTable(c);
  c.threads = 2;
  const auto two = ComputeQocTable(c);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(TableToCsv(*one), TableToCsv(*two));
  int compared = 0;
  for (const TableRow& a : one->rows) {
    EXPECT_EQ(a.method, TableMethod::kExact);
    EXPECT_EQ(a.auc_ci95, 0.0);
    for (const TableRow& b : one->rows) {
      const bool stable = a.auc_mean <= 1.0 && b.auc_mean <= 1.0;
      if (a.d_e2e_ns == b.d_e2e_ns && *a.d_alloc_ns < *b.d_alloc_ns && stable) {
        EXPECT_GE(a.auc_mean, b.auc_mean) << core::ToMs(a.d_e2e_ns) << " ms";
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 20);
  c.consensus.topology.kind = TopologyKind::kRandomGeometric;  // the graph depends on the layout
  const auto geometric = ComputeQocTable(c);
  ASSERT_FALSE(geometric.ok());
  EXPECT_EQ(geometric.error().where, "topology");
  EXPECT_NE(geometric.error().message.find("Monte-Carlo"), std::string::npos);
}

// The Monte-Carlo table of the fleet metric lies within its CI of the exact table at every
// mean-square-stable lossy point; the robot normalisation reports its median and p90.
TEST(QocTable, MonteCarloFleetTableAgreesWithTheExactOne) {
  QocTableConfig c;
  c.consensus.robots = 20;
  c.consensus.kappa = 1.0 / (20 * 0.010);
  c.curves = {Curve::kStochastic, Curve::kReliability};
  c.reliability_points = 11;
  c.method = TableMethod::kExact;
  const auto exact = ComputeQocTable(c);
  c.method = TableMethod::kMonteCarlo;
  c.runs = 400;
  const auto mc = ComputeQocTable(c);
  ASSERT_TRUE(exact.ok() && mc.ok());
  int compared = 0;
  for (std::size_t j = 0; j < exact->rows.size(); ++j) {
    const TableRow& e = exact->rows[j];
    const TableRow& m = mc->rows[j];
    EXPECT_EQ(m.method, TableMethod::kMonteCarlo);
    EXPECT_EQ(m.ms_radius, e.ms_radius);
    if (!(e.ms_radius < 0.95) || e.p >= 1.0) continue;
    EXPECT_NEAR(m.auc_mean, e.auc_mean, m.auc_ci95) << ToString(e.curve) << " p " << e.p;
    ++compared;
  }
  EXPECT_GE(compared, 6);
  c.method = TableMethod::kBoth;  // the same comparison, by the table itself
  const auto both = ComputeQocTable(c);
  ASSERT_TRUE(both.ok());
  ASSERT_EQ(both->rows.size(), 2 * exact->rows.size());
  for (std::size_t j = 0; j < exact->rows.size(); ++j) {
    EXPECT_EQ(both->rows[2 * j + 1].auc_mean, exact->rows[j].auc_mean);
    EXPECT_EQ(both->rows[2 * j].auc_mean, mc->rows[j].auc_mean);
    if (exact->rows[j].ms_radius < 0.95 && exact->rows[j].p < 1.0) {
      EXPECT_LE(std::abs(both->rows[2 * j].diff_ci), 1.0) << j;
    }
  }
  EXPECT_EQ(both->auc_max, exact->auc_max);
  c.method = TableMethod::kMonteCarlo;
  c.normalisation = AucNormalisation::kRobot;
  c.runs = 20;
  const auto robot = ComputeQocTable(c);
  ASSERT_TRUE(robot.ok());
  for (const TableRow& r : robot->rows) {
    if (!std::isfinite(r.auc_mean)) continue;
    EXPECT_LE(r.auc_median, r.auc_p90);
    EXPECT_EQ(r.normalisation, AucNormalisation::kRobot);
  }
  c.method = TableMethod::kExact;
  EXPECT_EQ(ComputeQocTable(c).error().where, "normalisation");
}

// on_loss timeout is exact under auto (the reduced form with a command slot per held period):
// with one held period and with the default three, its Monte-Carlo table lies within 3 CIs at
// every mean-square-stable lossy point, and it is neither hold's table nor zero's. A timeout
// past the longest the form is built for stays Monte-Carlo under auto and is refused by name
// under exact.
TEST(QocTable, TimeoutIsExactAndAgreesWithMonteCarlo) {
  for (const int held : {1, 3}) {
    QocTableConfig c;
    c.consensus.robots = 20;
    c.consensus.kappa = 1.0 / (20 * 0.010);
    c.consensus.on_loss.mode = OnLossConfig::Mode::kTimeout;
    c.consensus.on_loss.timeout_periods = held;
    c.curves = {Curve::kStochastic, Curve::kReliability};
    c.reliability_points = 11;
    const auto exact = ComputeQocTable(c);
    ASSERT_TRUE(exact.ok()) << exact.error().What();
    for (const TableRow& r : exact->rows) EXPECT_EQ(r.method, TableMethod::kExact);
    c.method = TableMethod::kBoth;
    c.runs = 400;
    const auto both = ComputeQocTable(c);
    ASSERT_TRUE(both.ok()) << both.error().What();
    int compared = 0;
    for (std::size_t j = 0; j < exact->rows.size(); ++j) {
      const TableRow& e = exact->rows[j];
      EXPECT_EQ(both->rows[2 * j + 1].auc_mean, e.auc_mean);
      if (!(e.ms_radius < 0.95) || e.p >= 1.0) continue;
      EXPECT_LE(std::abs(both->rows[2 * j].diff_ci), 3.0)
          << ToString(e.curve) << " p " << e.p << " held " << held;
      ++compared;
    }
    EXPECT_GE(compared, 6);
    c.method = TableMethod::kExact;
    for (const auto mode : {OnLossConfig::Mode::kHold, OnLossConfig::Mode::kZero}) {
      c.consensus.on_loss.mode = mode;
      const auto other = ComputeQocTable(c);
      ASSERT_TRUE(other.ok());
      int apart = 0;  // lossy points whose AUC differs by more than 1%
      for (std::size_t j = 0; j < exact->rows.size(); ++j) {
        apart += std::abs(other->rows[j].auc_mean / exact->rows[j].auc_mean - 1.0) > 0.01;
      }
      EXPECT_GE(apart, 5) << "on_loss " << static_cast<int>(mode) << " held " << held;
    }
  }
  QocTableConfig c;
  c.consensus.robots = 20;
  c.curves = {Curve::kReliability};
  c.reliability_points = 3;
  c.consensus.on_loss.mode = OnLossConfig::Mode::kTimeout;
  c.consensus.on_loss.timeout_periods = kMaxExactTimeoutPeriods + 1;
  c.method = TableMethod::kExact;
  EXPECT_EQ(ComputeQocTable(c).error().where, "timeout_periods");
  c.method = TableMethod::kAuto;
  c.runs = 20;
  const auto beyond = ComputeQocTable(c);
  ASSERT_TRUE(beyond.ok());
  EXPECT_EQ(beyond->rows[0].method, TableMethod::kMonteCarlo);
}

TEST(QocTable, CurvesDoNotDependOnWhichOthersAreComputed) {
  QocTableConfig c = SmallConfig();
  c.runs = 5;
  c.curves = {Curve::kStochastic};
  const auto alone = ComputeQocTable(c);
  c.curves = {Curve::kDeterministic, Curve::kStochastic};
  const auto both = ComputeQocTable(c);
  ASSERT_TRUE(alone.ok() && both.ok());
  const auto a = Rows(*alone, Curve::kStochastic), b = Rows(*both, Curve::kStochastic);
  for (std::size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j].auc_mean, b[j].auc_mean);
}

TEST(QocTable, GridCoversThePatternsDelayPairs) {
  auto grid = network::SlotGrid::Make({1, 10 * core::kNsPerMs, "UUUDD"});
  ASSERT_TRUE(grid.ok());
  const auto pairs = ReachableDelayPairs(*grid);
  auto has = [&](int e2e, int alloc) {
    return std::find(pairs.begin(), pairs.end(), std::pair{e2e, alloc}) != pairs.end();
  };
  EXPECT_TRUE(has(4, 0));    // UL 0..2, DL 3
  EXPECT_TRUE(has(20, 0));   // UL 0..17, DL 18..19
  EXPECT_TRUE(has(20, 18));  // UL 0, DL 19 only
  EXPECT_TRUE(has(2, 0));    // the shortest loop: UL 2, DL 3
  for (auto [e2e, alloc] : pairs) {
    EXPECT_LT(alloc, e2e - 1);  // at least one UL and one DL slot
    EXPECT_GE(e2e, 2);
  }

  QocTableConfig c = SmallConfig();
  c.runs = 4;
  c.curves = {Curve::kGrid};
  const auto t = ComputeQocTable(c);
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->rows.size(), pairs.size());
  for (const auto& r : t->rows) {
    ASSERT_TRUE(r.d_alloc_ns.has_value());
    EXPECT_LT(*r.d_alloc_ns, r.d_e2e_ns);
  }
}

TEST(QocTable, BadConfigNamesTheField) {
  QocTableConfig c = SmallConfig();
  c.runs = 1;
  EXPECT_EQ(ComputeQocTable(c).error().where, "runs");
  c = SmallConfig();
  c.q_ul = 1.5;
  EXPECT_EQ(ComputeQocTable(c).error().where, "q_ul");
  c = SmallConfig();
  c.slot_grid.pattern = "UUQ";
  EXPECT_EQ(ComputeQocTable(c).error().where, "pattern");
}

TEST(QocTableIo, CsvHasTheDocumentedColumns) {
  QocTableConfig c = SmallConfig();
  c.runs = 2;
  c.curves = {Curve::kDeterministic};
  const auto t = ComputeQocTable(c);
  ASSERT_TRUE(t.ok());
  const std::string csv = TableToCsv(*t);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "curve,d_e2e_ms,d_alloc_ms,p,auc_mean,auc_ci95,qoc,control_effort_mean,unstable_"
            "fraction,method,"
            "normalisation,ms_radius,auc_median,auc_p90,diff_ci,late_share,applied_late_share,"
            "out_of_order_share,diverged_runs,excluded_robots");
  EXPECT_NE(csv.find("\ndeterministic,0.5,,1,"), std::string::npos);
}

}  // namespace
}  // namespace qocsim::control
