// The exact partial moments of a sum of independent delays (network/delay_sum.h) against closed
// forms (Irwin-Hall), an enumeration of atoms, a fine midpoint quadrature, and an independent
// exact method in long double (inclusion-exclusion over the corners of every box of pieces).
#include "network/delay_sum.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// E[S^m 1{S <= t}] of S = corner + a sum of independent uniforms on [0, w_k] (w_k > 0), in long
// double: the density of the sum is (1 / prod w) sum over corners v of (-1)^|v|
// (x - sigma_v)_+^(d-1) / (d-1)!, and each corner below t adds a polynomial integral.
std::array<long double, 4> BoxBelow(long double corner, const std::vector<long double>& w,
                                    long double t) {
  std::array<long double, 4> out{};
  const int d = static_cast<int>(w.size());
  if (d == 0) {
    if (corner <= t) {
      for (int m = 0; m < 4; ++m) out[m] = std::pow(corner, m);
    }
    return out;
  }
  long double volume = 1;
  for (int k = 1; k < d; ++k) volume *= k;  // (d-1)!
  for (const long double x : w) volume *= x;
  for (int v = 0; v < (1 << d); ++v) {
    long double sigma = corner;
    int size = 0;
    for (int k = 0; k < d; ++k) {
      if (v & (1 << k)) sigma += w[k], ++size;
    }
    const long double h = t - sigma;
    if (h <= 0) continue;
    // integral_0^h (y + sigma)^m y^(d-1) dy = sum_q C(m, q) sigma^(m-q) h^(q+d) / (q + d)
    for (int m = 0; m < 4; ++m) {
      long double term = 0;
      for (int q = 0; q <= m; ++q) {
        const long double binomial = m == 3 && (q == 1 || q == 2) ? 3 : m == 2 && q == 1 ? 2 : 1;
        term += binomial * std::pow(sigma, m - q) * std::pow(h, q + d) / (q + d);
      }
      out[m] += (size % 2 ? -1 : 1) * term / volume;
    }
  }
  return out;
}

std::array<long double, 4> ByBoxes(const std::vector<Pieces>& laws, long double t) {
  std::array<long double, 4> out{};
  std::vector<std::size_t> at(laws.size(), 0);
  while (true) {  // every combination of one piece per law
    long double corner = 0, weight = 1;
    std::vector<long double> widths;
    for (std::size_t k = 0; k < laws.size(); ++k) {
      const UniformPiece& p = laws[k][at[k]];
      corner += p.lower, weight *= p.weight;
      if (p.upper > p.lower) widths.push_back(static_cast<long double>(p.upper) - p.lower);
    }
    const auto box = BoxBelow(corner, widths, t);
    for (int m = 0; m < 4; ++m) out[m] += weight * box[m];
    std::size_t k = 0;
    for (; k < laws.size() && ++at[k] == laws[k].size(); ++k) at[k] = 0;
    if (k == laws.size()) return out;
  }
}

// Atoms, bins from 1 us to 3.1 ms wide (adjacent and not), one to three laws, at instants across
// every part of the sum's range: the knot sweep agrees with the boxes (in long double) to 3e-14
// of the full moment t^m (its worst, 1.3e-14, is at three laws; the boxes in double, the method
// the sweep replaced, were 3.3e-14 off there).
TEST(DelaySum, AgreesWithInclusionExclusionOverEveryBox) {
  const Pieces a{
      {0.0010, 0.0010, 0.1}, {0.0012, 0.0019, 0.3}, {0.0019, 0.0031, 0.4}, {0.0050, 0.005001, 0.2}};
  const Pieces b{{0.0002, 0.0009, 0.5}, {0.0009, 0.0040, 0.5}};
  Pieces c;
  for (int k = 0; k < 6; ++k) c.push_back({0.003 + 0.0005 * k, 0.0035 + 0.0005 * k, 0.15});
  c.push_back({0.008, 0.008, 0.1});
  for (const std::vector<Pieces>& laws :
       std::vector<std::vector<Pieces>>{{a}, {c}, {a, b}, {b, c}, {a, b, c}, {c, a, b}}) {
    const DelaySum sum(laws);
    double worst = 0;
    for (int k = 0; k <= 200; ++k) {
      const double t = 0.0001 * k;
      const PartialMoments m = sum.Below(t);
      const auto exact = ByBoxes(laws, t);
      for (int r = 0; r < 4; ++r) {
        const double scale = std::pow(std::max(t, 0.001), r);
        worst = std::max(worst, static_cast<double>(std::abs(m[r] - exact[r]) / scale));
      }
    }
    EXPECT_LT(worst, 3e-14) << laws.size() << " laws";
  }
}

}  // namespace
}  // namespace qocsim::network
