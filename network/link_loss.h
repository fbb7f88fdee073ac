#pragma once
// Packet loss on one link direction. network/ produces the outcome of a packet from a random
// stream it is given; it knows nothing of who sends what.
//  - Bernoulli: each packet arrives with probability q (the paper's 0.99 per direction).
//  - Gilbert-Elliott: a two-state Markov channel (good/bad) with a loss probability per state,
//    for bursts of losses.
//  - SINR -> block error of a transport block at an MCS: a logistic curve in dB through the MCS's
//    10% threshold.
#include "core/random.h"
#include "core/result.h"
#include "network/nr_tables.h"

namespace qocsim::network {

struct GilbertElliottConfig {
  double p_good_to_bad = 0.01;  // per packet
  double p_bad_to_good = 0.5;   // per packet; the mean stay in the bad state is 1 / p_bad_to_good
  double loss_good = 0.0;
  double loss_bad = 1.0;

  // The channel with long-run loss rate `loss` whose loss bursts last `mean_burst` packets on
  // average (loss_good = 0, loss_bad = 1). Needs 0 < loss < 1, mean_burst >= 1.
  static core::Result<GilbertElliottConfig> FromLossAndBurst(double loss, double mean_burst);
};

core::Status Validate(const GilbertElliottConfig& config);
// Stationary probability of the bad state: p_gb / (p_gb + p_bg).
double BadStateProbability(const GilbertElliottConfig& config);
// Long-run loss rate: pi_g * loss_good + pi_b * loss_bad.
double LongRunLoss(const GilbertElliottConfig& config);

// The channel's state; one per link.
struct GilbertElliottState {
  bool bad = false;
};

// Moves the channel one packet on and says whether that packet was lost.
bool GilbertElliottLost(const GilbertElliottConfig& config, GilbertElliottState& state,
                        core::RandomStream& rng);

// Logistic slope of block error vs SINR: log-odds per dB. Fit to the 5G-LENA EESM curve of
// MCS 7, Table 1 (3.95 dB -> 0.529, 4.14 -> 0.136, 4.33 -> 0.0114; docs/model.md §12): the local
// slopes are 10.3 and 13.8 per dB.
inline constexpr double kBlerLogOddsPerDb = 12.0;

// The SINR [dB] at which a transport block at this MCS fails 10% of the time. Known for Table 1
// MCS 0..15 (5G-LENA EESM curves); an error elsewhere.
core::Result<double> BlerThresholdDb(McsTable table, int mcs);
// Block error probability at `sinr_db`: 1 / (1 + 9 exp(k (sinr - threshold))).
core::Result<double> BlockErrorRate(McsTable table, int mcs, double sinr_db);
// The highest MCS whose block error at `sinr_db` is at most `target` (e.g. 0.1); an error when
// even MCS 0 misses it.
core::Result<int> HighestMcsFor(McsTable table, double sinr_db, double target);

}  // namespace qocsim::network
