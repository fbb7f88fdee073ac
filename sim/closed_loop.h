#pragma once
// The closed loop over time (MODEL.md §4, §9): robots sample at the period start, uplinks per
// their loop outcome, the edge runs consensus on the last received positions, the command takes
// effect d_e2e later (the ideal model at the exact arrival, physics models at the first step at
// or after it), and robots follow it through their model. One loop for every robot model: with
// the ideal model it gives the numbers of control/'s Monte-Carlo for the same seed.
#include <cstdint>
#include <string>
#include <vector>

#include "agv/fleet.h"
#include "control/consensus.h"
#include "core/random.h"
#include "core/result.h"
#include "sim/scene.h"

namespace qocsim::sim {

struct ClosedLoopSetup {
  control::ConsensusConfig consensus;      // N, kappa, topology, on_loss, period, horizon, offset
  std::vector<control::LoopParams> loops;  // per robot
  std::vector<double> backhaul_ok;         // per robot F(deadline): tells late from DL-lost
  std::vector<core::Point2> initial;       // controlled points at t = 0
  std::vector<double> yaw;                 // headings (physics models)
  std::vector<core::Point2> offsets;       // formation offsets (empty: rendezvous)
  RobotModel model = RobotModel::kIdeal;
  agv::AgvParams agv;
  core::TimeNs dt_ns = core::kNsPerMs;  // physics step
  double auc_max = 1.0;                 // Q_i = (AUC_max - AUC_i) / AUC_max
  core::TimeNs frame_interval_ns = 0;   // record a frame this often (0: none)
};

// One recorded instant, for the renderer: every robot's controlled point, heading, and whether
// its loop failed in the current period.
struct Frame {
  double t = 0;
  std::vector<core::Point2> points;
  std::vector<double> yaw;
  std::vector<char> lost;
};

struct RobotOutcome {
  double auc = 0, q = 0, energy = 0, settling_time = 0;
  bool excluded = false, unstable = false;
  long sent = 0, uplink_lost = 0, late = 0, downlink_lost = 0;
};

struct ClosedLoopResult {
  std::vector<RobotOutcome> robots;
  core::Point2 consensus_point;
  long collisions = 0;
  bool diverged = false;
  std::string diverged_reason;
  double diverged_at = 0;
  std::vector<double> times;               // sample times [s]: every period start, then T
  std::vector<std::vector<double>> delta;  // |delta_i(t)| per sample, per robot
  double wall_s = 0;
  long physics_steps = 0;
  std::vector<Frame> frames;
};

core::Result<ClosedLoopResult> RunClosedLoop(const ClosedLoopSetup& setup, core::RandomLanes& rng);

}  // namespace qocsim::sim
