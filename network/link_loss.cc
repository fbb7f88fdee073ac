#include "network/link_loss.h"

#include <fmt/format.h>

#include <array>
#include <cmath>

namespace qocsim::network {
namespace {

using core::AtKey;
using core::BadInput;

// 10% block-error SINR [dB] of Table 1 MCS 0..15 (5G-LENA EESM curves).
constexpr std::array<double, 16> kThresholdsTable1{-0.77, -0.39, 0.44, 1.38, 2.03, 3.38,
                                                   3.6,   4.33,  5.05, 5.92, 6.45, 6.96,
                                                   7.81,  8.61,  9.47, 10.74};

}  // namespace

core::Result<GilbertElliottConfig> GilbertElliottConfig::FromLossAndBurst(double loss,
                                                                          double mean_burst) {
  if (!(loss > 0.0 && loss < 1.0)) {
    return BadInput(fmt::format("must be in (0, 1), got {}", loss), AtKey("loss"));
  }
  if (!(mean_burst >= 1.0)) {
    return BadInput(fmt::format("must be >= 1 packet, got {}", mean_burst), AtKey("mean_burst"));
  }
  GilbertElliottConfig c;
  c.p_bad_to_good = 1.0 / mean_burst;
  c.p_good_to_bad = loss * c.p_bad_to_good / (1.0 - loss);
  if (c.p_good_to_bad > 1.0) {
    return BadInput(
        fmt::format("a loss of {} needs a mean burst of at least {:.4g} packets, got {}", loss,
                    loss / (1.0 - loss), mean_burst),
        AtKey("mean_burst"));
  }
  c.loss_good = 0.0;
  c.loss_bad = 1.0;
  return c;
}

core::Status Validate(const GilbertElliottConfig& c) {
  for (auto [v, name] :
       {std::pair{c.p_good_to_bad, "p_good_to_bad"}, std::pair{c.p_bad_to_good, "p_bad_to_good"},
        std::pair{c.loss_good, "loss_good"}, std::pair{c.loss_bad, "loss_bad"}}) {
    if (!(v >= 0.0 && v <= 1.0))
      return BadInput(fmt::format("must be in [0, 1], got {}", v), AtKey(name));
  }
  if (c.p_good_to_bad + c.p_bad_to_good <= 0.0) {
    return BadInput("the channel never changes state; one of the transitions must be > 0",
                    AtKey("p_good_to_bad"));
  }
  return core::Ok{};
}

double BadStateProbability(const GilbertElliottConfig& c) {
  return c.p_good_to_bad / (c.p_good_to_bad + c.p_bad_to_good);
}

double LongRunLoss(const GilbertElliottConfig& c) {
  const double bad = BadStateProbability(c);
  return (1.0 - bad) * c.loss_good + bad * c.loss_bad;
}

bool GilbertElliottLost(const GilbertElliottConfig& c, GilbertElliottState& s,
                        core::RandomStream& rng) {
  const double switch_p = s.bad ? c.p_bad_to_good : c.p_good_to_bad;
  if (rng.Uniform() < switch_p) s.bad = !s.bad;
  return rng.Uniform() < (s.bad ? c.loss_bad : c.loss_good);
}

core::Result<double> BlerThresholdDb(McsTable table, int mcs) {
  QOCSIM_TRY(LookupMcs(table, mcs));
  if (table != McsTable::kQam64 || mcs >= static_cast<int>(kThresholdsTable1.size())) {
    return BadInput(fmt::format("no block-error curve for MCS {} of table {}: thresholds are known "
                                "for table 1 MCS 0..15",
                                mcs, static_cast<int>(table)),
                    AtKey("mcs"));
  }
  return kThresholdsTable1[mcs];
}

core::Result<double> BlockErrorRate(McsTable table, int mcs, double sinr_db) {
  auto threshold = BlerThresholdDb(table, mcs);
  if (!threshold.ok()) return threshold.error();
  if (!std::isfinite(sinr_db)) return BadInput("must be finite", AtKey("sinr_db"));
  return 1.0 / (1.0 + 9.0 * std::exp(kBlerLogOddsPerDb * (sinr_db - *threshold)));
}

core::Result<int> HighestMcsFor(McsTable table, double sinr_db, double target) {
  if (!(target > 0.0 && target < 1.0)) {
    return BadInput(fmt::format("must be in (0, 1), got {}", target), AtKey("target_bler"));
  }
  int best = -1;
  for (int m = 0; m < static_cast<int>(kThresholdsTable1.size()); ++m) {
    auto bler = BlockErrorRate(table, m, sinr_db);
    if (!bler.ok()) return bler.error();
    if (*bler <= target) best = m;
  }
  if (best < 0) {
    return BadInput(
        fmt::format("{} dB is too low: even MCS 0 fails more than {} of blocks", sinr_db, target),
        AtKey("sinr_db"));
  }
  return best;
}

}  // namespace qocsim::network
