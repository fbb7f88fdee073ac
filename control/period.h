#pragma once
// One control period, written once (docs/model.md §4-§6). A run is a constant ConsensusModel and
// a mutable RunState; every period runs these stages in this order:
//   1. DrawOutcomes     one uniform per robot decides its loop: uplink arrived, command delivered
//   2. ReceiveUplinks   the edge refreshes x_hat_i where the uplink arrived
//   3. ComputeCommands  u_i = kappa * sum_{z in N(i)} (x_hat_z - x_hat_i)
//   4. move             the held command until the new one takes effect, SwitchCommand, the new one
//   5. CheckDivergence
// and FinishRun turns the integrals into metrics. The Monte-Carlo kernel (SimulateRun) moves
// eight robots at a time with MovePeriod; the closed loop in sim/ moves them robot by robot
// (MoveRobot) or steps physics and calls SwitchCommand when a command arrives. Both run the same
// functions, so the ideal closed loop gives the kernel's numbers to the bit.
#include <cstdint>
#include <limits>
#include <vector>

#include "control/consensus.h"
#include "control/topology.h"
#include "core/random.h"

namespace qocsim::control {

// Per-robot state of one run, structure-of-arrays padded to whole 8-lane vectors. Padding robots
// sit at 0 with no command and never receive one, so they add exact zeros to every sum.
struct RunState {
  // The run's start: positions relative to centred formation offsets, shifted by their initial
  // centroid (small numbers keep the final AUC subtraction exact to rounding); the edge knows
  // the start layout; robots at rest.
  RunState(const ConsensusModel& model, const RunInputs& inputs);

  // Constants of the run.
  int n = 0, padded = 0;
  double kappa = 0.0;
  double missed_limit = 0.0;  // missed periods a held command survives (infinite: hold)
  bool lossless = true;       // every loop succeeds: no draws needed
  Graph graph;
  Point2 shift;                // initial centroid of x - r, subtracted from every position
  std::vector<Point2> offset;  // centred formation offsets r_i - mean(r) (zeros: rendezvous)
  std::vector<double> y0x, y0y;
  double spread2 = 0.0;      // initial mean |y|^2
  double divergence2 = 0.0;  // sum |y|^2 beyond this is divergence

  // Per robot, padded.
  std::vector<double> yx, yy;                // x - r - shift [m]
  std::vector<double> hx, hy;                // x_hat - r - shift at the edge
  std::vector<double> ux, uy;                // command computed this period [m/s]
  std::vector<double> cx, cy;                // command in effect
  std::vector<double> s2, s1x, s1y, energy;  // integral |y|^2, integral y, integral |u|^2
  std::vector<double> delay, q_ul, p;        // loop parameters: d_e2e [s], probabilities
  std::vector<double> active;                // 1 for a robot, 0 for padding
  std::vector<double> uniform;               // this period's draw per robot
  std::vector<double> ul_ok, delivered;      // 1 or 0
  std::vector<double> missed;                // consecutive missed commands (exact integers)

  // Counters and verdicts.
  std::int64_t loops = 0, uplinks_lost = 0, commands_lost = 0;
  bool diverged = false;
  double diverged_at = std::numeric_limits<double>::quiet_NaN();  // [s]
  const char* diverged_reason = "";
  Point2 centre;  // x_C - shift, set by FinishRun

  // World position of robot i's controlled point for run coordinates (y_x, y_y).
  Point2 World(int i, double y_x, double y_y) const {
    return {y_x + offset[i].x + shift.x, y_y + offset[i].y + shift.y};
  }
};

// 1. This period's uniforms (lossless loops skip the draws: u = 0 always succeeds).
void DrawOutcomes(RunState& s, core::RandomLanes& rng);

// 2. Loop outcomes from the uniforms (u < p: delivered; p <= u < q_ul: uplink only; else uplink
// lost); the edge refreshes what arrived. Returns sum x_hat for the complete graph.
struct EdgeSums {
  double hx = 0.0, hy = 0.0;
};
EdgeSums ReceiveUplinks(RunState& s);

// 3. Every robot's new command into ux, uy.
void ComputeCommands(RunState& s, EdgeSums sums);

// The switch when a period's command takes effect: a delivered command replaces the held one; a
// miss counts, and past `limit` missed periods the robot stops (on_loss). For scalars (robot by
// robot) and 8-lane vectors alike.
template <typename T, typename Mask>
inline void SwitchCommand(Mask got, T limit, T new_x, T new_y, T& missed, T& cx, T& cy) {
  const T zero{};
  missed = got ? zero : missed + 1.0;
  const auto stop = missed > limit;  // never when got: limits are >= 0
  cx = stop ? zero : (got ? new_x : cx);
  cy = stop ? zero : (got ? new_y : cy);
}
inline void SwitchCommand(RunState& s, int i) {
  SwitchCommand(s.delivered[i] != 0.0, s.missed_limit, s.ux[i], s.uy[i], s.missed[i], s.cx[i],
                s.cy[i]);
}

// 4. Exact motion of every ideal robot over one period of length `len` [s]; returns sum |y|^2.
double MovePeriod(RunState& s, double len);

// The same for robot i alone, returning its two straight segments (for paths and frames).
struct RobotSegments {
  Point2 start, v_before, v_after;  // run coordinates [m], [m/s]
  double switch_at = 0.0;           // when the new command took effect, from the period start [s]
};
RobotSegments MoveRobot(RunState& s, int i, double len);

// Robots at rest for `len` [s] (before the first sample).
void Rest(RunState& s, double len);

// sum |y|^2 over the robots.
double SquaredNorm(const RunState& s);

// 5. Divergence (also NaN): positions beyond 1e6 initial spreads. Records when and why.
bool CheckDivergence(RunState& s, double norm2, double t_end);

// Metrics against the consensus point (the final centroid, or the initial one when configured).
RunMetrics FinishRun(const ConsensusModel& model, RunState& s);

}  // namespace qocsim::control
