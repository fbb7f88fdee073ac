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
//
// Covered: complete graph, identical robots, a deterministic delay, single-p and decomposed
// outcomes, on_loss hold and zero, x_C the final or the initial centroid. Fixed graphs (ring,
// grid) and per-robot loops take the dense form (control/dense_moments.h). Not covered
// (Monte-Carlo remains): timeout (the missed count is not linear), bursts, random per-period
// delays, random_geometric graphs averaged over layouts.
#include "control/consensus.h"
#include "core/result.h"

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

// The fleet AUC of `loop` for robots i.i.d. uniform in a `square_side` square (the table's
// layouts): the reduced recursion on the complete graph, the dense one on other fixed graphs.
// An error names the feature the exact method does not cover.
core::Result<ExactPoint> ExactFleetAuc(const ConsensusModel& model, const LoopParams& loop,
                                       double square_side);

// The mean-square spectral radius alone (for stability maps), complete graph.
core::Result<double> MeanSquareRadius(const ConsensusModel& model, const LoopParams& loop);

// Whether the exact method covers this model (the feature it does not cover, named, if not).
core::Status CheckExactCovers(const ConsensusConfig& config);

}  // namespace qocsim::control
