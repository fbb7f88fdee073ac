#include "scheduler/solvers.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/random.h"

namespace qocsim::scheduler {
namespace {

network::SlotGrid Grid(const std::string& pattern, int mu = 1, core::TimeNs period = 10'000'000) {
  auto g = network::SlotGrid::Make({mu, period, pattern});
  EXPECT_TRUE(g.ok());
  return *g;
}

// QoC entries for every reachable pair: q from `q_of(e2e, alloc)`, p = 0.5.
template <typename F>
QocLookup MakeLookup(const network::SlotGrid& g, ReliabilityRule rule, F q_of) {
  QocLookup l;
  l.set_rule(rule);
  for (auto [e2e, alloc] : control::ReachableDelayPairs(g)) {
    l.Set(e2e, rule == ReliabilityRule::kE2e ? -1 : alloc, {q_of(e2e, alloc), 0.5});
  }
  return l;
}

TEST(Solvers, PaperSizeMinDelayByHand) {
  // UUUDD, 80 robots of 2+2 PRBs, R = 133: UL needs two slots; the best s0 is 1 (UL 1..2),
  // then DL slot 3 takes 66 robots and slot 4 the other 14: e2e = 3 and 4 slots.
  SlotProblem p{Grid("UUUDD"), 133, std::vector<RobotDemand>(80, {2, 2}),
                MakeLookup(Grid("UUUDD"), ReliabilityRule::kAlloc, [](int, int) { return 0.5; }),
                Scheme::kMinDelay};
  const auto plan = Solve(p);
  ASSERT_TRUE(plan.ok()) << plan.error().What();
  EXPECT_EQ(plan->status, PlanStatus::kOptimal);
  EXPECT_EQ(plan->solver, "greedy");
  EXPECT_EQ(plan->s0, 1);
  EXPECT_EQ(plan->su, 2);
  int at3 = 0, at4 = 0;
  for (const auto& r : plan->robots) (r.e2e_slots == 3 ? at3 : at4)++;
  EXPECT_EQ(at3, 66);
  EXPECT_EQ(at4, 14);
  EXPECT_NEAR(plan->objective, 66 * 1.5 + 14 * 2.0, 1e-9);  // ms
  EXPECT_TRUE(CheckPlan(p, *plan).ok());
  // The class ILP agrees.
  const auto cls = Solve(p, {SolverKind::kClass});
  ASSERT_TRUE(cls.ok());
  EXPECT_NEAR(cls->objective, plan->objective, 1e-9);
}

TEST(Solvers, MaxQocRelaxesDelayWhenReliabilityPays) {
  // Q grows with the allocation delay (reliability) and falls with e2e: the best plan waits.
  const network::SlotGrid g = Grid("UUUDD");
  SlotProblem p{
      g, 133, std::vector<RobotDemand>(10, {2, 2}),
      MakeLookup(g, ReliabilityRule::kAlloc,
                 [](int e2e, int alloc) { return std::min(1.0, 0.2 * alloc) - 0.01 * e2e; }),
      Scheme::kMaxQoc};
  const auto plan = Solve(p);
  ASSERT_TRUE(plan.ok()) << plan.error().What();
  for (const auto& r : plan->robots) EXPECT_GE(r.alloc_slots, 5);
  EXPECT_TRUE(CheckPlan(p, *plan).ok());
}

TEST(Solvers, InfeasibleSaysWhichCapacity) {
  const network::SlotGrid g = Grid("UUUDD");
  SlotProblem p{g, 10, std::vector<RobotDemand>(80, {2, 2}),
                MakeLookup(g, ReliabilityRule::kAlloc, [](int, int) { return 0.5; }),
                Scheme::kMaxQoc};
  const auto plan = Solve(p);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->status, PlanStatus::kInfeasible);
  EXPECT_NE(plan->reason.find("uplink"), std::string::npos) << plan->reason;
  p.capacity = 14;  // UL fits in 12 slots (168 >= 160), DL does not in 8 (112 < 160)
  EXPECT_NE(Solve(p)->reason.find("downlink"), std::string::npos);
}

TEST(Solvers, SchemeFourAvoidsZeroQoc) {
  const network::SlotGrid g = Grid("UUUDD");
  SlotProblem p{
      g, 133, std::vector<RobotDemand>(20, {2, 2}),
      MakeLookup(g, ReliabilityRule::kE2e, [](int e2e, int) { return e2e < 6 ? 0.0 : 0.9; }),
      Scheme::kMinDelayStable};
  const auto plan = Solve(p);
  ASSERT_TRUE(plan.ok()) << plan.error().What();
  for (const auto& r : plan->robots) {
    EXPECT_GE(r.e2e_slots, 6);
    EXPECT_GT(r.q, 0.0);
  }
}

TEST(CheckPlan, CatchesBrokenPlans) {
  const network::SlotGrid g = Grid("UUUDD");
  SlotProblem p{g, 133, std::vector<RobotDemand>(3, {2, 2}),
                MakeLookup(g, ReliabilityRule::kAlloc, [](int, int) { return 0.5; }),
                Scheme::kMinDelay};
  const auto good = Solve(p);
  ASSERT_TRUE(good.ok());
  ASSERT_TRUE(CheckPlan(p, *good).ok());
  SlotPlan bad = *good;
  bad.robots[0].dl[0].prbs += 1;  // demand not met
  EXPECT_FALSE(CheckPlan(p, bad).ok());
  bad = *good;
  bad.robots[1].ul[0].slot = 3;  // UL in a DL slot
  EXPECT_FALSE(CheckPlan(p, bad).ok());
  bad = *good;
  bad.robots[2].e2e_slots += 1;  // delay not as the slots say
  EXPECT_FALSE(CheckPlan(p, bad).ok());
  bad = *good;
  bad.objective += 1;
  EXPECT_FALSE(CheckPlan(p, bad).ok());
  p.capacity = 2;
  EXPECT_FALSE(CheckPlan(p, *good).ok());  // over capacity
}

std::string Describe(const SlotProblem& p) {
  std::string out = "pattern ";
  for (int j = 0; j < p.grid.slots_per_period(); ++j) out += static_cast<char>(p.grid.type(j));
  out += " R=" + std::to_string(p.capacity) + (p.allow_split ? " split" : " nosplit") + " robots:";
  for (const auto& r : p.robots)
    out += " " + std::to_string(r.ul_prbs) + "/" + std::to_string(r.dl_prbs);
  return out + "\n";
}

std::string Describe(const SlotPlan& plan) {
  std::string out = "s0=" + std::to_string(plan.s0) + " sU=" + std::to_string(plan.su) +
                    " obj=" + std::to_string(plan.objective) + "\n";
  for (const auto& r : plan.robots) {
    out += "  UL";
    for (auto a : r.ul) out += " " + std::to_string(a.slot) + ":" + std::to_string(a.prbs);
    out += " DL";
    for (auto a : r.dl) out += " " + std::to_string(a.slot) + ":" + std::to_string(a.prbs);
    out += " e2e=" + std::to_string(r.e2e_slots) + " alloc=" + std::to_string(r.alloc_slots) +
           " q=" + std::to_string(r.q) + "\n";
  }
  return out;
}

// Every fast solver reaches the per-robot MILP's optimum on random small instances. The quick
// suite runs `count` of them; solvers_property_test (label extensive) runs 600.
void CompareWithMilp(int count, std::uint64_t seed) {
  const char* patterns[] = {"UUDDD", "UDUDD", "UUUDD", "UDDUD", "UUDUD", "DUUDD"};
  core::RandomStream rng(seed, {});
  int compared = 0, timed_out = 0;
  for (int t = 0; t < count; ++t) {
    const bool split = t % 3 != 0;
    const network::SlotGrid g = Grid(patterns[t % 6], 0);  // 10 slots of 1 ms
    const auto rule = t % 2 ? ReliabilityRule::kAlloc : ReliabilityRule::kE2e;
    const std::uint64_t salt = rng.NextU64();
    QocLookup q = MakeLookup(g, rule, [&](int e2e, int alloc) {
      core::RandomStream r(
          salt, {static_cast<std::uint64_t>(e2e), static_cast<std::uint64_t>(alloc + 1)});
      const double u = r.Uniform();
      return u < 0.2 ? 0.0 : std::round(100 * u) / 100;
    });
    const int n = 1 + static_cast<int>(rng.Uniform() * 5);
    const int capacity = 3 + static_cast<int>(rng.Uniform() * 6);
    std::vector<RobotDemand> robots(n);
    const int ul = 1 + static_cast<int>(rng.Uniform() * 2);
    for (auto& r : robots) r = {ul, std::min(capacity, 1 + static_cast<int>(rng.Uniform() * 4))};
    const Scheme scheme = static_cast<Scheme>(1 + t % 4);
    SlotProblem p{g, capacity, robots, q, scheme, split};
    const auto milp = Solve(p, {SolverKind::kMilp, 20});
    const auto cls = Solve(p, {SolverKind::kClass});
    ASSERT_TRUE(milp.ok()) << milp.error().What();
    ASSERT_TRUE(cls.ok()) << cls.error().What();
    ASSERT_NE(milp->status, PlanStatus::kNoSolution) << "instance " << t;
    EXPECT_EQ(milp->status == PlanStatus::kInfeasible, cls->status == PlanStatus::kInfeasible)
        << "instance " << t;
    if (milp->status == PlanStatus::kInfeasible) continue;
    if (milp->status == PlanStatus::kFeasible) {
      // CBC stopped at its wall-clock limit (a sanitizer build on a loaded machine is ~10x
      // slower): its incumbent is a lower bound on the optimum the class solver must reach.
      EXPECT_GE(cls->objective, milp->objective - 1e-6) << "instance " << t;
      ++timed_out;
      continue;
    }
    ASSERT_EQ(milp->status, PlanStatus::kOptimal) << "instance " << t;
    EXPECT_NEAR(cls->objective, milp->objective, 1e-6)
        << "instance " << t << " scheme " << static_cast<int>(scheme) << "\n"
        << Describe(p) << "milp " << Describe(*milp) << "class " << Describe(*cls);
    EXPECT_TRUE(CheckPlan(p, *milp).ok());
    EXPECT_TRUE(CheckPlan(p, *cls).ok());
    if (scheme == Scheme::kMinDelay) {
      const auto greedy = Solve(p, {SolverKind::kGreedy});
      bool equal_dl = true;
      for (const auto& r : robots) equal_dl = equal_dl && r.dl_prbs == robots[0].dl_prbs;
      // The greedy solver takes exactly the cases where it is exact.
      ASSERT_EQ(greedy.ok(), split || equal_dl) << "instance " << t;
      if (greedy.ok()) {
        EXPECT_NEAR(greedy->objective, milp->objective, 1e-6) << "instance " << t;
      }
    }
    ++compared;
  }
  EXPECT_GT(compared, count / 2);
  EXPECT_LE(timed_out, count / 20) << "the MILP proved too few instances optimal";
}

TEST(Solvers, FastSolversMatchTheMilpOnRandomInstances) {
#ifdef QOCSIM_PROPERTY_INSTANCES
  CompareWithMilp(QOCSIM_PROPERTY_INSTANCES, 7);
#else
  CompareWithMilp(50, 2024);
#endif
}

}  // namespace
}  // namespace qocsim::scheduler
