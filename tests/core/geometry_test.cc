#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/assignment.h"
#include "core/rectangle.h"

namespace qocsim::core {
namespace {

TEST(Rectangle, GapBetweenAxisAlignedAndRotatedBoxesByHand) {
  const Rectangle a{{0, 0}, 0.0, 1.0, 0.5};
  // Side by side along x: edges at x = 1 and x = 1.5.
  EXPECT_NEAR(Gap(a, Rectangle{{2.5, 0}, 0.0, 1.0, 0.5}), 0.5, 1e-12);
  // Diagonal: corner (1, 0.5) to corner (2, 1.5).
  EXPECT_NEAR(Gap(a, Rectangle{{3, 2}, 0.0, 1.0, 0.5}), std::hypot(1.0, 1.0), 1e-12);
  // A square turned 45 deg, its corner toward a's right edge: corner at x = 2 - sqrt(2) / 2 * 1.
  const double half = 0.5;
  EXPECT_NEAR(Gap(a, Rectangle{{2.0, 0}, M_PI / 4, half, half}), 1.0 - std::sqrt(0.5), 1e-12);
  // Overlapping: 0.
  EXPECT_EQ(Gap(a, Rectangle{{1.5, 0.2}, 0.3, 1.0, 0.5}), 0.0);
  EXPECT_TRUE(Overlap(a, Rectangle{{1.5, 0.2}, 0.3, 1.0, 0.5}));
  EXPECT_FALSE(Overlap(a, Rectangle{{2.5, 0}, 0.0, 1.0, 0.5}));
  EXPECT_NEAR(Gap(a, Point2{2.0, 1.5}), std::hypot(1.0, 1.0), 1e-12);
  EXPECT_EQ(Gap(a, Point2{0.5, 0.2}), 0.0);
}

TEST(MinCostAssignment, SolvesAHandExample) {
  // The best is 0->1, 1->0, 2->2: 1 + 2 + 2 = 5.
  const std::vector<std::vector<double>> cost = {{4, 1, 3}, {2, 0, 5}, {3, 2, 2}};
  const std::vector<int> job = MinCostAssignment(cost);
  EXPECT_EQ(job, (std::vector<int>{1, 0, 2}));
}

TEST(MinCostAssignment, MatchesEnumerationOfEveryPermutation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 10);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial % 7;
    std::vector<std::vector<double>> cost(n, std::vector<double>(n));
    for (auto& row : cost) {
      for (double& c : row) c = u(rng);
    }
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    double best = INFINITY;
    do {
      double total = 0;
      for (int i = 0; i < n; ++i) total += cost[i][perm[i]];
      best = std::min(best, total);
    } while (std::next_permutation(perm.begin(), perm.end()));
    const std::vector<int> job = MinCostAssignment(cost);
    double total = 0;
    std::vector<int> seen(n, 0);
    for (int i = 0; i < n; ++i) total += cost[i][job[i]], ++seen[job[i]];
    EXPECT_EQ(*std::max_element(seen.begin(), seen.end()), 1);
    EXPECT_NEAR(total, best, 1e-9);
  }
}

}  // namespace
}  // namespace qocsim::core
