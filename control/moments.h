#pragma once
// The exact expected fleet AUC of the consensus loop, by second-moment recursion (no sampling).
//
// The loop of docs/model.md §4-§5 is linear in the state with random coefficients that depend only
// on each robot's own loop outcome, independent across robots and periods. So the second moments
// of the state evolve by an exact recursion, and every quadratic quantity (integral |delta_i|^2,
// the final centroid's spread, the control energy) has an exact expectation. On the complete
// graph with identical robots and i.i.d. initial positions the robots are exchangeable: per
// coordinate, the state of robot i is v_i = (y, x_hat, command, integral of y, y(0)), and the
// recursion carries D = E[v_i v_i^T] and O = E[v_i v_j^T] (i != j): 30 numbers whatever N.
// on_loss timeout W splits the command into W + 1 slots by the periods it has missed in a row
// (a miss moves it on one slot, the last one expires): the coefficients stay the robot's own
// period's, and D and O grow to (W + 5)^2 entries each.
//
// Covered: complete graph, identical robots, a deterministic delay, single-p and decomposed
// outcomes, on_loss hold, zero and timeout (up to kMaxExactTimeoutPeriods), x_C the final or the
// initial centroid, and per-packet random delays of a measured link where a command takes effect
// within its own period or never (the switch instant is random: a period's map is cubic in it,
// so a two-point rule with its first three moments is exact). Fixed graphs (ring, grid) and
// per-robot loops take the dense form (control/dense_moments.h, hold and zero); apply_if_newer
// within two periods the modal form (control/late_moments.h). Not covered (Monte-Carlo
// remains): commands two or more periods late, which would need conditions on more robots, and
// Gilbert-Elliott bursts, which need the joint state of the fleet (docs/model.md §7);
// random_geometric graphs averaged over layouts.
#include <functional>
#include <vector>

#include "control/consensus.h"
#include "control/timed_loop.h"
#include "core/result.h"
#include "network/delay_sum.h"

namespace qocsim::control {

struct ExactPoint {
  // E[sum_i J_i] / E[sum_i |delta_i(0)|^2] [s], J_i = integral_0^T |delta_i|^2 dt: the fleet AUC.
  double fleet_auc = 0.0;
  double energy_mean = 0.0;  // E[integral |u_i|^2] per robot [m^2/s]
  // Mean-square spectral radius per period of the disagreement: stable iff < 1 (the common
  // position of the fleet, which never changes, is left out). NaN off the complete graph.
  double ms_radius = 0.0;
  bool diverged = false;  // the moments grew past 1e12 initial spreads or became non-finite
};

// One robot's loop in one period as the exact engine sees it: the uplink arrives with probability
// q_ul; the new command takes effect at an instant from the sample that may be random, or never. A
// fixed loop (a slot plan's delay d) takes effect at d; a measured one (per-packet UL + D_back +
// DL, docs/model.md §4b) when its packets arrive.
struct SwitchNode {
  double prob, at;  // at [s] from the sample
};
struct LoopLaw {
  double q_ul = 1.0;
  double late = 0.0;  // P(the command arrives after its deadline and is discarded)
  // When a period without a new command switches (to no command, on_loss zero) [s]: a fixed
  // loop's delay; the period's end for per-packet delays (the closed loop's rule).
  double miss_at = 0.0;
  // For a period of length len: instants and probabilities with the moments, up to the third,
  // of the instant the new command takes effect (clipped to len). The probabilities sum to
  // P(the command takes effect), whatever len.
  std::function<std::vector<SwitchNode>(double len)> instants;
};
LoopLaw FixedLoopLaw(const LoopParams& loop);
// The two-point Gauss rule of a measure on [0, len] given its moments E[t^r 1{...}], r = 0..3:
// exact for cubic polynomials of the instant (one point where the measure is an atom).
std::vector<SwitchNode> TwoPointRule(const network::PartialMoments& m, double len);
// The measured link under the controller's late policy, exactly (partial moments of the sum of
// its three laws): covered where every command takes effect within its own period or never
// (late_command drop, or a command_deadline of at most the period, or a link that is never
// later than the period) and the laws are empirical or constant.
core::Result<LoopLaw> MeasuredLoopLaw(const ConsensusConfig& config, const MeasuredLink& link);
// Entries per robot and coordinate in the exact forms' state: 5, and W + 5 under on_loss
// timeout W (a command slot per held period).
int ExactStateEntries(const ConsensusConfig& config);
// The latest a command takes effect after its sample: the command_deadline (under drop at most
// the period), never past the loop's longest delay [s].
double CommandDeadline(const ConsensusConfig& config, double longest_loop);
// Whether MeasuredLoopLaw covers the link, without building the law; the refusal is its own.
core::Status MeasuredLoopCovers(const ConsensusConfig& config, const MeasuredLink& link);
// The link's three laws as pieces (uplink, backhaul, downlink), or the error that names the one
// that is not a law of pieces.
core::Result<std::vector<std::vector<network::UniformPiece>>> LoopPieces(const MeasuredLink& link);

// The fleet AUC of `loop` for robots i.i.d. uniform in a `square_side` square (the table's
// layouts): the reduced recursion on the complete graph, the dense one on other fixed graphs.
// An error names the feature the exact method does not cover.
core::Result<ExactPoint> ExactFleetAuc(const ConsensusModel& model, const LoopParams& loop,
                                       double square_side);
// The same for any loop law, on the complete graph.
core::Result<ExactPoint> ExactFleetAuc(const ConsensusModel& model, const LoopLaw& law,
                                       double square_side);

// The mean-square spectral radius alone (for stability maps), complete graph.
core::Result<double> MeanSquareRadius(const ConsensusModel& model, const LoopParams& loop);
core::Result<double> MeanSquareRadius(const ConsensusModel& model, const LoopLaw& law);

// The fleet AUC from the final moments, per coordinate: a robot's E[integral y^2] (s2) and
// E[y(0)^2], and for the robot itself (own) and another one (pair) their products with the
// consensus point's coordinate m of that robot (y at T, or y(0) for the initial centroid):
// sum_i J_i = sum_i integral y_i^2 - 2 m . sum_i I_i + N T m^2.
struct FinalMoments {
  double with_i, with_y0, with_m;  // E[m I], E[m y(0)], E[m m']
};
double FleetAucOf(double n, double horizon, double s2, double y0y0, const FinalMoments& own,
                  const FinalMoments& pair);

// The longest on_loss timeout the reduced form is compiled for (a command slot per period).
inline constexpr int kMaxExactTimeoutPeriods = 8;

// Whether the exact method covers this model (the feature it does not cover, named, if not).
core::Status CheckExactCovers(const ConsensusConfig& config);
// on_loss timeout holding a command for more than `periods` missed periods: an error naming
// timeout_periods, with `beyond` saying what then applies.
core::Status CheckTimeoutAtMost(const ConsensusConfig& config, int periods, const char* beyond);
// The reduced forms' graph: an error naming `what` and the topology off the complete graph.
core::Status CheckCompleteGraph(const ConsensusConfig& config, const char* what);

}  // namespace qocsim::control
