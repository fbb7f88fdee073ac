#pragma once
// Loops whose delay is drawn per packet (docs/model.md §4b): a measured radio link (uplink,
// D_back and downlink each from its own law) or a packet trace replayed. The loop of robot i in
// period k takes UL + D_back + DL from the sampling instant t_k, which may exceed the period:
// a command then arrives in a later period. `late_command` says what happens to it:
//   drop            a command whose loop exceeds the period (or the deadline) is discarded;
//   apply_if_newer  it is applied when it arrives, within the deadline if one is set.
// Either way a command older than the one the robot applies is discarded (out of order), and a
// period in which no command took effect is a missed period for on_loss, counted at its end.
// The edge computes robot i's command of period k from the period-k positions that reached it
// (a lumped loop delay, as in the paper's QoC table), with the stages of control/period.h.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "control/consensus.h"
#include "control/period.h"
#include "core/random.h"
#include "core/result.h"
#include "network/delay_law.h"

namespace qocsim::control {

// One loop's packets in one period, times from the sampling instant.
struct PacketFate {
  bool ul_ok = true;
  core::TimeNs ul_ns = 0;    // uplink delay: sample to the edge
  core::TimeNs back_ns = 0;  // backhaul + compute: the edge's command leaves after this
  bool dl_ok = true;
  core::TimeNs dl_ns = 0;  // downlink delay
  core::TimeNs loop_ns() const { return ul_ns + back_ns + dl_ns; }
  bool delivered() const { return ul_ok && dl_ok; }
};

// What became of a command (the trace's `command` column).
enum class CommandFate {
  kUplinkLost,    // no command: the edge did not get the sample
  kDownlinkLost,  // the command was lost on the downlink
  kLate,          // discarded: arrived after its period (drop) or its deadline
  kOutOfOrder,    // discarded: a newer command was already applied
  kApplied,       // applied in the period it was computed in
  kAppliedLate,   // applied in a later period (apply_if_newer)
  kInFlight,      // still travelling at the horizon
};
const char* ToString(CommandFate fate);
core::Result<CommandFate> ParseCommandFate(const std::string& text);

// The measured link: its three delay laws and its loss probabilities. Immutable, shared.
struct MeasuredLink {
  std::shared_ptr<const network::DelayLaw> uplink, backhaul, downlink;
  double q_ul = 1.0, q_dl = 1.0;  // per-packet success on each direction
};

// Where the packets' fates come from: drawn from the laws, or read from a trace.
class PacketSource {
 public:
  virtual ~PacketSource() = default;
  // Every robot's fate in period k, in robot order; called for k = 0, 1, ... in turn.
  virtual core::Status Draw(std::int64_t period, std::vector<PacketFate>& fates) = 0;
};

// Draws from the laws: five uniforms per robot per period (UL loss, UL delay, D_back, DL loss,
// DL delay), by inversion, from the eight lanes of `rng`. Delays are rounded to the nanosecond.
class LawPacketSource final : public PacketSource {
 public:
  LawPacketSource(const MeasuredLink& link, core::RandomLanes& rng) : link_(link), rng_(rng) {}
  core::Status Draw(std::int64_t period, std::vector<PacketFate>& fates) override;

 private:
  const MeasuredLink& link_;
  core::RandomLanes& rng_;
  std::vector<double> u_;
};

// One loop's history, for the trace.
struct LoopRecord {
  int robot = 0;
  std::int64_t period = 0;
  core::TimeNs t_sample_ns = 0;
  PacketFate fate;
  CommandFate command = CommandFate::kApplied;
};

// Counts of what became of the commands, per robot.
struct CommandCounts {
  long applied = 0, applied_late = 0, late = 0, out_of_order = 0;
};

// The commands on their way to each robot, applied at their arrival.
class TimedLoops {
 public:
  TimedLoops(const ConsensusConfig& config, int robots, bool keep_records);

  // Period k (sampled at t_k): the edge receives the uplinks that arrived and computes; each
  // delivered command is sent or, if it will be too late, discarded.
  EdgeSums Receive(RunState& s, const std::vector<PacketFate>& fates);
  void Send(const RunState& s, std::int64_t k, core::TimeNs t_k_ns,
            const std::vector<PacketFate>& fates);
  // The earliest arrival pending for robot i (INT64_MAX: none).
  core::TimeNs NextArrival(int i) const;
  // Applies robot i's commands arriving at or before t_ns, in arrival order.
  void ApplyDue(RunState& s, int i, core::TimeNs t_ns);
  // The end of period k: a robot that took no command in it missed it (on_loss).
  void EndPeriod(RunState& s);
  // Commands still on their way at the horizon.
  void Finish();

  const std::vector<CommandCounts>& counts() const { return counts_; }
  const std::vector<LoopRecord>& records() const { return records_; }

 private:
  struct Pending {
    core::TimeNs arrival_ns;
    std::int64_t period;
    double ux, uy;
    std::size_t record;
  };
  void SetFate(std::size_t record, CommandFate fate);

  core::TimeNs period_ns_, deadline_ns_;
  LateCommand late_;
  std::int64_t current_period_ = 0;
  std::vector<std::vector<Pending>> pending_;
  std::vector<std::int64_t> applied_period_;  // the newest command applied (-1: none)
  std::vector<char> took_command_;            // in the current period
  std::vector<CommandCounts> counts_;
  bool keep_records_;
  std::vector<LoopRecord> records_;
};

// Robot i over [t_ns, t_ns + len_ns) with exact motion, applying its arrivals: the straight
// pieces it moved along (start time from t_ns [s], velocity), appended to `pieces` if given.
struct Piece {
  double start = 0.0;
  Point2 v;
};
void MoveTimedRobot(RunState& s, TimedLoops& loops, int i, core::TimeNs t_ns, core::TimeNs len_ns,
                    std::vector<Piece>* pieces = nullptr);

// One Monte-Carlo run over the measured link (the timed counterpart of SimulateRun): the same
// numbers as sim/'s closed loop with ideal robots for the same stream.
RunMetrics SimulateTimedRun(const ConsensusModel& model, const RunInputs& inputs,
                            const MeasuredLink& link, core::RandomLanes& rng);

}  // namespace qocsim::control
