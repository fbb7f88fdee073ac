#pragma once
// The closed loop over time (docs/model.md §4, §9): the period stages of control/period.h with
// the robots' motion in between. Ideal robots move exactly and take a command at its arrival;
// physical ones step their fleet at a fixed dt and take it at the first step at or after its
// arrival. With the ideal model it gives the numbers of control/'s Monte-Carlo for the same seed.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "agv/fleet.h"
#include "agv/safety.h"
#include "control/consensus.h"
#include "control/timed_loop.h"
#include "core/enum_names.h"
#include "core/random.h"
#include "core/result.h"
#include "network/link_loss.h"
#include "sim/frames.h"

namespace qocsim::sim {

enum class RobotModel {
  kIdeal,    // x' = u exactly (docs/model.md §5)
  kLimited,  // unicycle through the look-ahead mapping, speed and acceleration limits
  kRigid,    // Bullet rigid body tracking (v, omega) with a force/torque controller
  kWheeled,  // Bullet chassis with two motor-driven wheels and casters
  kTyre,     // one Bullet body per AGV driven by a wheel-ground tyre-force model
};
inline constexpr core::EnumName<RobotModel> kModelNames[] = {{RobotModel::kIdeal, "ideal"},
                                                             {RobotModel::kLimited, "limited"},
                                                             {RobotModel::kRigid, "rigid"},
                                                             {RobotModel::kWheeled, "wheeled"},
                                                             {RobotModel::kTyre, "tyre"}};
const char* ToString(RobotModel model);
core::Result<RobotModel> ParseRobotModel(const std::string& text);

struct ClosedLoopSetup {
  control::ConsensusConfig consensus;      // N, kappa, topology, on_loss, period, horizon, offset
  std::vector<control::LoopParams> loops;  // per robot
  std::vector<double> backhaul_ok;         // per robot F(deadline): tells late from DL-lost
  std::vector<core::Point2> initial;       // controlled points at t = 0
  std::vector<double> yaw;                 // headings (physics models)
  std::vector<core::Point2> offsets;       // formation offsets (empty: rendezvous)
  RobotModel model = RobotModel::kIdeal;
  agv::AgvParams agv;
  agv::SafetyParams safety;             // the on-board safety layer (physics models)
  core::TimeNs dt_ns = core::kNsPerMs;  // physics step
  double auc_max = 1.0;                 // Q_i = (AUC_max - AUC_i) / AUC_max
  core::TimeNs frame_interval_ns = 0;   // record a frame this often (0: none)
  // Per-packet delays (docs/model.md §4b): drawn from the measured link's laws, or replayed from
  // a trace (one fate per robot and period, robot-major within a period). Both empty: the slot
  // plan's loops above.
  std::shared_ptr<const control::MeasuredLink> measured;
  std::shared_ptr<const std::vector<control::PacketFate>> replay;
  bool keep_trace = false;  // fill ClosedLoopResult::trace (per-packet delays only)
  // Bursty radio losses (docs/model.md §4c): each robot's uplink and downlink are
  // Gilbert-Elliott channels, stepped once a period, that decide the radio part of its loop; the
  // backhaul deadline stays random. Empty: independent losses at the loops' q_ul, q_dl.
  std::vector<network::GilbertElliottConfig> uplink_channels, downlink_channels;
  std::uint64_t channel_seed = 0;  // the channels' own stream: the other draws do not change
  // Called before each period, e.g. to look for Ctrl-C; it stops the run by throwing.
  std::function<void()> before_period;
};

// A robot's run: control/'s metrics (AUC, energy, settling, excluded, unstable), its QoC and
// what happened to its packets.
struct RobotOutcome : control::RobotMetrics {
  double qoc = 0;  // (AUC_max - AUC) / AUC_max, clipped; 0 when unstable
  // What the robot did, against what it was told (energy above is the commanded integral |u|^2):
  double achieved_energy = 0;  // integral |x'|^2 of the controlled point [m^2/s]
  double peak_speed = 0;       // of the controlled point [m/s]
  double saturated_s = 0;      // time with the commanded speed above v_max [s] (physics models)
  // The body against its declared limits and the floor (physics models; 0 for ideal robots).
  double peak_body_speed = 0;  // planar speed of the body [m/s], against v_max
  // The largest change of the forward speed over one physics step [m/s^2]: a contact impulse
  // shows here (it grows as the step shrinks), so it is not the drive's acceleration.
  double peak_accel = 0;
  // The drive's peak acceleration: the forward speed's change over kDriveAccelWindow [m/s^2],
  // against a_max.
  double drive_peak_accel = 0;
  double peak_lateral_accel = 0;  // |v omega| of the body [m/s^2], against lateral_accel
  double peak_wheel_speed = 0;    // |v| + |omega| track / 2 [m/s], against v_max
  double drive_energy = 0;        // mechanical work the motors delivered (braking not counted) [J]
  double peak_motor_torque = 0;   // the largest wheel torque [N m]
  double peak_yaw_rate = 0;       // [rad/s], against omega_max
  double max_lift = 0;            // highest above its rest height [m]
  double max_penetration = 0;     // deepest contact with the floor or a robot [m]
  double airborne_s = 0;          // time more than kAirborneLift above its rest height [s]
  agv::SafetyStats safety;        // what the safety layer did (zero when it is off)
  // The least gap between its body and any other over the run [m], up to kGapCap (physics
  // models; kGapCap: kGapCap or more).
  double least_gap = 0;
  long contact_episodes = 0;  // contact episodes it took part in
  long sent = 0, uplink_lost = 0, late = 0, downlink_lost = 0;
  // Per-packet delays: commands applied in a later period, and discarded as older than the one
  // applied (late above: discarded for arriving after their period or deadline).
  long applied_late = 0, out_of_order = 0;
};

// The window over which the drive's acceleration is measured: long against a contact impulse
// (one step), short against a_max's ramps.
inline constexpr double kDriveAccelWindow = 0.05;  // [s]

// Gaps between bodies are measured up to this [m]: a pair farther apart is not measured.
inline constexpr double kGapCap = 2.0;

// A body this far above its rest height has left the floor: a physical fault of the run.
inline constexpr double kAirborneLift = 0.05;  // [m]

// How many robots' loops failed in one period, by where the packet was lost.
struct PeriodLosses {
  int uplink = 0, late = 0, downlink = 0;
};

struct ClosedLoopResult {
  std::vector<RobotOutcome> robots;  // unstable: the run diverged (not the table's AUC threshold)
  core::Point2 consensus_point;
  std::vector<core::Point2> offsets;          // the centred formation offsets the run used
  std::vector<agv::ContactEpisode> contacts;  // robot-robot contact episodes, by start
  int deadlocked_at_end = 0;                  // robots the safety layer held deadlocked at T
  bool diverged = false;
  std::string diverged_reason;
  double diverged_at = 0;
  // Empty, or the first body that left the floor, when and how high: its numbers are not a
  // planar AGV's.
  std::string physical_fault;
  std::vector<double> times;               // sample times [s]: every period start, then T
  std::vector<std::vector<double>> delta;  // |delta_i(t)| per sample, per robot
  // sum_i integral_0^t |delta_i|^2 at each sample time [m^2 s], from the run's own integrals:
  // the fleet AUC so far is this over sum_i |delta_i(0)|^2 (at T, the fleet AUC).
  std::vector<double> fleet_cost;
  double wall_s = 0;
  long physics_steps = 0;
  std::vector<Frame> frames;
  std::vector<agv::Wheel> wheels;           // the model's, in the chassis frame (for drawing)
  std::vector<PeriodLosses> period_losses;  // per period, from the first sample on
  std::vector<control::LoopRecord> trace;   // every loop, when asked (per-packet delays)
};

core::Result<ClosedLoopResult> RunClosedLoop(const ClosedLoopSetup& setup, core::RandomLanes& rng);

// The same set-up with a perfect network: every loop delivered with no delay. The reference of a
// run's network QoC, Q_net = fleet AUC with the perfect network / fleet AUC.
ClosedLoopSetup WithPerfectNetwork(ClosedLoopSetup setup);

// The fleet AUC of a run: sum_i J_i / sum_i |delta_i(0)|^2 (docs/model.md §7).
double FleetAuc(const ClosedLoopResult& result);
// The fleet AUC up to time t [s]: the fleet cost interpolated between the samples.
double FleetAucSoFar(const ClosedLoopResult& result, double t);

}  // namespace qocsim::sim
