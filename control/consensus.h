#pragma once
// Consensus over a delayed, lossy loop (docs/model.md §4-§6), integrated exactly.
//
// Period k starts at t_k = sample_offset + k * period. Robots sample; each robot's loop draws one
// outcome: its uplink arrives (probability q_ul; the edge then refreshes x_hat_i) and its command
// is delivered (probability p <= q_ul, which needs the uplink). The edge computes
//   u_i = kappa * sum_{z in N(i)} ((x_hat_z - r_z) - (x_hat_i - r_i))
// and a delivered command takes effect at t_k + delay_i; until then the robot keeps its previous
// command (robots start at rest). A missed command follows on_loss. Motion is piecewise linear,
// so every integral below is exact.
#include <cstdint>
#include <limits>
#include <vector>

#include "control/topology.h"
#include "control/types.h"
#include "core/enum_names.h"
#include "core/fields.h"
#include "core/random.h"
#include "core/result.h"
#include "core/units.h"
#include "network/slot_grid.h"

namespace qocsim::control {

// What a robot does in a period whose command did not arrive.
struct OnLossConfig {
  enum class Mode { kHold, kZero, kTimeout } mode = Mode::kHold;
  int timeout_periods = 3;  // timeout: keep the last command for this many missed periods, >= 0
};
inline constexpr core::EnumName<OnLossConfig::Mode> kOnLossNames[] = {
    {OnLossConfig::Mode::kHold, "hold"},
    {OnLossConfig::Mode::kZero, "zero"},
    {OnLossConfig::Mode::kTimeout, "timeout"}};
inline const char* ToString(OnLossConfig::Mode mode) { return core::NameOf(kOnLossNames, mode); }
// "hold", "zero", or "timeout 3" (with its held periods).
std::string Describe(const OnLossConfig& loss);
inline core::Result<OnLossConfig::Mode> ParseOnLoss(const std::string& text) {
  return core::ParseName(kOnLossNames, text, "loss policy");
}

// What happens to a command that arrives after the period it was computed for (docs/model.md
// §4b; only loops with per-packet delays have such commands).
enum class LateCommand { kDrop, kApplyIfNewer };
inline constexpr core::EnumName<LateCommand> kLateCommandNames[] = {
    {LateCommand::kDrop, "drop"}, {LateCommand::kApplyIfNewer, "apply_if_newer"}};
inline const char* ToString(LateCommand mode) { return core::NameOf(kLateCommandNames, mode); }
inline core::Result<LateCommand> ParseLateCommand(const std::string& text) {
  return core::ParseName(kLateCommandNames, text, "late-command policy");
}

// One robot's loop: when its command takes effect and how likely the loop succeeds.
struct LoopParams {
  core::TimeNs delay_ns = 0;  // d_e2e: sample to command taking effect, 0..period
  double q_ul = 1.0;          // P(uplink arrives); the edge then has a fresh x_hat_i
  double p = 1.0;             // P(command delivered) = q_ul * F_back(deadline) * q_dl, <= q_ul

  // Single-p form (the reliability curve): one Bernoulli(p) per loop; a failure also leaves
  // x_hat_i stale, as a lost uplink does.
  static LoopParams SingleP(core::TimeNs delay_ns, double p) { return {delay_ns, p, p}; }
  // Decomposed form of the paper's eq. 2.
  static LoopParams Decomposed(core::TimeNs delay_ns, double q_ul, double backhaul_ok,
                               double q_dl) {
    return {delay_ns, q_ul, q_ul * backhaul_ok * q_dl};
  }
};

// The consensus law's own settings: all but the fleet size and the period, which a scenario's
// cell holds (so each has one holder there).
struct ConsensusLaw {
  double kappa = 1.25;                          // control gain [1/s], > 0
  core::TimeNs horizon_ns = 2 * core::kNsPerS;  // T, > 0
  core::TimeNs sample_offset_ns = 0;            // s0 * h: first sample time, < period
  TopologyConfig topology;
  OnLossConfig on_loss;
  LateCommand late_command = LateCommand::kDrop;  // per-packet delays beyond the period
  core::TimeNs command_deadline_ns = 0;  // from the sampling instant; 0: none (drop: the period)
  double unstable_auc = 1.0;             // AUC above this [s] counts as unstable
  bool initial_centroid = false;         // x_C = centroid at t=0 instead of t=T
};

// The law on a fleet of `robots`, sampled every `period_ns`.
struct ConsensusConfig : ConsensusLaw {
  int robots = 80;                                     // N >= 2
  core::TimeNs period_ns = network::kDefaultPeriodNs;  // tau
};

// Validated config, shared read-only by every run.
// The checked config and what every period derives from it, shared read-only by every run.
class ConsensusModel {
 public:
  static core::Result<ConsensusModel> Make(const ConsensusConfig& config);
  const ConsensusConfig& config() const { return config_; }
  double horizon_s() const { return horizon_s_; }
  // Missed periods a held command survives (on_loss): infinite for hold, 0 for zero.
  double missed_limit() const { return missed_limit_; }

