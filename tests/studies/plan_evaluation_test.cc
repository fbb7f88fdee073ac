#include "studies/plan_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control/qoc_table.h"
#include "scheduler/solvers.h"
#include "sim/scenario.h"

namespace qocsim::studies {
namespace {

// A lossless plan with every robot at d_e2e = 2 ms runs the same loop as the QoC table's
// deterministic point at 2 ms (same layouts, no random draws): the AUC must agree exactly.
TEST(EvaluatePlan, LosslessPlanReproducesTheTablesDeterministicPoint) {
  control::QocTableConfig t;
  t.method = control::TableMethod::kMonteCarlo;  // the same Monte-Carlo loop, bit for bit
  t.normalisation = control::AucNormalisation::kRobot;
  t.runs = 6;
  t.curves = {control::Curve::kDeterministic};
  const auto table = control::ComputeQocTable(t);
  ASSERT_TRUE(table.ok());
  double table_auc = 0.0;
  for (const auto& r : table->rows) {
    if (r.d_e2e_ns == 2 * core::kNsPerMs) table_auc = r.auc_mean;
  }
  auto grid = network::SlotGrid::Make({1, 10 * core::kNsPerMs, "UUUDD"});
  ASSERT_TRUE(grid.ok());
  scheduler::SlotProblem problem;
  problem.grid = *grid;
  problem.robots.assign(80, {2, 2});
  problem.qoc.set_rule(scheduler::ReliabilityRule::kE2e);
  problem.qoc.Set(4, -1, {0.5, 1.0});
  scheduler::SlotPlan plan;
  plan.robots.resize(80);
  for (auto& r : plan.robots) {
    r.ul = {{0, 2}};
    r.dl = {{3, 2}};
  }
  ASSERT_TRUE(scheduler::Evaluate(problem, plan).ok());
  ASSERT_EQ(plan.robots[0].d_e2e_ns, 2 * core::kNsPerMs);
  sim::ScenarioConfig scenario;
  scenario.table.q_ul = scenario.table.q_dl = 1.0;
  scenario.rule = scheduler::ReliabilityRule::kE2e;
  network::DelayLawConfig constant;
  constant.kind = network::DelayLawKind::kConstant;
  constant.mean_ns = 0;
  PlanEvaluationConfig c;
  c.scenario = &scenario;
  c.runs = 6;
  c.backhaul = *network::MakeDelayLaw(constant);
  c.auc_max = table->auc_max;
  const auto eval = EvaluatePlan(problem, plan, c);
  ASSERT_TRUE(eval.ok()) << eval.error().What();
  EXPECT_EQ(eval->auc_mean, table_auc);
  EXPECT_DOUBLE_EQ(eval->delay_mean_ms, 2.0);
  EXPECT_NEAR(eval->qoc_sim_mean, (table->auc_max - table_auc) / table->auc_max, 1e-9);
}

// A lossy plan with two delay classes, sampled after t = 0: the fleet metric predicted exactly
// (every robot's own loop, the rest before the first sample) lies within the closed loop's CI.
TEST(EvaluatePlan, ExactFleetPredictionMatchesTheClosedLoop) {
  auto grid = network::SlotGrid::Make({1, 10 * core::kNsPerMs, "UUUDD"});
  ASSERT_TRUE(grid.ok());
  scheduler::SlotProblem problem;
  problem.grid = *grid;
  problem.robots.assign(80, {2, 2});
  problem.qoc.set_rule(scheduler::ReliabilityRule::kE2e);
  scheduler::SlotPlan plan;
  plan.robots.resize(80);
  for (int i = 0; i < 80; ++i) {
    plan.robots[i].ul = {{1 + i % 2, 2}};  // slots 1 and 2: the first sample at 0.5 ms
    plan.robots[i].dl = {{3 + i % 2, 2}};  // d_e2e 3 and 4 slots from it
  }
  problem.qoc.Set(3, -1, {0.5, 0.9});
  problem.qoc.Set(4, -1, {0.5, 0.8});
  const auto checked = scheduler::Evaluate(problem, plan);
  ASSERT_TRUE(checked.ok()) << checked.error().What();
  ASSERT_EQ(plan.s0, 1);
  ASSERT_NE(plan.robots[0].d_e2e_ns, plan.robots[1].d_e2e_ns);
  sim::ScenarioConfig scenario;
  scenario.table.q_ul = 0.9;
  scenario.table.q_dl = 0.95;
  scenario.rule = scheduler::ReliabilityRule::kE2e;
  network::DelayLawConfig constant;
  constant.kind = network::DelayLawKind::kConstant;
  constant.mean_ns = 0;
  PlanEvaluationConfig c;
  c.scenario = &scenario;
  c.runs = 400;
  c.backhaul = *network::MakeDelayLaw(constant);
  c.auc_max = 0.1;
  const auto eval = EvaluatePlan(problem, plan, c);
  ASSERT_TRUE(eval.ok()) << eval.error().What();
  ASSERT_TRUE(std::isfinite(eval->fleet_auc_exact));
  EXPECT_NEAR(eval->fleet_auc_sim, eval->fleet_auc_exact, eval->fleet_auc_sim_ci95);
  EXPECT_LT(eval->fleet_auc_sim_ci95, 0.05 * eval->fleet_auc_exact);
  EXPECT_NEAR(eval->qoc_fleet_exact, (0.1 - eval->fleet_auc_exact) / 0.1, 1e-12);
}

// Splitting: auto splits under the rate dimensioning (a data rate), not under tbs (one transport
// block per slot carries the whole packet); an explicit choice wins.
TEST(Scenario, SplitFollowsTheDimensioningUnlessAsked) {
  sim::ScenarioConfig c;
  EXPECT_TRUE(c.AllowSplit());
  c.cell.method = network::DimensioningMethod::kTbs;
  EXPECT_FALSE(c.AllowSplit());
  c.split = sim::SplitMode::kYes;
  EXPECT_TRUE(c.AllowSplit());
  c.cell.method = network::DimensioningMethod::kRate;
  c.split = sim::SplitMode::kNo;
  EXPECT_FALSE(c.AllowSplit());
}

TEST(Scenario, PaperCellGivesTwoPrbsAndTheTable) {
  sim::ScenarioConfig c;
  c.table.runs = 3;
  const auto s = sim::BuildScenario(c);
  ASSERT_TRUE(s.ok()) << s.error().What();
  EXPECT_EQ(s->problem.capacity, 133);
  EXPECT_EQ(s->problem.robots.size(), 80u);
  EXPECT_EQ(s->problem.robots[0].ul_prbs, 2);
  EXPECT_EQ(s->problem.robots[0].dl_prbs, 2);
  EXPECT_FALSE(s->problem.qoc.entries().empty());
  const auto plan = scheduler::Solve(s->problem);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->status, scheduler::PlanStatus::kOptimal);
}

}  // namespace
}  // namespace qocsim::studies
