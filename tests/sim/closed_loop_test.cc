#include "sim/closed_loop.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "control/consensus.h"
#include "sim/run_io.h"

namespace qocsim::sim {
namespace {

ClosedLoopSetup MakeSetup(int n, control::LoopParams loop) {
  ClosedLoopSetup s;
  s.consensus.robots = n;
  s.consensus.sample_offset_ns = 500'000;  // s0 = slot 1
  core::RandomStream layout(3, {});
  s.initial = control::UniformSquareLayout(n, 20.0, layout);
  s.loops.assign(n, loop);
  s.backhaul_ok.assign(n, 0.9);
  s.yaw.assign(n, 0.0);
  return s;
}

// The ideal model through the closed loop gives control/'s Monte-Carlo numbers for the same
// scenario and seed, to the bit: complete graph and ring, hold / zero / timeout, with and without
// formation offsets, lossy and lossless.
TEST(ClosedLoop, IdealModelEqualsControlMonteCarlo) {
  struct Case {
    control::LoopParams loop;
    control::TopologyKind topology;
    control::OnLossConfig::Mode on_loss;
    bool offsets;
  };
  using control::OnLossConfig;
  using control::TopologyKind;
  const auto lossy = control::LoopParams::Decomposed(2'500'000, 0.9, 0.8, 0.95);
  for (const Case& k : {Case{lossy, TopologyKind::kComplete, OnLossConfig::Mode::kHold, false},
                        Case{control::LoopParams::SingleP(10'000'000, 1.0), TopologyKind::kComplete,
                             OnLossConfig::Mode::kHold, false},
                        Case{lossy, TopologyKind::kRing, OnLossConfig::Mode::kTimeout, true},
                        Case{lossy, TopologyKind::kGrid, OnLossConfig::Mode::kZero, true},
                        Case{lossy, TopologyKind::kComplete, OnLossConfig::Mode::kTimeout, true}}) {
    ClosedLoopSetup s = MakeSetup(27, k.loop);  // not a whole number of lanes
    s.consensus.topology.kind = k.topology;
    s.consensus.on_loss = {k.on_loss, 2};
    s.consensus.kappa = 1.0 / (27 * 0.010);
    if (k.offsets) {
      for (int i = 0; i < 27; ++i)
        s.offsets.push_back({3.0 * std::cos(i), 2.0 + std::sin(2.0 * i)});
    }
    core::RandomLanes rng_a(42, {7});
    const auto sim = RunClosedLoop(s, rng_a);
    ASSERT_TRUE(sim.ok()) << sim.error().What();
    const auto model = control::ConsensusModel::Make(s.consensus);
    ASSERT_TRUE(model.ok());
    core::RandomLanes rng_b(42, {7});
    const control::RunMetrics ctl =
        control::SimulateRun(*model, {&s.initial, &s.offsets, &s.loops}, rng_b);
    const std::string what = fmt::format("topology {}, on_loss {}, offsets {}",
                                         control::ToString(k.topology), int(k.on_loss), k.offsets);
    EXPECT_EQ(sim->consensus_point.x, ctl.consensus_point.x) << what;
    EXPECT_EQ(sim->consensus_point.y, ctl.consensus_point.y) << what;
    long ul_lost = 0, cmd_lost = 0;
    for (int i = 0; i < 27; ++i) {
      EXPECT_EQ(sim->robots[i].auc, ctl.robots[i].auc) << what << ", robot " << i;
      EXPECT_EQ(sim->robots[i].energy, ctl.robots[i].energy) << what << ", robot " << i;
      ul_lost += sim->robots[i].uplink_lost;
      cmd_lost += sim->robots[i].late + sim->robots[i].downlink_lost;
    }
    EXPECT_EQ(ul_lost, ctl.uplinks_lost) << what;
    EXPECT_EQ(cmd_lost, ctl.commands_lost) << what;
    EXPECT_EQ(ctl.loops, 27 * 200) << what;
    if (k.loop.p < 1.0) {
      EXPECT_GT(ul_lost, 0) << what;
    }
  }
}

TEST(ClosedLoop, PhysicsStepsOnTheSlotGridAndIsDeterministic) {
  ClosedLoopSetup s = MakeSetup(6, control::LoopParams::Decomposed(2'500'000, 0.99, 0.9, 0.99));
  s.consensus.kappa = 1.0;
  s.model = RobotModel::kRigid;
  s.dt_ns = 1'000'000;
  core::RandomLanes a(1, {}), b(1, {});
  const auto r1 = RunClosedLoop(s, a), r2 = RunClosedLoop(s, b);
  ASSERT_TRUE(r1.ok() && r2.ok());
  EXPECT_EQ(r1->physics_steps, 2000);  // 2 s at 1 kHz
  for (int i = 0; i < 6; ++i) EXPECT_EQ(r1->robots[i].auc, r2->robots[i].auc);
  EXPECT_FALSE(r1->diverged);
}

TEST(ClosedLoop, DivergenceIsDetectedAndReported) {
  ClosedLoopSetup s = MakeSetup(8, control::LoopParams::SingleP(10'000'000, 1.0));
  s.consensus.kappa = 3.0 / (8 * 0.010);  // kappa N tau = 3 with a one-period delay: unstable
  s.consensus.horizon_ns = 20 * core::kNsPerS;
  core::RandomLanes rng(1, {});
  const auto r = RunClosedLoop(s, rng);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->diverged);
  EXPECT_FALSE(r->diverged_reason.empty());
  for (const auto& o : r->robots) {
    EXPECT_TRUE(o.unstable);
    EXPECT_EQ(o.qoc, 0.0);
  }
}

// x_C is the centroid of the robots at T, whatever the mean of the formation offsets.
TEST(ClosedLoop, ConsensusPointIsTheFinalCentroidWithFormationOffsets) {
  ClosedLoopSetup s = MakeSetup(5, control::LoopParams::SingleP(0, 1.0));
  s.consensus.kappa = 1.0 / (5 * 0.010);
  s.offsets = {{5, 5}, {6, 5}, {5, 7}, {9, 5}, {5, 5.5}};  // mean (6, 5.5), not centred
  s.frame_interval_ns = 100'000'000;
  core::RandomLanes rng(1, {});
  const auto r = RunClosedLoop(s, rng);
  ASSERT_TRUE(r.ok());
  const Frame& last = r->frames.back();
  EXPECT_DOUBLE_EQ(last.t, 2.0);
  core::Point2 c;
  for (const auto& p : last.points) c.x += p.x / 5, c.y += p.y / 5;
  EXPECT_NEAR(r->consensus_point.x, c.x, 1e-9);
  EXPECT_NEAR(r->consensus_point.y, c.y, 1e-9);
  // Deadbeat into the formation after resting until the first sample at 0.5 ms.
  for (const auto& o : r->robots) EXPECT_NEAR(o.auc, 0.0005 + 0.010 / 3, 1e-12);
}

// What the robots did against what they were told: an ideal robot achieves its command's energy;
// a limited one, commanded far beyond v_max, achieves less, never moves its controlled point
// faster than v_max and omega_max * lookahead allow, and reports the time its command was clipped.
TEST(ClosedLoop, AchievedAgainstCommandedMotion) {
  ClosedLoopSetup s = MakeSetup(8, control::LoopParams::SingleP(2'000'000, 1.0));
  s.consensus.kappa = 1.0 / (8 * 0.010);  // commands of tens of m/s at 20 m spreads
  core::RandomLanes ideal_rng(1, {});
  const auto ideal = RunClosedLoop(s, ideal_rng);
  ASSERT_TRUE(ideal.ok());
  for (const auto& o : ideal->robots) {
    EXPECT_DOUBLE_EQ(o.achieved_energy, o.energy);
    EXPECT_EQ(o.saturated_s, 0.0);
  }
  s.model = RobotModel::kLimited;
  s.dt_ns = 1'000'000;
  core::RandomLanes rng(1, {});
  const auto limited = RunClosedLoop(s, rng);
  ASSERT_TRUE(limited.ok());
  const double bound = std::hypot(s.agv.v_max, s.agv.omega_max * s.agv.lookahead);
  for (const auto& o : limited->robots) {
    EXPECT_LT(o.achieved_energy, o.energy);
    EXPECT_LE(o.peak_speed, bound * (1 + 1e-9));
    EXPECT_GT(o.saturated_s, 0.1);
  }
}

// The bodies against their declared limits: the kinematic model meets them exactly, the Bullet
// wheels within the slip their contacts allow (no collisions), and none leaves the floor.
TEST(ClosedLoop, BodiesStayWithinTheirLimitsAndOnTheFloor) {
  ClosedLoopSetup s = MakeSetup(8, control::LoopParams::SingleP(2'000'000, 1.0));
  s.consensus.kappa = 1.0 / (8 * 0.010);  // saturating commands: every limit is reached
  s.consensus.horizon_ns = 3 * core::kNsPerS;
  s.dt_ns = 1'000'000;
  s.agv.collisions = false;
  for (const RobotModel model : {RobotModel::kLimited, RobotModel::kWheeled}) {
    s.model = model;
    core::RandomLanes rng(1, {});
    const auto r = RunClosedLoop(s, rng);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->physical_fault.empty()) << r->physical_fault;
    const double slack = model == RobotModel::kLimited ? 1e-9 : 0.15;
    double fastest = 0.0;
    for (const RobotOutcome& o : r->robots) {
      fastest = std::max(fastest, o.peak_body_speed);
      EXPECT_LE(o.peak_body_speed, s.agv.v_max * (1 + slack)) << ToString(model);
      EXPECT_LE(o.peak_accel, s.agv.a_max * (1 + slack)) << ToString(model);
      EXPECT_LE(o.peak_yaw_rate, s.agv.omega_max * (1 + slack)) << ToString(model);
      EXPECT_LT(o.max_lift, 0.005) << ToString(model);
      EXPECT_EQ(o.airborne_s, 0.0);
    }
    // The limit is reached (within the last step's rate limit for the kinematic model).
    EXPECT_GT(fastest, (1 - std::max(slack, 1e-3)) * s.agv.v_max) << ToString(model);
  }
}

