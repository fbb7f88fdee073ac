#pragma once
// The exact expectations of the consensus loop for any topology and per-robot loops (the dense
// form of control/moments.h).
//
// Per coordinate the fleet's state v (per robot: position, the edge's x_hat, the command in
// effect, the running integral of position, the position at t = 0) evolves as v' = A(o) v, where
// robot i's rows depend on its own loop outcome o_i and, through its command, on the outcomes of
// its neighbours' uplinks. The outcomes are independent across robots and periods, so
// Sigma = E[v v^T] (K N x K N) follows an exact recursion: means where two robots differ,
// own-outcome moments where they coincide (docs/model.md §7). One period costs O(N^2 d) for a
// graph of degree d, O(N^2) on the complete graph, and O(N d) where the rotation i -> i + 1
// maps the fleet onto itself (a ring of identical loops from i.i.d. starts: Sigma is then
// block-circulant and stepped as its first block row). A slot plan's per-robot delays and
// reliabilities are covered, and on_loss timeout by command slots (control/command_slots.h:
// K = W + 5 entries per robot); bursts are not (Monte-Carlo remains).
#include <vector>

#include "control/consensus.h"
#include "core/result.h"

namespace qocsim::control {

struct DenseExact {
  std::vector<double> cost;       // E[J_i], J_i = integral_0^T |delta_i|^2 dt [m^2 s]
  std::vector<double> delta0_sq;  // E[|delta_i(0)|^2] [m^2] (random when x_C is the final centroid)
  std::vector<double> energy;     // E[integral |u_i|^2 dt] [m^2/s]
  double fleet_auc = 0.0;         // sum_i E[J_i] / sum_i E[|delta_i(0)|^2] [s]
  bool diverged = false;          // the disagreement grew past 1e12 of its start, or non-finite
};

// Given a layout: exact expectations over the loop outcomes only. `loops` has one entry for all
// robots or one per robot; `offsets` (may be null or empty) are formation offsets r_i.
core::Result<DenseExact> ExactForLayout(const ConsensusModel& model,
                                        const std::vector<LoopParams>& loops,
                                        const std::vector<Point2>& initial,
                                        const std::vector<Point2>* offsets = nullptr);

// Averaged over i.i.d. uniform layouts in a side x side square as well (the table's layouts):
// exact for graphs that do not depend on the layout (not random_geometric).
core::Result<DenseExact> ExactForUniformSquare(const ConsensusModel& model,
                                               const std::vector<LoopParams>& loops, double side);

}  // namespace qocsim::control
