#pragma once
// The on-board safety layer of an AGV (docs/model.md §9b): it runs on the robot with its own
// sensing (the true footprints of the robots within sensor range, sampled every scan period), so
// the network's delay does not apply to it. Its input is the edge's consensus command for the
// controlled point; its output, the command the drive shaper follows.
//   fields:  a safety laser scanner's protective and warning fields ahead of the body in its
//            direction of travel, against the neighbours' bodies and, for a moving neighbour,
//            its own protective field (the space it may take before it stops: two robots
//            crossing or meeting head-on both stop before their paths meet). The protective field
//            is the stopping distance at the current speed plus a margin, S(v) = v (T_scan +
//            T_react) + v^2 / (2 a_max) + margin; a neighbour in it stops the robot T_react after
//            the scan (translation only: turning in place stays allowed while the disc the body
//            sweeps is clear), and it restarts once the field at the restart speed has been clear
//            for a dwell time. A neighbour in the warning field (the protective one plus
//            warning_extra) slows it to slow_speed.
//   barrier: a safety filter on the controlled point (the look-ahead point, x' = u): the
//            command closest to the consensus one subject to, for every neighbour j in range,
//            -2 (P_i - P_j) . u <= gain h_ij / 2 with h_ij = |P_i - P_j|^2 - D^2, each robot
//            taking half of the pair's constraint (as the Robotarium's barrier certificates on
//            the same look-ahead map); h is taken as max(h, 0) (a pair spawned inside D may not
//            close in), and a neighbour sensed moving away adds its own opening rate
//            max(0, -2 (P_i - P_j) . v_j) to the bound, so u = 0 is always feasible and a robot
//            following another is not slowed as if it stood still. D = body diagonal + 2 lookahead
//            + margin, so bodies do not touch at any headings while h >= 0. The 2-D quadratic
//            program is solved exactly.
// Deadlocks: a robot held (stopped, or its command cut below a quarter) for deadlock_time while
// the consensus still moves it is deadlocked, and resolved by a rule:
//   barrier: a right-hand detour, its consensus command turned clockwise by detour_angle for
//            detour_time, so two robots facing each other pass on their right;
//   fields:  right of way by robot index: a deadlocked robot with a held neighbour of lower
//            index in sensor range yields, backing away along its heading at slow_speed for
//            detour_time; the one with right of way waits for its field to clear.
// A deadlock that persists is resolved again every deadlock_time.
#include <vector>

#include "agv/fleet.h"
#include "core/enum_names.h"
#include "core/rectangle.h"

namespace qocsim::agv {

enum class SafetyMode { kOff, kFields, kBarrier };
inline constexpr core::EnumName<SafetyMode> kSafetyModeNames[] = {
    {SafetyMode::kOff, "off"}, {SafetyMode::kFields, "fields"}, {SafetyMode::kBarrier, "barrier"}};

// Defaults after a MiR100-class AGV with SICK microScan3-class safety laser scanners (scan
// cycle 40 ms, response time about 0.1 s with the drive's reaction; docs/model.md §9b).
struct SafetyParams {
  SafetyMode mode = SafetyMode::kOff;
  double sensor_range = 5.0;   // neighbours sensed within this distance of the body centre [m]
  double scan_period = 0.04;   // [s]
  double reaction_time = 0.1;  // from a scan to the drive's reaction [s]
  double margin = 0.1;         // protective field beyond the stopping distance; barrier gap [m]
  double warning_extra = 1.0;  // warning field beyond the protective one [m]
  double slow_speed = 0.3;     // speed within a warning field and at restart [m/s]
  double dwell = 0.5;          // protective field clear this long before a restart [s]
  double barrier_gain = 2.0;   // [1/s]
  double deadlock_time = 3.0;  // held this long while commanded to move: deadlocked [s]
  double detour_angle = 1.0;   // clockwise turn of the command in a detour [rad]
  double detour_time = 2.0;    // [s]
};

// What the layer does to a robot now, for frames and counts (ordered by severity).
enum class SafetyState : char { kFree = 0, kSlowed = 1, kStopped = 2, kDeadlocked = 3 };

struct SafetyStats {
  double slowed_s = 0;      // time slowed (warning field) or with the command changed [s]
  double stopped_s = 0;     // time held: stopped, or the command cut below a quarter [s]
  long interventions = 0;   // times the layer started to act (free -> slowed or stopped)
  long deadlocks = 0;       // deadlocks detected
  double deadlocked_s = 0;  // time held beyond deadlock_time [s]
};

// A robot's body as the layer senses it.
struct SensedBody {
  core::Point2 point;  // the controlled (look-ahead) point
  double yaw = 0.0;
  double forward = 0.0;  // forward speed [m/s]
  double yaw_rate = 0.0;
};

class SafetyLayer {
 public:
  SafetyLayer(const SafetyParams& safety, const AgvParams& agv, int robots);
  // One physics step at time t [s] (the step's start): turns the consensus commands u into the
  // commands the drives follow, in place.
  void Filter(double t, double dt, const std::vector<SensedBody>& bodies,
              std::vector<core::Point2>& u);
  SafetyState state(int i) const { return robots_[i].state; }
  const SafetyStats& stats(int i) const { return robots_[i].stats; }
  // Robots held beyond deadlock_time now.
  int deadlocked() const;