// A body spawned inside another is thrown off the floor by the contact solver: the run says so.
TEST(ClosedLoop, ABodyLeavingTheFloorIsAPhysicalFault) {
  ClosedLoopSetup s = MakeSetup(2, control::LoopParams::SingleP(0, 1.0));
  s.initial = {{0.0, 0.0}, {0.05, 0.0}};  // two rigid boxes almost on top of each other
  s.model = RobotModel::kRigid;
  s.dt_ns = 1'000'000;
  s.consensus.horizon_ns = core::kNsPerS;
  core::RandomLanes rng(1, {});
  const auto r = RunClosedLoop(s, rng);
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r->physical_fault.find("left the floor"), std::string::npos) << r->physical_fault;
  double lift = 0.0, airborne = 0.0;
  for (const RobotOutcome& o : r->robots)
    lift = std::max(lift, o.max_lift), airborne += o.airborne_s;
  EXPECT_GT(lift, kAirborneLift);
  EXPECT_GT(airborne, 0.0);
  EXPECT_GT(std::max(r->robots[0].max_penetration, r->robots[1].max_penetration), 0.01);
}

// The perfect-network reference: no delay and no loss. A run whose loops already are perfect is
// its own reference (Q_net = 1); a lossy, delayed one has Q_net < 1 on the same physics.
TEST(ClosedLoop, PerfectNetworkReference) {
  ClosedLoopSetup s = MakeSetup(8, control::LoopParams::SingleP(0, 1.0));
  s.consensus.kappa = 0.5;
  s.model = RobotModel::kLimited;
  core::RandomLanes a(3, {}), b(3, {});
  const auto actual = RunClosedLoop(s, a);
  const auto perfect = RunClosedLoop(WithPerfectNetwork(s), b);
  ASSERT_TRUE(actual.ok() && perfect.ok());
  EXPECT_EQ(FleetAuc(*actual), FleetAuc(*perfect));
  s.loops.assign(8, control::LoopParams::Decomposed(8'000'000, 0.9, 0.8, 0.9));
  core::RandomLanes c(3, {}), d(3, {});
  const auto lossy = RunClosedLoop(s, c);
  const auto reference = RunClosedLoop(WithPerfectNetwork(s), d);
  ASSERT_TRUE(lossy.ok() && reference.ok());
  EXPECT_LT(FleetAuc(*reference) / FleetAuc(*lossy), 1.0);
  EXPECT_EQ(FleetAuc(*reference), FleetAuc(*perfect));
  for (const auto& o : lossy->robots) EXPECT_FALSE(o.unstable);  // converging, whatever its AUC
}