 private:
  ConsensusConfig config_;
  double horizon_s_ = 0.0;
  double missed_limit_ = 0.0;
};

// A robot's disagreement path as breakpoints (t, x - r); linear in between.
struct PathPoint {
  double t = 0.0;
  Point2 y;
};

struct RobotMetrics {
  double auc = 0.0;     // integral |delta|^2 / |delta(0)|^2 [s]; +inf if diverged
  double energy = 0.0;  // integral |u|^2 [m^2/s]
  double settling_time =
      std::numeric_limits<double>::quiet_NaN();  // NaN: not settled / not recorded
  double delta0_sq = 0.0;                        // |delta(0)|^2 [m^2]: J = auc * delta0_sq
  bool excluded = false;                         // |delta(0)| too small for a meaningful AUC
  bool unstable = false;                         // auc > unstable_auc or non-finite
};

struct RunMetrics {
  std::vector<RobotMetrics> robots;
  Point2 consensus_point;  // x_C
  std::int64_t loops = 0;  // robot-periods
  std::int64_t uplinks_lost = 0;
  std::int64_t commands_lost = 0;  // uplink arrived but the command did not
  // Per-packet delays (control/timed_loop.h): commands discarded as late, applied in a later
  // period, and discarded as older than the one applied.
  std::int64_t commands_late = 0, commands_applied_late = 0, commands_out_of_order = 0;
  bool diverged = false;  // positions became non-finite or exploded
  double diverged_at = std::numeric_limits<double>::quiet_NaN();  // [s]

  // Mean AUC over robots that are not excluded.
  double MeanAuc() const;
  // The fleet metric's two sums over every robot: sum_i J_i (infinite if the run diverged) and
  // sum_i |delta_i(0)|^2.
  struct FleetSums {
    double cost = 0.0, delta0_sq = 0.0;
  };
  FleetSums Fleet() const;
};

struct RunInputs {
  const std::vector<Point2>* initial = nullptr;    // N positions [m]
  const std::vector<Point2>* offsets = nullptr;    // formation offsets r_i (nullptr or empty: none)
  const std::vector<LoopParams>* loops = nullptr;  // one per robot, or one for all
};

// Per-robot QoC from its AUC (docs/model.md §6): (AUC_max - AUC) / AUC_max clipped to [0, 1];
// 0 when unstable (AUC above `unstable_auc`), not finite, or without a positive AUC_max.
double RobotQoc(double auc, double auc_max, double unstable_auc);

// One run of the stages in control/period.h; loop outcomes come from `rng`. `paths`, when given,
// receives every robot's breakpoints (and enables settling time).
RunMetrics SimulateRun(const ConsensusModel& model, const RunInputs& inputs, core::RandomLanes& rng,
                       std::vector<std::vector<PathPoint>>* paths = nullptr);

// The largest layout square [m]: a 1000 km side keeps every squared distance and integral far
// from overflow (a 1e300 m square made every AUC NaN).
inline constexpr double kMaxSquareSide = 1e6;

// N positions i.i.d. uniform in a side x side square centred on the origin.
std::vector<Point2> UniformSquareLayout(int robots, double side, core::RandomStream& rng);

// Last time |delta(t)| >= fraction * |delta(0)| along a recorded path (0 if never; NaN if it
// has not settled by the end).
double SettlingTime(const std::vector<PathPoint>& path, Point2 consensus_point, double fraction);

// The controller's fields (scene section controller; the flags of table, schedule and paper).
// N, tau and T belong to the fleet, the cell and the simulation.
template <typename A>
void ControllerFields(A& a, ConsensusLaw& c) {
  namespace f = core::fields;
  a.Field("kappa", c.kappa, f::Real(1e-9, 1e300), "consensus gain [1/s]");
  a.Field("topology", c.topology.kind, f::Choice(kTopologyNames, "topology"),
          "complete | ring | grid | random_geometric");
  a.Field("radius", c.topology.radius, f::Real(1e-6, 1e300),
          "random_geometric: link radius at t = 0 [m]");
  a.Field("on_loss", c.on_loss.mode, f::Choice(kOnLossNames, "loss policy"),
          "on a missed command: hold | zero | timeout");
  a.Field("timeout_periods", c.on_loss.timeout_periods, f::Int(0, 1'000'000),
          "timeout: missed periods a command is held");
  a.Field("late_command", c.late_command, f::Choice(kLateCommandNames, "late-command policy"),
          "per-packet delays: a command later than its period is dropped | apply_if_newer");
  a.Field("command_deadline", c.command_deadline_ns, f::Duration(),
          "per-packet delays: a command older than this from its sample is discarded (0: none)");
}

// Leaves that several field lists share (the scene, the table's, stability's, schedule's and the
// paper's flags), each declared once here with its one range.
template <typename A>
void LinkReliabilityFields(A& a, double& q_ul, double& q_dl) {
  namespace f = core::fields;
  a.Field("q_ul", q_ul, f::Real(0.0, 1.0), "uplink success probability");
  a.Field("q_dl", q_dl, f::Real(0.0, 1.0), "downlink success probability");
}
template <typename A>
void HorizonField(A& a, core::TimeNs& horizon_ns) {
  a.Field("horizon", horizon_ns, core::fields::Duration(),
          "T, of the runs (closed loop and QoC table alike)");
}
template <typename A>
void SeedField(A& a, std::uint64_t& seed) {
  a.Field("seed", seed, core::fields::Unsigned(),
          "base seed: layouts, headings, table points and packets derive from it");
}

}  // namespace qocsim::control
