#include "network/link_loss.h"

#include <gtest/gtest.h>

#include <cmath>

namespace qocsim::network {
namespace {

TEST(GilbertElliott, LongRunLossAndBurstLengthMatchTheClosedForms) {
  const auto c = GilbertElliottConfig::FromLossAndBurst(0.05, 4.0);
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(LongRunLoss(*c), 0.05, 1e-15);
  EXPECT_NEAR(1.0 / c->p_bad_to_good, 4.0, 1e-15);
  GilbertElliottState s;
  core::RandomStream rng(3, {});
  const int n = 1'000'000;
  long lost = 0, bursts = 0;
  bool previous = false;
  for (int i = 0; i < n; ++i) {
    const bool l = GilbertElliottLost(*c, s, rng);
    lost += l;
    bursts += l && !previous;
    previous = l;
  }
  const double rate = static_cast<double>(lost) / n;
  // Bursts are geometric with mean 4: the loss count has variance about n pi (1 + 2 * 3).
  EXPECT_NEAR(rate, 0.05, 4 * std::sqrt(0.05 * 7 / n));
  const double mean_burst = static_cast<double>(lost) / bursts;
  // ~12,500 bursts of geometric length (sd ~3.5): standard error ~0.03.
  EXPECT_NEAR(mean_burst, 4.0, 0.15);
}

TEST(GilbertElliott, GeneralStatesAndValidation) {
  GilbertElliottConfig c{0.1, 0.3, 0.02, 0.5};
  EXPECT_NEAR(BadStateProbability(c), 0.25, 1e-15);
  EXPECT_NEAR(LongRunLoss(c), 0.75 * 0.02 + 0.25 * 0.5, 1e-15);
  EXPECT_TRUE(Validate(c).ok());
  c.loss_bad = 1.5;
  EXPECT_EQ(Validate(c).error().where, "loss_bad");
  EXPECT_EQ(GilbertElliottConfig::FromLossAndBurst(0.0, 2).error().where, "loss");
  EXPECT_EQ(GilbertElliottConfig::FromLossAndBurst(0.1, 0.5).error().where, "mean_burst");
}

TEST(BlockError, TenPercentAtTheThresholdAndMonotone) {
  EXPECT_NEAR(*BlockErrorRate(McsTable::kQam64, 7, 4.33), 0.1, 1e-15);
  EXPECT_NEAR(*BlerThresholdDb(McsTable::kQam64, 15), 10.74, 1e-15);
  double previous = 1.0;
  for (double sinr = -5; sinr <= 15; sinr += 0.25) {
    const double b = *BlockErrorRate(McsTable::kQam64, 7, sinr);
    EXPECT_LE(b, previous);
    previous = b;
  }
  // At the paper's 10 dB the MCS 7 block error is ~0 (docs/model.md §12).
  EXPECT_LT(*BlockErrorRate(McsTable::kQam64, 7, 10.0), 1e-28);
  EXPECT_FALSE(BlockErrorRate(McsTable::kQam64, 16, 10.0).ok());
  EXPECT_FALSE(BlockErrorRate(McsTable::kQam256, 7, 10.0).ok());
}

TEST(BlockError, HighestMcsForASinr) {
  EXPECT_EQ(*HighestMcsFor(McsTable::kQam64, 10.0, 0.1), 14);  // 9.47 <= 10 < 10.74
  EXPECT_EQ(*HighestMcsFor(McsTable::kQam64, 4.33, 0.1), 7);
  EXPECT_EQ(*HighestMcsFor(McsTable::kQam64, 20.0, 0.1), 15);
  EXPECT_FALSE(HighestMcsFor(McsTable::kQam64, -5.0, 0.1).ok());
}

}  // namespace
}  // namespace qocsim::network