// The mean length of the runs of uplink losses in `periods` (one robot's 0/1 losses).
double MeanUplinkBurst(const std::vector<PeriodLosses>& periods) {
  double bursts = 0, lost = 0;
  for (std::size_t k = 0; k < periods.size(); ++k) {
    lost += periods[k].uplink;
    if (periods[k].uplink == 1 && (k == 0 || periods[k - 1].uplink == 0)) ++bursts;
  }
  return lost / bursts;
}

// Gilbert-Elliott channels keep the loop's long-run rates (UL 10%, DL 10% of what the uplink
// delivered, late 20% of the rest) but lose in runs of mean 1 / p_bad_to_good = 5 periods, where
// independent losses give 1 / (1 - 0.1) = 1.11. A never-losing channel loses nothing; the
// channels' seed alone moves the losses.
TEST(ClosedLoop, GilbertElliottChannelsLoseInBurstsAtTheLoopsRates) {
  ClosedLoopSetup s = MakeSetup(2, control::LoopParams::Decomposed(2'500'000, 0.9, 0.8, 0.9));
  s.loops[1] = control::LoopParams::SingleP(0, 1.0);
  s.backhaul_ok = {0.8, 1.0};
  s.consensus.horizon_ns = 200 * core::kNsPerS;  // 20,000 periods
  core::RandomLanes independent_rng(5, {});
  const auto independent = RunClosedLoop(s, independent_rng);
  ASSERT_TRUE(independent.ok());
  EXPECT_NEAR(MeanUplinkBurst(independent->period_losses), 1.0 / 0.9, 0.1);

  const auto bursty = network::GilbertElliottConfig::FromLossAndBurst(0.1, 5.0);
  ASSERT_TRUE(bursty.ok());
  const network::GilbertElliottConfig never{0.0, 1.0, 0.0, 1.0};
  s.uplink_channels = s.downlink_channels = {*bursty, never};
  s.channel_seed = 11;
  core::RandomLanes rng(5, {});
  const auto r = RunClosedLoop(s, rng);
  ASSERT_TRUE(r.ok()) << r.error().What();
  const RobotOutcome& o = r->robots[0];
  ASSERT_EQ(o.sent, 20'000);
  // About 400 bursts: the mean's standard error is sqrt(0.8) * 5 / 20 = 0.22.
  EXPECT_NEAR(MeanUplinkBurst(r->period_losses), 5.0, 1.0);
  EXPECT_NEAR(o.uplink_lost / 20'000.0, 0.1, 0.03);
  EXPECT_NEAR(o.downlink_lost / 20'000.0, 0.9 * 0.1, 0.03);
  EXPECT_NEAR(o.late / 20'000.0, 0.9 * 0.9 * 0.2, 0.03);
  EXPECT_EQ(r->robots[1].uplink_lost + r->robots[1].late + r->robots[1].downlink_lost, 0);

  core::RandomLanes same_rng(5, {}), other_rng(5, {});
  const auto same = RunClosedLoop(s, same_rng);
  s.channel_seed = 12;
  const auto other = RunClosedLoop(s, other_rng);
  ASSERT_TRUE(same.ok() && other.ok());
  EXPECT_EQ(same->robots[0].uplink_lost, o.uplink_lost);
  EXPECT_EQ(FleetAuc(*same), FleetAuc(*r));
  EXPECT_NE(other->robots[0].uplink_lost, o.uplink_lost);

  s.downlink_channels.pop_back();  // one short
  core::RandomLanes bad_rng(5, {});
  EXPECT_FALSE(RunClosedLoop(s, bad_rng).ok());
}

TEST(ClosedLoop, LossesSplitIntoUplinkLateAndDownlink) {
  ClosedLoopSetup s = MakeSetup(16, control::LoopParams::Decomposed(2'500'000, 0.9, 0.8, 0.9));
  s.backhaul_ok.assign(16, 0.8);
  s.consensus.horizon_ns = 20 * core::kNsPerS;
  core::RandomLanes rng(5, {});
  const auto r = RunClosedLoop(s, rng);
  ASSERT_TRUE(r.ok());
  double sent = 0, ul = 0, late = 0, dl = 0;
  for (const auto& o : r->robots)
    sent += o.sent, ul += o.uplink_lost, late += o.late, dl += o.downlink_lost;
  // P(UL lost) = 0.1, P(late) = 0.9 * 0.2 = 0.18, P(DL lost) = 0.9 * 0.8 * 0.1 = 0.072.
  EXPECT_NEAR(ul / sent, 0.1, 0.01);
  EXPECT_NEAR(late / sent, 0.18, 0.012);
  EXPECT_NEAR(dl / sent, 0.072, 0.008);
}

}  // namespace
}  // namespace qocsim::sim

namespace qocsim::sim {
namespace {

std::shared_ptr<const network::DelayLaw> Law(network::DelayLawKind kind, core::TimeNs mean,
                                             core::TimeNs sigma = 0) {
  network::DelayLawConfig c;
  c.kind = kind;
  c.mean_ns = mean;
  if (sigma > 0) c.sigma_ns = sigma, c.hi_ns = 100 * core::kNsPerMs;
  return *network::MakeDelayLaw(c);
}

ClosedLoopSetup MeasuredSetup(control::LateCommand late) {
  ClosedLoopSetup s = MakeSetup(16, control::LoopParams::SingleP(0, 1.0));
  s.consensus.sample_offset_ns = 0;
  s.consensus.kappa = 0.5 / (16 * 0.010);
  s.consensus.late_command = late;
  auto link = std::make_shared<control::MeasuredLink>();
  link->uplink = Law(network::DelayLawKind::kGaussian, 6 * core::kNsPerMs, 2 * core::kNsPerMs);
  link->backhaul = Law(network::DelayLawKind::kExponential, core::kNsPerMs);
  link->downlink = Law(network::DelayLawKind::kGaussian, 5 * core::kNsPerMs, 2 * core::kNsPerMs);
  link->q_ul = link->q_dl = 0.95;
  s.measured = link;
  s.backhaul_ok.assign(16, 1.0);
  return s;
}

// Per-packet delays: the ideal closed loop gives control/'s timed Monte-Carlo numbers for the
// same stream, to the bit, under both late-command policies.
TEST(ClosedLoop, MeasuredLinkIdealEqualsTheTimedMonteCarlo) {
  for (auto late : {control::LateCommand::kDrop, control::LateCommand::kApplyIfNewer}) {
    const ClosedLoopSetup s = MeasuredSetup(late);
    core::RandomLanes a(9, {2}), b(9, {2});
    const auto r = RunClosedLoop(s, a);
    ASSERT_TRUE(r.ok());
    const auto model = control::ConsensusModel::Make(s.consensus);
    const control::RunMetrics m =
        control::SimulateTimedRun(*model, {&s.initial, &s.offsets, &s.loops}, *s.measured, b);
    long late_count = 0, applied_late = 0, out_of_order = 0;
    for (int i = 0; i < 16; ++i) {
      EXPECT_EQ(r->robots[i].auc, m.robots[i].auc) << i;
      EXPECT_EQ(r->robots[i].energy, m.robots[i].energy) << i;
      late_count += r->robots[i].late;
      applied_late += r->robots[i].applied_late;
      out_of_order += r->robots[i].out_of_order;
    }
    // UL + D_back + DL has mean 12 ms and sd ~3 ms: most loops exceed the 10 ms period.
    if (late == control::LateCommand::kDrop) {
      EXPECT_GT(late_count, 16 * 200 / 2);
      EXPECT_EQ(applied_late + out_of_order, 0);
    } else {
      EXPECT_EQ(late_count, 0);
      EXPECT_GT(applied_late, 16 * 200 / 2);
      EXPECT_GT(out_of_order, 0);  // a short loop overtakes a long one now and then
    }
  }
}

// The trace of a run, replayed, drives the same robots: the same metrics and the same trace, for
// ideal robots and for wheeled AGVs in Bullet.
TEST(ClosedLoop, ATraceReplayedIsTheRunThatRecordedIt) {
  for (RobotModel model : {RobotModel::kIdeal, RobotModel::kWheeled}) {
    ClosedLoopSetup s = MeasuredSetup(control::LateCommand::kApplyIfNewer);
    s.model = model;
    s.keep_trace = true;
    s.consensus.horizon_ns = 500 * core::kNsPerMs;
    for (auto& p : s.initial) p.x *= 0.5, p.y *= 0.5;  // within the bodies' reach
    core::RandomLanes a(4, {});
    const auto recorded = RunClosedLoop(s, a);
    ASSERT_TRUE(recorded.ok());
    ASSERT_EQ(recorded->trace.size(), 16u * 50);
    auto fates = std::make_shared<std::vector<control::PacketFate>>();
    for (const auto& rec : recorded->trace) fates->push_back(rec.fate);
    ClosedLoopSetup replay = s;
    replay.measured.reset();
    replay.replay = fates;
    core::RandomLanes b(777, {});  // the replay draws nothing
    const auto again = RunClosedLoop(replay, b);
    ASSERT_TRUE(again.ok());
    for (int i = 0; i < 16; ++i) {
      EXPECT_EQ(again->robots[i].auc, recorded->robots[i].auc);
      EXPECT_EQ(again->robots[i].out_of_order, recorded->robots[i].out_of_order);
    }
    for (std::size_t k = 0; k < recorded->trace.size(); ++k) {
      EXPECT_EQ(again->trace[k].command, recorded->trace[k].command) << k;
    }
    replay.replay =
        std::make_shared<std::vector<control::PacketFate>>(fates->begin(), fates->end() - 1);
    EXPECT_FALSE(RunClosedLoop(replay, b).ok());  // one loop short
  }
}

}  // namespace
}  // namespace qocsim::sim

namespace qocsim::sim {
namespace {

// Instability by growth, against hand-made disagreements: the slope of ln max |delta| over the
// last half is the exponent of an exponential (rising, decaying), 0 at a floor, NaN after
// divergence; above 0.01 /s the run grows unstably.
TEST(Growth, IsTheSlopeOfLogMaxDisagreementOverTheLastHalf) {
  auto run = [](auto delta_of_t) {
    ClosedLoopResult r;
    r.delta.assign(2, {});
    for (int k = 0; k <= 300; ++k) {
      const double t = 0.01 * k;
      r.times.push_back(t);
      r.delta[0].push_back(delta_of_t(t));
      r.delta[1].push_back(0.5 * delta_of_t(t));  // the max is robot 0's
    }
    return r;
  };
  const ClosedLoopResult rising = run([](double t) { return 0.004 * std::exp(0.44 * t); });
  const ClosedLoopResult decaying = run([](double t) { return std::exp(-2.0 * t); });
  const ClosedLoopResult floor = run([](double) { return 1e-4; });
  EXPECT_NEAR(DisagreementGrowthRate(rising), 0.44, 1e-9);
  EXPECT_NEAR(DisagreementGrowthRate(decaying), -2.0, 1e-9);
  EXPECT_NEAR(DisagreementGrowthRate(floor), 0.0, 1e-9);
  EXPECT_TRUE(GrowsUnstably(DisagreementGrowthRate(rising)));
  EXPECT_FALSE(GrowsUnstably(DisagreementGrowthRate(decaying)));
  EXPECT_FALSE(GrowsUnstably(DisagreementGrowthRate(floor)));
  // The slowest growth measured on a kappa N tau = 0.8 cell (0.044 /s, a limit cycle that does
  // not decay) is unstable; the largest slope of a settled shipped scene (0.00076 /s) is not.
  EXPECT_TRUE(
      GrowsUnstably(DisagreementGrowthRate(run([](double t) { return std::exp(0.044 * t); }))));
  EXPECT_FALSE(GrowsUnstably(
      DisagreementGrowthRate(run([](double t) { return 1e-3 * std::exp(0.00076 * t); }))));
  ClosedLoopResult diverged = rising;
  diverged.diverged = true;
  EXPECT_TRUE(std::isnan(DisagreementGrowthRate(diverged)));
}

}  // namespace
}  // namespace qocsim::sim
