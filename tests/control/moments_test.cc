#include "control/moments.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "control/monte_carlo.h"
#include "control/stability.h"

namespace qocsim::control {
namespace {

ConsensusModel Model(int n, double kappa, core::TimeNs horizon_ns,
                     OnLossConfig::Mode on_loss = OnLossConfig::Mode::kHold) {
  ConsensusConfig c;
  c.robots = n;
  c.kappa = kappa;
  c.horizon_ns = horizon_ns;
  c.on_loss.mode = on_loss;
  return *ConsensusModel::Make(c);
}

// An independent brute force: every loss pattern of every robot in every period, each run in
// closed form. Both sum_i J_i and sum_i |delta_i(0)|^2 are quadratic forms in the initial
// positions, so their expectation over i.i.d. zero-mean positions of variance v is v times the
// trace, the sum of the forms at unit layouts e_k. Outcomes per robot and period: 0 uplink lost,
// 1 uplink only, 2 delivered.
struct Brute {
  double numerator = 0.0, denominator = 0.0;
};

Brute Enumerate(int n, int periods, double tau, double len_last, double delay, double kappa,
                double q_ul, double p, bool hold) {
  const double prob[3] = {1.0 - q_ul, q_ul - p, p};
  const int cells = n * periods;
  long patterns = 1;
  for (int k = 0; k < cells; ++k) patterns *= 3;
  Brute out;
  std::vector<int> o(cells);
  for (long code = 0; code < patterns; ++code) {
    double w = 1.0;
    long rest = code;
    for (int k = 0; k < cells; ++k) o[k] = static_cast<int>(rest % 3), rest /= 3, w *= prob[o[k]];
    if (w == 0.0) continue;
    for (int unit = 0; unit < n; ++unit) {  // layout e_unit, one coordinate
      std::vector<double> y(n, 0.0), h, c(n, 0.0), s2(n, 0.0), s1(n, 0.0);
      y[unit] = 1.0;
      h = y;
      const std::vector<double> y0 = y;
      for (int k = 0; k < periods; ++k) {
        const double len = k + 1 == periods ? len_last : tau;
        const double before = std::min(delay, len), after = len - before;
        for (int i = 0; i < n; ++i) {
          if (o[k * n + i] != 0) h[i] = y[i];
        }
        double sum = 0.0;
        for (double v : h) sum += v;
        for (int i = 0; i < n; ++i) {
          const double u = kappa * (sum - n * h[i]);
          const double c_new = o[k * n + i] == 2 ? u : (hold ? c[i] : 0.0);
          // Two straight segments: velocity c[i] for `before`, then c_new.
          auto segment = [&](double v, double t) {
            s2[i] += y[i] * y[i] * t + y[i] * v * t * t + v * v * t * t * t / 3.0;
            s1[i] += y[i] * t + v * t * t / 2.0;
            y[i] += v * t;
          };
          segment(c[i], before);
          segment(c_new, after);
          c[i] = c_new;
        }
      }
      double m = 0.0;
      for (double v : y) m += v / n;
      const double horizon = (periods - 1) * tau + len_last;
      for (int i = 0; i < n; ++i) {
        out.numerator += w * (s2[i] - 2.0 * m * s1[i] + m * m * horizon);
        out.denominator += w * (y0[i] - m) * (y0[i] - m);
      }
    }
  }
  return out;
}

TEST(ExactFleetAuc, EqualsABruteForceOverEveryLossPattern) {
  struct Case {
    int n, periods;
    double len_last_ms, delay_ms, q_ul, p;
    bool hold;
  };
  for (const Case& k : {Case{3, 3, 10, 4, 0.9, 0.7, true}, Case{3, 3, 10, 10, 0.8, 0.8, false},
                        Case{4, 3, 6, 7.5, 0.95, 0.6, true}, Case{2, 4, 10, 0, 0.5, 0.5, true}}) {
    const double tau = 0.010;
    const double kappa = 1.0 / (k.n * tau);
    const core::TimeNs horizon =
        (k.periods - 1) * 10 * core::kNsPerMs + static_cast<core::TimeNs>(k.len_last_ms * 1e6);
    const auto model =
        Model(k.n, kappa, horizon, k.hold ? OnLossConfig::Mode::kHold : OnLossConfig::Mode::kZero);
    const LoopParams loop{static_cast<core::TimeNs>(k.delay_ms * 1e6), k.q_ul, k.p};
    const auto exact = ExactFleetAuc(model, loop, 20.0);
    ASSERT_TRUE(exact.ok()) << exact.error().What();
    const Brute b = Enumerate(k.n, k.periods, tau, k.len_last_ms * 1e-3, k.delay_ms * 1e-3, kappa,
                              k.q_ul, k.p, k.hold);
    // The brute force sums up to 3^12 patterns: its own rounding is about 1e-12.
    EXPECT_NEAR(exact->fleet_auc, b.numerator / b.denominator, 1e-11 * exact->fleet_auc)
        << "n " << k.n << " periods " << k.periods;
  }
}

// Closed forms: the one-period deadbeat loop (kappa N tau = 1, d = 0, p = 1) gives tau / 3; no
// loop ever succeeding (p = 0) gives T; with p = 1 the fleet AUC equals every robot's AUC, which
// does not depend on the layout.
TEST(ExactFleetAuc, ClosedForms) {
  const auto model = Model(80, 1.25, 2 * core::kNsPerS);
  EXPECT_NEAR(ExactFleetAuc(model, LoopParams::SingleP(0, 1.0), 20.0)->fleet_auc, 0.010 / 3, 1e-15);
  EXPECT_NEAR(ExactFleetAuc(model, LoopParams::SingleP(0, 0.0), 20.0)->fleet_auc, 2.0, 1e-12);
  for (core::TimeNs d : {2 * core::kNsPerMs, 7 * core::kNsPerMs}) {
    const LoopParams loop = LoopParams::SingleP(d, 1.0);
    const std::vector<Point2> layout{{1, 2}, {-3, 0.5}, {4, -1}, {0, 0.25}};
    const auto small = Model(4, 1.0 / (4 * 0.010), 2 * core::kNsPerS);
    const std::vector<LoopParams> loops{loop};
    core::RandomLanes rng(1, {});
    const RunMetrics run = SimulateRun(small, {&layout, nullptr, &loops}, rng);
    EXPECT_NEAR(ExactFleetAuc(small, loop, 20.0)->fleet_auc, run.robots[0].auc,
                1e-9 * run.robots[0].auc);
  }
  EXPECT_FALSE(CheckExactCovers([] {
                 ConsensusConfig c;
                 c.on_loss.mode = OnLossConfig::Mode::kTimeout;
                 return c;
               }())
                   .ok());
}

// The mean-square spectral radius: with p = 1 and a one-period delay the disagreement follows
// y+ = y + tau c, c+ = -kappa N y, whose eigenvalues have |lambda|^2 = kappa N tau (> 1/4), so
// the radius of its second moments is kappa N tau; the deadbeat loop (d = 0) reaches consensus
// in one period (radius 0); losses make a marginal loop unstable.
TEST(ExactFleetAuc, MeanSquareRadiusMatchesTheOnePeriodDelayClosedForm) {
  for (double gain : {0.5, 0.98, 1.0, 1.02, 2.0}) {
    const auto model = Model(80, gain / (80 * 0.010), 2 * core::kNsPerS);
    const auto rho = MeanSquareRadius(model, LoopParams::SingleP(10 * core::kNsPerMs, 1.0));
    ASSERT_TRUE(rho.ok());
    EXPECT_NEAR(*rho, gain, 1e-9) << "kappa N tau = " << gain;
  }
  const auto deadbeat = Model(80, 1.25, 2 * core::kNsPerS);
  EXPECT_NEAR(*MeanSquareRadius(deadbeat, LoopParams::SingleP(0, 1.0)), 0.0, 1e-9);
  EXPECT_LT(*MeanSquareRadius(deadbeat, LoopParams::SingleP(2 * core::kNsPerMs, 0.95)), 1.0);
  EXPECT_GT(*MeanSquareRadius(deadbeat, LoopParams::SingleP(2 * core::kNsPerMs, 0.3)), 1.0);
  // The table's own verdicts agree: a radius above 1 is a point whose moments diverge.
  const auto diverging = ExactFleetAuc(deadbeat, LoopParams::SingleP(0, 0.3), 20.0);
  EXPECT_GT(diverging->ms_radius, 1.0);
  EXPECT_TRUE(diverging->diverged);
}

// The stability map's boundary is where the radius crosses 1, and a marginal loop (kappa N tau
// = 1 with a one-period delay) has no stabilising reliability.
TEST(Stability, BoundaryIsWhereTheRadiusCrossesOne) {
  StabilityConfig c;
  c.gains = {1.0};
  const auto rows = ComputeStability(c);
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 21u);
  const auto model = Model(80, 1.0 / (80 * 0.010), 2 * core::kNsPerS);
  for (const StabilityRow& r : *rows) {
    if (std::isnan(r.p_star)) {
      EXPECT_EQ(r.delay_ns, 10 * core::kNsPerMs);  // only the marginal one-period delay
      continue;
    }
    EXPECT_LT(*MeanSquareRadius(model, LoopParams::SingleP(r.delay_ns, r.p_star + 1e-6)), 1.0);
    EXPECT_GT(*MeanSquareRadius(model, LoopParams::SingleP(r.delay_ns, r.p_star - 1e-3)), 1.0);
    EXPECT_GT(r.p_star, 0.5);  // hold at the deadbeat gain needs more than half the loops
  }
  EXPECT_TRUE(std::isnan(rows->back().p_star));
}

// The Monte-Carlo kernel's fleet metric (sum of J over sum of |delta(0)|^2, over runs) lies
// within its confidence interval of the exact value at mean-square-stable lossy points.
TEST(ExactFleetAuc, MonteCarloAgreesWithinItsConfidenceInterval) {
  const auto model = Model(20, 1.0 / (20 * 0.010), 2 * core::kNsPerS);
  const std::vector<LoopParams> points{LoopParams::Decomposed(0, 0.99, 0.9, 0.99),
                                       LoopParams::Decomposed(3'000'000, 0.99, 0.8, 0.99),
                                       LoopParams::Decomposed(6'000'000, 0.9, 0.9, 0.95),
                                       LoopParams::SingleP(0, 0.8),
                                       LoopParams::SingleP(2'000'000, 0.9),
                                       LoopParams::SingleP(5'000'000, 0.95)};
  const int runs = 400;
  for (std::size_t j = 0; j < points.size(); ++j) {
    const auto exact = ExactFleetAuc(model, points[j], 20.0);
    ASSERT_TRUE(exact.ok());
    std::vector<double> a(runs), b(runs);
    for (int r = 0; r < runs; ++r) {
      core::RandomStream layout_rng = LayoutStream(7, r);
      const auto layout = UniformSquareLayout(20, 20.0, layout_rng);
      const std::vector<LoopParams> loops{points[j]};
      core::RandomLanes rng(7, {kLoopStream, j, static_cast<std::uint64_t>(r)});
      const RunMetrics m = SimulateRun(model, {&layout, nullptr, &loops}, rng);
      for (int i = 0; i < 20; ++i) {
        const double dx = layout[i].x - m.consensus_point.x, dy = layout[i].y - m.consensus_point.y;
        a[r] += m.robots[i].auc * (dx * dx + dy * dy);
        b[r] += dx * dx + dy * dy;
      }
    }
    double sa = 0, sb = 0;
    for (int r = 0; r < runs; ++r) sa += a[r], sb += b[r];
    const double ratio = sa / sb;
    std::vector<double> residual(runs);
    for (int r = 0; r < runs; ++r) residual[r] = (a[r] - ratio * b[r]) / (sb / runs);
    const double ci = EstimateMean(residual).ci95;  // delta method for a ratio of means
    EXPECT_NEAR(ratio, exact->fleet_auc, ci) << "point " << j;
    EXPECT_LT(ci, 0.2 * exact->fleet_auc) << "point " << j;
  }
}

}  // namespace
}  // namespace qocsim::control
