// Per-packet loop delays (docs/model.md §4b): late and out-of-order commands, deadlines, and the
// timed loop against the slot loop where both apply.
#include "control/timed_loop.h"

#include <gtest/gtest.h>

#include "control/consensus.h"
#include "control/period.h"

namespace qocsim::control {
namespace {

constexpr core::TimeNs kMs = core::kNsPerMs;

ConsensusConfig TwoRobots(LateCommand late, core::TimeNs deadline = 0) {
  ConsensusConfig c;
  c.robots = 2;
  c.kappa = 1.0;
  c.period_ns = 10 * kMs;
  c.late_command = late;
  c.command_deadline_ns = deadline;
  return c;
}

PacketFate Loop(core::TimeNs total_ns) {
  return {true, total_ns / 2, 0, true, total_ns - total_ns / 2};
}

struct Fixture {
  explicit Fixture(const ConsensusConfig& c)
      : model(*ConsensusModel::Make(c)),
        initial{{0, 0}, {1, 0}},
        loops{LoopParams::SingleP(0, 1.0)},
        s(model, {&initial, nullptr, &loops}),
        timed(c, 2, true) {}
  // Period k sent with robot 0's loop of `loop_ns`; robot 0's command marked by value.
  void Send(std::int64_t k, core::TimeNs loop_ns, double command) {
    std::vector<PacketFate> fates{Loop(loop_ns), Loop(1 * kMs)};
    ComputeCommands(s, timed.Receive(s, fates));
    s.ux[0] = command;
    timed.Send(s, k, k * 10 * kMs, fates);
  }
  ConsensusModel model;
  std::vector<Point2> initial;
  std::vector<LoopParams> loops;
  RunState s;
  TimedLoops timed;
};

// Period 0's command takes 19 ms, period 1's 5 ms: period 1's arrives first (15 ms) and is
// applied; period 0's (19 ms) is older and discarded.
TEST(TimedLoop, ALateCommandNeverOverridesANewerOne) {
  Fixture f(TwoRobots(LateCommand::kApplyIfNewer));
  f.Send(0, 19 * kMs, 100.0);
  f.timed.ApplyDue(f.s, 0, 9 * kMs);
  EXPECT_EQ(f.s.cx[0], 0.0);  // nothing yet
  f.Send(1, 5 * kMs, 200.0);
  f.timed.ApplyDue(f.s, 0, 15 * kMs);
  EXPECT_EQ(f.s.cx[0], 200.0);
  f.timed.ApplyDue(f.s, 0, 19 * kMs);
  EXPECT_EQ(f.s.cx[0], 200.0);
  EXPECT_EQ(f.timed.counts()[0].out_of_order, 1);
  EXPECT_EQ(f.timed.counts()[0].applied, 1);
  EXPECT_EQ(f.timed.records()[0].command, CommandFate::kOutOfOrder);
  EXPECT_EQ(f.timed.records()[2].command, CommandFate::kApplied);
}

// In order, a 12 ms command arrives in the next period and is applied there.
TEST(TimedLoop, ApplyIfNewerAppliesACommandInALaterPeriod) {
  Fixture f(TwoRobots(LateCommand::kApplyIfNewer));
  f.Send(0, 12 * kMs, 100.0);
  f.Send(1, 12 * kMs, 200.0);
  f.timed.ApplyDue(f.s, 0, 12 * kMs);
  EXPECT_EQ(f.s.cx[0], 100.0);
  EXPECT_EQ(f.timed.counts()[0].applied_late, 1);
  EXPECT_EQ(f.timed.NextArrival(0), 22 * kMs);
}

TEST(TimedLoop, DropDiscardsACommandLaterThanItsPeriodOrItsDeadline) {
  Fixture drop(TwoRobots(LateCommand::kDrop));
  drop.Send(0, 10 * kMs + 1, 100.0);
  EXPECT_EQ(drop.timed.counts()[0].late, 1);
  EXPECT_EQ(drop.timed.NextArrival(0), std::numeric_limits<core::TimeNs>::max());
  drop.Send(1, 10 * kMs, 200.0);  // exactly at the next sample: in time
  EXPECT_EQ(drop.timed.NextArrival(0), 20 * kMs);

  Fixture deadline(TwoRobots(LateCommand::kApplyIfNewer, 15 * kMs));
  deadline.Send(0, 15 * kMs + 1, 100.0);
  deadline.Send(1, 15 * kMs, 200.0);
  EXPECT_EQ(deadline.timed.counts()[0].late, 1);
  EXPECT_EQ(deadline.timed.NextArrival(0), 25 * kMs);
  Fixture tight(TwoRobots(LateCommand::kDrop, 4 * kMs));  // drop with a deadline inside the period
  tight.Send(0, 5 * kMs, 1.0);
  EXPECT_EQ(tight.timed.counts()[0].late, 1);
}

MeasuredLink ConstantLink(core::TimeNs ul, core::TimeNs back, core::TimeNs dl, double q = 1.0) {
  auto make = [](core::TimeNs v) {
    network::DelayLawConfig c;
    c.kind = network::DelayLawKind::kConstant;
    c.mean_ns = v;
    return *network::MakeDelayLaw(c);
  };
  return {make(ul), make(back), make(dl), q, q};
}

ConsensusConfig Paper(LateCommand late) {
  ConsensusConfig c;
  c.late_command = late;
  return c;  // N = 80, kappa = 1.25, tau = 10 ms: kappa N tau = 1
}

double FleetAuc(const RunMetrics& m) {
  const auto f = m.Fleet();
  return f.cost / f.delta0_sq;
}

// A constant loop inside the period is the slot model's deterministic delay: the same run.
TEST(TimedLoop, AConstantLoopInsideThePeriodIsTheDeterministicDelay) {
  const ConsensusModel model = *ConsensusModel::Make(Paper(LateCommand::kDrop));
  core::RandomStream layout(3, {});
  const std::vector<Point2> initial = UniformSquareLayout(80, 20.0, layout);
  const std::vector<LoopParams> fixed{LoopParams::SingleP(6 * kMs, 1.0)};
  core::RandomLanes a(1, {}), b(1, {});
  const RunMetrics slot = SimulateRun(model, {&initial, nullptr, &fixed}, a);
  const std::vector<LoopParams> dummy{LoopParams::SingleP(0, 1.0)};
  const RunMetrics timed =
      SimulateTimedRun(model, {&initial, nullptr, &dummy}, ConstantLink(2 * kMs, kMs, 3 * kMs), b);
  EXPECT_NEAR(FleetAuc(timed), FleetAuc(slot), 1e-12 * FleetAuc(slot));
  for (int i = 0; i < 80; ++i) EXPECT_NEAR(timed.robots[i].auc, slot.robots[i].auc, 1e-9);
}

// With kappa N tau = 1 the complete graph tolerates a loop inside the period but not one of
// 12 ms: applied a period late, the commands overshoot and the fleet oscillates out. Dropped,
// no command ever arrives and the robots never move (AUC = T).
TEST(TimedLoop, ALoopLongerThanThePeriodDestabilisesThePaperGain) {
  core::RandomStream layout(3, {});
  const std::vector<Point2> initial = UniformSquareLayout(80, 20.0, layout);
  const std::vector<LoopParams> dummy{LoopParams::SingleP(0, 1.0)};
  auto run = [&](LateCommand late, core::TimeNs loop) {
    const ConsensusModel model = *ConsensusModel::Make(Paper(late));
    core::RandomLanes rng(1, {});
    return FleetAuc(SimulateTimedRun(model, {&initial, nullptr, &dummy},
                                     ConstantLink(loop / 2, 0, loop - loop / 2), rng));
  };
  EXPECT_LT(run(LateCommand::kApplyIfNewer, 8 * kMs), 0.05);
  EXPECT_GT(run(LateCommand::kApplyIfNewer, 12 * kMs), 1.0);
  EXPECT_NEAR(run(LateCommand::kDrop, 12 * kMs), 2.0, 1e-12);
}

}  // namespace
}  // namespace qocsim::control