  // The protective field's length beyond the body at forward speed |v| [m].
  double StoppingDistance(double speed) const;
  // The barrier's least distance between controlled points [m].
  double BarrierDistance() const { return barrier_distance_; }

 private:
  struct Robot {
    SafetyState state = SafetyState::kFree;
    bool stopped = false;      // fields: the protective stop holds
    double stop_at = -1;       // fields: when the pending stop takes effect [s] (< 0: none)
    double clear_since = -1;   // fields: the restart field clear since [s]
    bool slowed = false;       // fields: a neighbour in the warning field
    bool may_turn = true;      // fields, stopped: the disc the body sweeps is clear
    double dir = 1;            // fields: the direction of travel asked for (+1 forward)
    bool turn_wanted = false;  // fields: the command turns the body
    double held_since = -1;    // held continuously since [s]
    double detour_until = -1;
    bool counted = false;         // this hold's deadlock was counted
    std::vector<core::Point2> a;  // barrier: the constraints a . u <= b from the last scan
    std::vector<double> b;
    SafetyStats stats;
  };
  void Scan(double t, const std::vector<SensedBody>& bodies);
  void ScanFields(int i, double t, const std::vector<SensedBody>& bodies,
                  const std::vector<int>& near);
  core::Point2 ApplyFields(int i, const SensedBody& body, core::Point2 u) const;
  // Whether a neighbour's footprint meets the field of length `length` ahead of body i
  // (direction `dir`: +1 forward, -1 backward), or, turning, the disc its body sweeps.
  // The field of `length` ahead of the body in direction dir (+1 forward, -1 backward).
  core::Rectangle Field(const SensedBody& body, double dir, double length) const;
  bool FieldOccupied(const SensedBody& body, double dir, double length, bool turning,
                     const std::vector<SensedBody>& bodies, const std::vector<int>& near) const;
  bool Yields(int i) const;  // fields: a held neighbour of lower index is in range
  void Account(int i, double t, double dt, core::Point2 nominal, core::Point2 out);

  SafetyParams p_;
  AgvParams agv_;
  double barrier_distance_, sweep_radius_;
  double next_scan_ = 0;
  std::vector<Robot> robots_;
  std::vector<core::Rectangle> protective_;  // fields: each robot's at the last scan
  std::vector<char> moving_;
  std::vector<std::vector<int>> near_;  // each robot's neighbours in range at the last scan
};

// The least gap between bodies over footprints `rects`: per robot, updated (lowered) in `least`;
// pairs farther apart than `cap` are not measured.
void LowerLeastGaps(const std::vector<core::Rectangle>& rects, double cap,
                    std::vector<double>& least);

// The command closest to u with a_k . x <= b_k for every k (2-D, exact: the unconstrained
// point, the projections on each constraint line and the intersections of each pair; the
// feasible one nearest u). No feasible point: (0, 0).
core::Point2 ClosestFeasible(core::Point2 u, const std::vector<core::Point2>& a,
                             const std::vector<double>& b);

}  // namespace qocsim::agv
