#include "core/random.h"

#include <gtest/gtest.h>

#include <cmath>

namespace qocsim::core {
namespace {

TEST(RandomStream, SameKeySameSequenceDifferentKeyDifferent) {
  RandomStream a(7, {1, 2}), b(7, {1, 2}), c(7, {2, 1}), d(8, {1, 2});
  bool differs_c = false, differs_d = false;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs_c |= x != c.NextU64();
    differs_d |= x != d.NextU64();
  }
  EXPECT_TRUE(differs_c);
  EXPECT_TRUE(differs_d);
}

TEST(RandomStream, UniformAndNormalMoments) {
  RandomStream rng(1, {});
  const int n = 200'000;
  double sum = 0, sum_sq = 0, nsum = 0, nsum_sq = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u, sum_sq += u * u;
    const double z = rng.Normal();
    nsum += z, nsum_sq += z * z;
  }
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sum_sq / n - (sum / n) * (sum / n), 1.0 / 12, 0.002);
  EXPECT_NEAR(nsum / n, 0.0, 4 / std::sqrt(n));
  EXPECT_NEAR(nsum_sq / n, 1.0, 0.02);
}

TEST(RandomLanes, LanesAreUniformAndDistinct) {
  RandomLanes lanes(3, {5});
  RandomLanes again(3, {5});
  const int steps = 50'000;
  double sum[8] = {};
  double out[8], out2[8];
  for (int s = 0; s < steps; ++s) {
    lanes.NextUniforms(out);
    again.NextUniforms(out2);
    for (int l = 0; l < 8; ++l) {
      ASSERT_EQ(out[l], out2[l]);
      ASSERT_GE(out[l], 0.0);
      ASSERT_LT(out[l], 1.0);
      sum[l] += out[l];
    }
    for (int l = 1; l < 8; ++l) ASSERT_NE(out[l], out[0]);
  }
  for (double s : sum) EXPECT_NEAR(s / steps, 0.5, 4 * std::sqrt(1.0 / 12 / steps));
}

}  // namespace
}  // namespace qocsim::core
