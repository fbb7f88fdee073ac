// The exact partial moments of a sum of independent delays (network/delay_sum.h) against closed
// forms (Irwin-Hall), an enumeration of atoms, and a fine midpoint quadrature.
#include "network/delay_sum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace qocsim::network {
namespace {

using Pieces = std::vector<UniformPiece>;

// One uniform on [0, 1]: E[S^m 1{S <= t}] = t^(m+1) / (m+1).
TEST(DelaySum, OneUniformHasThePowerMoments) {
  const DelaySum sum({{{0.0, 1.0, 1.0}}});
  for (double t : {0.0, 0.25, 0.7, 1.0}) {
    const PartialMoments m = sum.Below(t);
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[r], std::pow(t, r + 1) / (r + 1), 1e-15) << t;
  }
  EXPECT_EQ(sum.Below(-0.1)[0], 0.0);
  EXPECT_DOUBLE_EQ(sum.Max(), 1.0);
}

// Two and three uniforms on [0, 1]: the Irwin-Hall CDF and partial means, by hand from the
// densities (s, 2 - s; s^2/2, (-2 s^2 + 6 s - 3)/2, (3 - s)^2/2).
TEST(DelaySum, SumsOfUniformsFollowIrwinHall) {
  const Pieces u{{0.0, 1.0, 1.0}};
  const DelaySum two({u, u});
  EXPECT_NEAR(two.Below(0.5)[0], 0.125, 1e-15);
  EXPECT_NEAR(two.Below(1.5)[0], 1.0 - 0.125, 1e-15);
  EXPECT_NEAR(two.Below(0.5)[1], 0.125 / 3.0 * 1.0, 1e-15);  // integral_0^0.5 s * s ds
  // integral_0^1 s^2 ds + integral_1^1.5 (2 s - s^2) ds = 1/3 + [s^2 - s^3/3]_1^1.5 = 1/3 + 11/24
  EXPECT_NEAR(two.Below(1.5)[1], 1.0 / 3.0 + 0.4583333333333333, 1e-14);
  const DelaySum three({u, u, u});
  EXPECT_NEAR(three.Below(1.0)[0], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(three.Below(1.5)[0], 0.5, 1e-15);
  EXPECT_NEAR(three.Below(2.0)[0], 5.0 / 6.0, 1e-15);
  EXPECT_NEAR(three.Below(3.0)[1], 1.5, 1e-15);               // the mean
  EXPECT_NEAR(three.Below(3.0)[2], 0.25 + 1.5 * 1.5, 1e-14);  // var 3/12 + mean^2
  // integral_0^1 s^3/2 ds + integral_1^1.5 s (-2 s^2 + 6 s - 3)/2 ds = 1/8 + 27/64 = 35/64
  EXPECT_NEAR(three.Below(1.5)[1], 35.0 / 64.0, 1e-15);
  EXPECT_DOUBLE_EQ(three.Max(), 3.0);
}

// Atoms only: the moments are a finite sum over every combination.
TEST(DelaySum, AtomsAreEnumerated) {
  const Pieces a{{0.001, 0.001, 0.5}, {0.003, 0.003, 0.3}, {0.008, 0.008, 0.2}};
  const Pieces b{{0.0005, 0.0005, 1.0}};
  const Pieces c{{0.0005, 0.0005, 0.6}, {0.0025, 0.0025, 0.4}};
  const DelaySum sum({a, b, c});
  for (double t : {0.002, 0.0041, 0.0095, 0.0105, 0.0115, 0.02}) {  // off the atoms
    PartialMoments expected{};
    for (const auto& x : a) {
      for (const auto& z : c) {
        const double s = x.lower + 0.0005 + z.lower;
        if (s > t) continue;
        for (int r = 0; r < 4; ++r) expected[r] += x.weight * z.weight * std::pow(s, r);
      }
    }
    const PartialMoments m = sum.Below(t);
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[r], expected[r], 1e-15 * (1 + expected[r])) << t;
  }
}

// Bins of unequal widths mixed with an atom, against a midpoint rule on a fine grid of each law
// (error O(h^2): 1e-6 relative at 400 cells per bin).
TEST(DelaySum, MixedBinsMatchAFineQuadrature) {
  const Pieces a{{0.002, 0.003, 0.2}, {0.003, 0.0045, 0.5}, {0.0045, 0.009, 0.3}};
  const Pieces b{{0.0001, 0.0001, 0.4}, {0.0002, 0.0012, 0.6}};
  const Pieces c{{0.001, 0.002, 0.7}, {0.002, 0.006, 0.3}};
  const DelaySum sum({a, b, c});
  auto grid = [](const Pieces& law, int cells) {
    std::vector<std::pair<double, double>> out;  // (value, weight)
    for (const auto& p : law) {
      const int k = p.upper > p.lower ? cells : 1;
      for (int j = 0; j < k; ++j) {
        out.push_back({p.lower + (j + 0.5) * (p.upper - p.lower) / k, p.weight / k});
      }
    }
    return out;
  };
  const auto ga = grid(a, 60), gb = grid(b, 60), gc = grid(c, 60);
  for (double t : {0.005, 0.008, 0.010, 0.013}) {
    PartialMoments q{};
    for (const auto& [x, wx] : ga) {
      for (const auto& [y, wy] : gb) {
        for (const auto& [z, wz] : gc) {
          const double s = x + y + z;
          if (s <= t) {
            for (int r = 0; r < 4; ++r) q[r] += wx * wy * wz * std::pow(s, r);
          }
        }
      }
    }
    const PartialMoments m = sum.Below(t);
    // The midpoint grid moves mass across S = t by at most one cell: 1e-3 relative.
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(m[r], q[r], 2e-3 * q[r] + 1e-18) << t << " " << r;
  }
  // Past the largest sum every moment is the full one: E[S] is the sum of the means.
  auto mean = [](const Pieces& law) {
    double s = 0;
    for (const auto& p : law) s += p.weight * (p.lower + p.upper) / 2;
    return s;
  };
  EXPECT_NEAR(sum.Below(1.0)[0], 1.0, 1e-15);
  EXPECT_NEAR(sum.Below(1.0)[1], mean(a) + mean(b) + mean(c), 1e-17);
  EXPECT_NEAR(sum.Max(), 0.009 + 0.0012 + 0.006, 1e-18);
}

}  // namespace
}  // namespace qocsim::network
