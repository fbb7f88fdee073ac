#include "control/moments.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "control/dense_moments.h"
#include "control/late_moments.h"
#include "control/monte_carlo.h"
#include "control/quotient_radius.h"
#include "control/stability.h"
#include "control/timed_loop.h"
#include "network/delay_law.h"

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

// An independent brute force: every outcome of every robot in every period, each run in closed
// form, from given initial positions (one coordinate each) under the gain matrix k (u = k x_hat).
// Returns per robot the expected J_i and |delta_i(0)|^2, summed over the layouts.
struct Brute {
  std::vector<double> cost, delta0;
  double Ratio() const {
    double a = 0, b = 0;
    for (std::size_t i = 0; i < cost.size(); ++i) a += cost[i], b += delta0[i];
    return a / b;
  }
};

using Gains = std::vector<std::vector<double>>;

Gains CompleteGains(int n, double kappa) {
  Gains k(n, std::vector<double>(n, kappa));
  for (int i = 0; i < n; ++i) k[i][i] = kappa * (1 - n);
  return k;
}

Gains RingGains(int n, double kappa) {
  Gains k(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i) {
    k[i][(i + 1) % n] += kappa, k[i][(i + n - 1) % n] += kappa, k[i][i] -= 2 * kappa;
  }
  return k;
}

// One robot's outcome in a period: its probability, whether the edge got its position, whether
// its command takes effect, and when the period's switch happens from the sample [s] (clipped to
// the period; a miss switches to the held command, or to none).
struct Spec {
  double prob;
  bool fresh, delivered;
  double before;
};
using Specs = std::vector<std::vector<Spec>>;  // per robot, or one list for all

// A fixed loop's outcomes: uplink lost, uplink only, delivered, all switching at its delay.
Specs FixedSpecs(const std::vector<LoopParams>& loops) {
  Specs out;
  for (const LoopParams& l : loops) {
    const double d = l.delay_ns * 1e-9;
    out.push_back(
        {{1.0 - l.q_ul, false, false, d}, {l.q_ul - l.p, true, false, d}, {l.p, true, true, d}});
  }
  return out;
}

// What a miss does: keep the command for `limit` missed periods in a row, then stop (hold: no
// limit, zero: 0, timeout: timeout_periods).
struct OnMiss {
  int limit;
};
OnMiss Held(bool hold) { return {hold ? std::numeric_limits<int>::max() : 0}; }

Brute Enumerate(const Gains& k, const Specs& specs, int periods, double tau, double len_last,
                OnMiss on_miss, const std::vector<std::vector<double>>& layouts) {
  const int n = static_cast<int>(k.size());
  const int cells = n * periods;
  auto robot_specs = [&](int i) -> const std::vector<Spec>& { return specs[i % specs.size()]; };
  long patterns = 1;
  for (int c = 0; c < cells; ++c) patterns *= static_cast<long>(robot_specs(c % n).size());
  Brute out{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<const Spec*> o(cells);
  for (long code = 0; code < patterns; ++code) {
    double w = 1.0;
    long rest = code;
    for (int c = 0; c < cells; ++c) {
      const std::vector<Spec>& list = robot_specs(c % n);
      o[c] = &list[rest % static_cast<long>(list.size())], rest /= static_cast<long>(list.size());
      w *= o[c]->prob;
    }
    if (w == 0.0) continue;
    for (const std::vector<double>& start : layouts) {
      std::vector<double> y = start, h = start, c(n, 0.0), s2(n, 0.0), s1(n, 0.0), u(n);
      std::vector<int> missed(n, 0);
      for (int p = 0; p < periods; ++p) {
        const double len = p + 1 == periods ? len_last : tau;
        for (int i = 0; i < n; ++i) {
          if (o[p * n + i]->fresh) h[i] = y[i];
        }
        for (int i = 0; i < n; ++i) {
          u[i] = 0.0;
          for (int j = 0; j < n; ++j) u[i] += k[i][j] * h[j];
        }
        for (int i = 0; i < n; ++i) {
          const Spec& spec = *o[p * n + i];
          const double before = std::min(spec.before, len);
          missed[i] = spec.delivered ? 0 : std::min(missed[i], on_miss.limit) + 1;
          const double c_new = spec.delivered ? u[i] : missed[i] > on_miss.limit ? 0.0 : c[i];
          // Two straight segments: velocity c[i] for `before`, then c_new.
          auto segment = [&](double v, double t) {
            s2[i] += y[i] * y[i] * t + y[i] * v * t * t + v * v * t * t * t / 3.0;
            s1[i] += y[i] * t + v * t * t / 2.0;
            y[i] += v * t;
          };
          segment(c[i], before);
          segment(c_new, len - before);
          c[i] = c_new;
        }
      }
      double m = 0.0;
      for (double v : y) m += v / n;
      const double horizon = (periods - 1) * tau + len_last;
      for (int i = 0; i < n; ++i) {
        out.cost[i] += w * (s2[i] - 2.0 * m * s1[i] + m * m * horizon);
        out.delta0[i] += w * (start[i] - m) * (start[i] - m);
      }
    }
  }
  return out;
}

// Both sum_i J_i and sum_i |delta_i(0)|^2 are quadratic forms in the initial positions, so their
// expectation over i.i.d. zero-mean positions is the variance times the sum over unit layouts.
std::vector<std::vector<double>> UnitLayouts(int n) {
  std::vector<std::vector<double>> units(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i) units[i][i] = 1.0;
  return units;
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
    const Brute b = Enumerate(CompleteGains(k.n, kappa), FixedSpecs({loop}), k.periods, tau,
                              k.len_last_ms * 1e-3, Held(k.hold), UnitLayouts(k.n));
    // The brute force sums up to 3^12 patterns: its own rounding is about 1e-12.
    EXPECT_NEAR(exact->fleet_auc, b.Ratio(), 1e-11 * exact->fleet_auc)
        << "n " << k.n << " periods " << k.periods;
  }
}

// A mean-square unstable loop has a finite expected AUC over a finite horizon: the exact value,
// not inf. kappa N tau = 1 with a one-period delay is marginal, and losses make it unstable; the
// brute force over every loss pattern gives the same number. The paper's d = 0, p = 0.5 point
// (radius about 1.26) over T = 2 s is finite too.
TEST(ExactFleetAuc, UnstablePointsHaveTheirFiniteHorizonAuc) {
  const double tau = 0.010;
  const int n = 2, periods = 6;
  const double kappa = 1.0 / (n * tau);
  const auto model = Model(n, kappa, periods * 10 * core::kNsPerMs, OnLossConfig::Mode::kHold);
  const LoopParams loop{10 * core::kNsPerMs, 0.7, 0.5};
  const auto exact = ExactFleetAuc(model, loop, 20.0);
  ASSERT_TRUE(exact.ok()) << exact.error().What();
  EXPECT_GT(exact->ms_radius, 1.0);
  EXPECT_FALSE(exact->diverged);
  const Brute b = Enumerate(CompleteGains(n, kappa), FixedSpecs({loop}), periods, tau, tau,
                            Held(true), UnitLayouts(n));
  EXPECT_NEAR(exact->fleet_auc, b.Ratio(), 1e-11 * exact->fleet_auc);

  const auto paper = Model(80, 1.0 / (80 * tau), 2 * core::kNsPerS);
  const auto half = ExactFleetAuc(paper, LoopParams::SingleP(0, 0.5), 20.0);
  ASSERT_TRUE(half.ok());
  EXPECT_NEAR(half->ms_radius, 1.26, 0.01);
  EXPECT_FALSE(half->diverged);
  EXPECT_TRUE(std::isfinite(half->fleet_auc));
  EXPECT_GT(half->fleet_auc, 1.0);  // far above the paper's 1 s threshold: QoC 0
}

// The dense form, for a given layout, per robot: a ring and the complete graph, every robot with
// its own delay and reliabilities (as a slot plan gives them), hold, zero and timeouts: 4 robots
// over three periods (timeout 1 expires in the third), 3 over four (timeout 2 in the fourth).
// The policies' values differ, so each check can fail.
TEST(DenseMoments, EqualsABruteForcePerRobotForAGivenLayout) {
  const std::vector<Point2> layout{{1.0, -2.0}, {-3.0, 0.5}, {4.0, 1.5}, {0.25, 3.0}};
  const std::vector<LoopParams> loops{
      {2'000'000, 0.9, 0.7}, {10'000'000, 0.8, 0.8}, {0, 0.95, 0.6}, {7'500'000, 1.0, 0.9}};
  struct Policy {
    OnLossConfig::Mode mode;
    int held;
    OnMiss on_miss;
  };
  const Policy hold{OnLossConfig::Mode::kHold, 0, Held(true)},
      zero{OnLossConfig::Mode::kZero, 0, Held(false)}, one{OnLossConfig::Mode::kTimeout, 1, {1}},
      two{OnLossConfig::Mode::kTimeout, 2, {2}};
  struct Setting {
    int robots, periods;
    std::vector<Policy> policies;
  };
  for (const Setting& setting :
       {Setting{4, 3, {hold, zero, one}}, Setting{3, 4, {hold, one, two}}}) {
    const int n = setting.robots;
    const std::vector<Point2> start(layout.begin(), layout.begin() + n);
    const std::vector<LoopParams> own(loops.begin(), loops.begin() + n);
    std::vector<double> xs, ys;
    for (const Point2& q : start) xs.push_back(q.x), ys.push_back(q.y);
    for (const bool ring : {true, false}) {
      std::vector<double> ratios;  // the policies' fleet AUCs, which must differ
      for (const Policy& policy : setting.policies) {
        ConsensusConfig c;
        c.robots = n;
        c.kappa = 20.0;
        c.horizon_ns = (setting.periods * 10 - 4) * core::kNsPerMs;  // the last period 6 ms
        c.topology.kind = ring ? TopologyKind::kRing : TopologyKind::kComplete;
        c.on_loss.mode = policy.mode;
        c.on_loss.timeout_periods = policy.held;
        const auto exact = ExactForLayout(*ConsensusModel::Make(c), own, start);
        ASSERT_TRUE(exact.ok()) << exact.error().What();
        const Brute b =
            Enumerate(ring ? RingGains(n, c.kappa) : CompleteGains(n, c.kappa), FixedSpecs(own),
                      setting.periods, 0.010, 0.006, policy.on_miss, {xs, ys});
        const std::string what = fmt::format("n {} ring {} {}", n, ring, Describe(c.on_loss));
        for (int i = 0; i < n; ++i) {
          EXPECT_NEAR(exact->cost[i], b.cost[i], 1e-12 * b.cost[i]) << what << " robot " << i;
          EXPECT_NEAR(exact->delta0_sq[i], b.delta0[i], 1e-12 * b.delta0[i]) << what;
        }
        EXPECT_NEAR(exact->fleet_auc, b.Ratio(), 1e-12 * b.Ratio()) << what;
        for (const double other : ratios) {
          EXPECT_GT(std::abs(other / b.Ratio() - 1.0), 1e-4) << what;
        }
        ratios.push_back(b.Ratio());
      }
    }
  }
}

// Averaged over uniform layouts on the complete graph, the dense form is the reduced one: at the
// paper's N = 80 over the whole 2 s horizon, lossy and lossless, hold, zero and timeout 3, with
// a first sample after t = 0 and a short last period.
TEST(DenseMoments, EqualsTheReducedFormAtEightyRobots) {
  for (const OnLossConfig::Mode mode :
       {OnLossConfig::Mode::kHold, OnLossConfig::Mode::kZero, OnLossConfig::Mode::kTimeout}) {
    ConsensusConfig c;
    c.robots = 80;
    c.kappa = 1.25;
    c.horizon_ns = 2 * core::kNsPerS + 4 * core::kNsPerMs;
    c.sample_offset_ns = 3 * core::kNsPerMs;
    c.on_loss.mode = mode;
    c.on_loss.timeout_periods = 3;
    const auto model = *ConsensusModel::Make(c);
    for (const LoopParams& loop :
         {LoopParams::Decomposed(4'000'000, 0.99, 0.9, 0.99), LoopParams::SingleP(7'000'000, 1.0),
          LoopParams::SingleP(0, 0.8)}) {
      const auto reduced = ExactFleetAuc(model, loop, 20.0);
      const auto dense = ExactForUniformSquare(model, {loop}, 20.0);
      ASSERT_TRUE(reduced.ok() && dense.ok());
      EXPECT_NEAR(dense->fleet_auc, reduced->fleet_auc, 1e-10 * reduced->fleet_auc);
      double energy = 0.0;
      for (double e : dense->energy) energy += e / 80;
      EXPECT_NEAR(energy, reduced->energy_mean, 1e-9 * reduced->energy_mean);
    }
  }
}

// The circulant form against its own code's independent reference: a brute force over every
// loss pattern on a ring of 4 identical robots over three periods (the last one 6 ms), averaged
// over i.i.d. starts through the unit layouts, under hold, zero and timeout 1. The values
// differ between the policies, so each check can fail.
TEST(DenseMoments, CirculantRingEqualsABruteForceOverEveryLossPattern) {
  const int n = 4, periods = 3;
  const double tau = 0.010, kappa = 20.0;
  const LoopParams loop{4 * core::kNsPerMs, 0.9, 0.7};
  std::vector<double> seen;
  for (const auto& [mode, held, on_miss] :
       {std::tuple{OnLossConfig::Mode::kHold, 0, Held(true)},
        std::tuple{OnLossConfig::Mode::kZero, 0, Held(false)},
        std::tuple{OnLossConfig::Mode::kTimeout, 1, OnMiss{1}}}) {
    ConsensusConfig c;
    c.robots = n;
    c.kappa = kappa;
    c.topology.kind = TopologyKind::kRing;
    c.horizon_ns = (periods * 10 - 4) * core::kNsPerMs;
    c.on_loss.mode = mode;
    c.on_loss.timeout_periods = held;
    const auto exact = ExactForUniformSquare(*ConsensusModel::Make(c), {loop}, 20.0);
    ASSERT_TRUE(exact.ok()) << exact.error().What();
    const Brute b = Enumerate(RingGains(n, kappa), FixedSpecs({loop}), periods, tau, 0.006, on_miss,
                              UnitLayouts(n));
    EXPECT_NEAR(exact->fleet_auc, b.Ratio(), 1e-11 * b.Ratio()) << Describe(c.on_loss);
    for (const double other : seen) EXPECT_GT(std::abs(other / b.Ratio() - 1.0), 1e-4);
    seen.push_back(b.Ratio());
  }
}

// A ring of identical robots from i.i.d. starts is the same fleet seen from every robot, and
// the dense form steps only the first block row of its moments (the circulant form): it equals
// the dense form proper (forced by giving every robot its own copy of the loop) on a ring and a
// cycle of two, lossy and lossless, hold, zero and timeout 3, with a first sample after t = 0
// and a short last period. The lossy values differ between the cases, so each check can fail.
TEST(DenseMoments, CirculantRingEqualsTheDenseForm) {
  std::vector<double> seen;
  for (const int n : {12, 2}) {
    for (const OnLossConfig::Mode mode :
         {OnLossConfig::Mode::kHold, OnLossConfig::Mode::kZero, OnLossConfig::Mode::kTimeout}) {
      ConsensusConfig c;
      c.robots = n;
      c.kappa = 12.0;
      c.topology.kind = TopologyKind::kRing;
      c.horizon_ns = core::kNsPerS + 4 * core::kNsPerMs;
      c.sample_offset_ns = 3 * core::kNsPerMs;
      c.on_loss.mode = mode;
      c.on_loss.timeout_periods = 3;
      const auto model = *ConsensusModel::Make(c);
      for (const LoopParams& loop : {LoopParams::Decomposed(4'000'000, 0.95, 0.9, 0.97),
                                     LoopParams::SingleP(7'000'000, 1.0)}) {
        const auto circulant = ExactForUniformSquare(model, {loop}, 20.0);
        const auto dense = ExactForUniformSquare(model, std::vector<LoopParams>(n, loop), 20.0);
        ASSERT_TRUE(circulant.ok() && dense.ok());
        const std::string what = fmt::format("n {} {}", n, Describe(c.on_loss));
        EXPECT_NEAR(circulant->fleet_auc, dense->fleet_auc, 1e-12 * dense->fleet_auc) << what;
        for (int i = 0; i < n; ++i) {
          EXPECT_NEAR(circulant->cost[i], dense->cost[i], 1e-12 * dense->cost[i]) << what;
          EXPECT_NEAR(circulant->energy[i], dense->energy[i], 1e-12 * dense->energy[i]) << what;
          EXPECT_NEAR(circulant->delta0_sq[i], dense->delta0_sq[i], 1e-12 * dense->delta0_sq[i]);
        }
        if (loop.p < 1.0) {  // without losses the policies are one
          for (const double other : seen) EXPECT_NE(other, dense->fleet_auc) << what;
          seen.push_back(dense->fleet_auc);
        }
      }
    }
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
                 c.on_loss.timeout_periods = kMaxExactTimeoutPeriods + 1;
                 return c;
               }())
                   .ok());
  EXPECT_FALSE(CheckExactCovers([] {
                 ConsensusConfig c;
                 c.topology.kind = TopologyKind::kRandomGeometric;  // depends on the layout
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
  // The table's own verdicts agree: a radius above 1 is a point whose moments grow, so its
  // finite-horizon AUC is far above a stable point's (it stays a number: only an overflow of
  // double is a divergence).
  const auto diverging = ExactFleetAuc(deadbeat, LoopParams::SingleP(0, 0.3), 20.0);
  const auto stable = ExactFleetAuc(deadbeat, LoopParams::SingleP(0, 0.95), 20.0);
  EXPECT_GT(diverging->ms_radius, 1.0);
  EXPECT_FALSE(diverging->diverged);
  EXPECT_GT(diverging->fleet_auc, 1e3 * stable->fleet_auc);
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

// A timeout's stability boundary by hand: at a small reliability a robot's command is computed
// from a picture the others barely change, and it moves g delta per period (g = kappa N tau,
// d = 0) for its own period and W held ones, then stops: delta becomes (1 - (W + 1) g) delta.
// So every reliability is stable iff (W + 1) g < 2, and a longer timeout needs more of them:
// p* grows with W towards hold's.
TEST(Stability, TimeoutIsStableAtEveryReliabilityIffItsHeldMoveStaysBelowTwice) {
  StabilityConfig c;
  c.on_loss.mode = OnLossConfig::Mode::kTimeout;
  for (const double g : {0.5, 1.0, 1.5}) {
    c.gains = {g};
    c.on_loss.mode = OnLossConfig::Mode::kHold;
    const double hold = ComputeStability(c)->front().p_star;
    c.on_loss.mode = OnLossConfig::Mode::kTimeout;
    double shorter = 0.0;
    for (int w = 0; w <= 4; ++w) {
      c.on_loss.timeout_periods = w;
      const auto rows = ComputeStability(c);
      ASSERT_TRUE(rows.ok()) << rows.error().What();
      const double p_star = rows->front().p_star;  // d = 0
      const double move = (w + 1) * g;
      if (move < 2.0 - 1e-9) {
        EXPECT_LT(p_star, 1e-6) << "g " << g << " W " << w;
      } else if (move > 2.0 + 1e-9) {
        EXPECT_GT(p_star, 0.05) << "g " << g << " W " << w;  // 0.23 at g 0.5, W 4
      }
      EXPECT_GE(p_star, shorter) << "g " << g << " W " << w;
      EXPECT_LE(p_star, hold + 1e-9) << "g " << g << " W " << w;
      shorter = p_star;
    }
  }
  c.gains = {1.0};
  c.on_loss.timeout_periods = kMaxExactTimeoutPeriods + 1;
  EXPECT_EQ(ComputeStability(c).error().where, "timeout_periods");
}

// The Monte-Carlo fleet metric over `runs` runs (sum of J over sum of |delta(0)|^2) with its
// delta-method 95% CI; `run(r, layout)` is run r on the layout of stream (seed, LAYOUT, r).
struct FleetEstimate {
  double ratio, ci;
};
FleetEstimate MonteCarloFleetAuc(
    int robots, int runs, std::uint64_t seed,
    const std::function<RunMetrics(int, const std::vector<Point2>&)>& run) {
  std::vector<double> a(runs), b(runs);
  for (int r = 0; r < runs; ++r) {
    core::RandomStream layout_rng = LayoutStream(seed, r);
    const auto layout = UniformSquareLayout(robots, 20.0, layout_rng);
    const RunMetrics m = run(r, layout);
    for (int i = 0; i < robots; ++i) {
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
  return {ratio, EstimateMean(residual).ci95};  // delta method for a ratio of means
}

// The same for the timed (per-packet) kernel on a measured link, 400 runs of 20 robots.
FleetEstimate TimedMonteCarloFleetAuc(const ConsensusModel& model, const MeasuredLink& link,
                                      std::uint64_t seed) {
  const std::vector<LoopParams> unused{LoopParams::SingleP(0, 1.0)};
  return MonteCarloFleetAuc(20, 400, seed, [&](int r, const std::vector<Point2>& layout) {
    core::RandomLanes rng(seed, {kLoopStream, static_cast<std::uint64_t>(r)});
    return SimulateTimedRun(model, {&layout, nullptr, &unused}, link, rng);
  });
}

// A law of atoms (value [s], weight), for the brute force below.
class AtomLaw final : public network::DelayLaw {
 public:
  explicit AtomLaw(std::vector<network::UniformPiece> atoms) : atoms_(std::move(atoms)) {}
  double Cdf(double d) const override {
    double p = 0;
    for (const auto& a : atoms_) p += a.lower <= d ? a.weight : 0.0;
    return p;
  }
  double Sample(core::RandomStream&) const override { return atoms_.front().lower; }
  double Quantile(double) const override { return atoms_.front().lower; }
  std::string Describe() const override { return "atoms"; }
  std::vector<network::UniformPiece> Pieces() const override { return atoms_; }

 private:
  std::vector<network::UniformPiece> atoms_;
};

std::shared_ptr<const network::DelayLaw> Atoms(std::vector<std::pair<double, double>> ms_weight) {
  std::vector<network::UniformPiece> atoms;
  for (auto [ms, w] : ms_weight) atoms.push_back({ms * 1e-3, ms * 1e-3, w});
  return std::make_shared<AtomLaw>(std::move(atoms));
}

// Per-packet delays: a measured link of atoms (UL 1, 3, 8 ms; D_back 0.5 ms; DL 0.5, 2.5 ms),
// loops of 2, 4, 6, 9 ms applied at their arrival and 11 ms dropped as late. The brute force
// enumerates every robot's loop in every period (6 outcomes); the exact engine sees only the
// first three moments of the arrival instant (a two-point rule), which must suffice. Hold and
// zero (a missed period ends with no command), a short last period that a 9 ms loop outlasts.
TEST(ExactFleetAuc, PerPacketDelaysEqualABruteForceOverEveryArrival) {
  MeasuredLink link;
  link.uplink = Atoms({{1, 0.5}, {3, 0.3}, {8, 0.2}});
  link.backhaul = Atoms({{0.5, 1.0}});
  link.downlink = Atoms({{0.5, 0.6}, {2.5, 0.4}});
  link.q_ul = 0.95, link.q_dl = 0.9;
  const double a = link.q_ul * link.q_dl;
  const std::vector<Spec> specs{{1 - link.q_ul, false, false, 1.0},
                                {link.q_ul - a + a * 0.08, true, false, 1.0},  // lost or late
                                {a * 0.30, true, true, 0.002},
                                {a * 0.38, true, true, 0.004},
                                {a * 0.12, true, true, 0.006},
                                {a * 0.12, true, true, 0.009}};
  const double tau = 0.010;
  for (auto [len_last_ms, hold] : {std::pair{7.0, true}, {10.0, false}, {4.0, false}}) {
    const int n = 2, periods = 3;
    const double kappa = 1.0 / (n * tau);
    const core::TimeNs horizon = 20 * core::kNsPerMs + static_cast<core::TimeNs>(len_last_ms * 1e6);
    const auto model =
        Model(n, kappa, horizon, hold ? OnLossConfig::Mode::kHold : OnLossConfig::Mode::kZero);
    const auto law = MeasuredLoopLaw(model.config(), link);
    ASSERT_TRUE(law.ok()) << law.error().What();
    double delivered = 0;  // the instants' probabilities: P(the command takes effect)
    for (const SwitchNode& node : law->instants(tau)) delivered += node.prob;
    EXPECT_NEAR(delivered, a * 0.92, 1e-15);
    EXPECT_NEAR(law->late, a * 0.08, 1e-15);
    const auto exact = ExactFleetAuc(model, *law, 20.0);
    ASSERT_TRUE(exact.ok()) << exact.error().What();
    const Brute b = Enumerate(CompleteGains(n, kappa), {specs}, periods, tau, len_last_ms * 1e-3,
                              Held(hold), UnitLayouts(n));
    EXPECT_NEAR(exact->fleet_auc, b.Ratio(), 1e-12 * b.Ratio())
        << "last " << len_last_ms << " hold " << hold;
  }
}

// What the exact method cannot take is refused by name: a command applied in a later period
// (apply_if_newer past the period), a law that is not piecewise uniform, a graph other than
// the complete one. A deadline within the period makes apply_if_newer exact again.
TEST(ExactFleetAuc, PerPacketDelaysRefuseWhatTheyDoNotCover) {
  MeasuredLink link;
  link.uplink = Atoms({{4, 1.0}});
  link.backhaul = Atoms({{0.5, 1.0}});
  link.downlink = Atoms({{6, 1.0}});  // loops of 10.5 ms
  ConsensusConfig c;
  c.robots = 4;
  c.late_command = LateCommand::kApplyIfNewer;
  auto refused = MeasuredLoopLaw(c, link);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().where, "late_command");
  EXPECT_NE(refused.error().message.find("10.5 ms"), std::string::npos) << refused.error().What();
  c.command_deadline_ns = 10 * core::kNsPerMs;
  const auto within = MeasuredLoopLaw(c, link);
  ASSERT_TRUE(within.ok());
  EXPECT_TRUE(within->instants(0.010).empty());  // every loop later than the deadline
  EXPECT_EQ(within->late, 1.0);
  network::DelayLawConfig gaussian;
  link.uplink = *network::MakeDelayLaw(gaussian);
  c.late_command = LateCommand::kDrop;
  const auto smooth = MeasuredLoopLaw(c, link);
  ASSERT_FALSE(smooth.ok());
  EXPECT_EQ(smooth.error().where, "uplink.law");
  link.uplink = Atoms({{1, 1.0}});
  c.topology.kind = TopologyKind::kRing;
  const auto model = *ConsensusModel::Make(c);
  const auto ring = ExactFleetAuc(model, *MeasuredLoopLaw(c, link), 20.0);
  ASSERT_FALSE(ring.ok());
  EXPECT_EQ(ring.error().where, "topology");
}

// One robot's loop in one period for the brute force: probability, uplink through, command
// delivered (downlink through), loop delay [s].
struct LateLoop {
  double prob;
  bool ul_ok, dl_ok;
  double delay;
};

struct Sums {
  double num = 0.0, den = 0.0;  // E[sum_i J_i], E[sum_i |delta_i(0)|^2] per unit variance
};

// An independent brute force of the timed loop (docs/model.md §4b), one coordinate, in closed
// form: every robot's loop in every period, each sequence run from every unit layout e_j
// (positions i.i.d. with unit variance: E[x^T Q x] = trace Q for a shift-invariant Q).
Sums BruteForce(int n, double kappa, double tau, double last, int periods, bool hold,
                double deadline, const std::vector<LateLoop>& loops) {
  Sums out;
  const int per = static_cast<int>(loops.size());
  std::int64_t sequences = 1;
  for (int k = 0; k < n * periods; ++k) sequences *= per;
  const double horizon = tau * (periods - 1) + last;
  for (std::int64_t seq = 0; seq < sequences; ++seq) {
    std::vector<int> pick(n * periods);
    double prob = 1.0;
    std::int64_t rest = seq;
    for (int& p : pick) {
      p = static_cast<int>(rest % per);
      rest /= per;
      prob *= loops[p].prob;
    }
    if (prob == 0.0) continue;
    for (int j = 0; j < n; ++j) {
      std::vector<double> x(n, 0.0), h(n, 0.0), c(n, 0.0), s2(n, 0.0), s1(n, 0.0);
      x[j] = h[j] = 1.0;
      const std::vector<double> x0 = x;
      struct Command {
        double at;
        int period;
        double value;
      };
      std::vector<std::vector<Command>> queue(n);
      std::vector<int> applied(n, -1);
      for (int k = 0; k < periods; ++k) {
        const double t0 = k * tau, len = k + 1 == periods ? last : tau;
        for (int i = 0; i < n; ++i) {
          if (loops[pick[k * n + i]].ul_ok) h[i] = x[i];
        }
        double sum = 0.0;
        for (double v : h) sum += v;
        for (int i = 0; i < n; ++i) {
          const LateLoop& l = loops[pick[k * n + i]];
          if (l.ul_ok && l.dl_ok && l.delay <= deadline) {
            queue[i].push_back({t0 + l.delay, k, kappa * (sum - n * h[i])});
          }
        }
        for (int i = 0; i < n; ++i) {
          std::vector<Command>& q = queue[i];
          std::stable_sort(q.begin(), q.end(), [](const Command& a, const Command& b) {
            return a.at != b.at ? a.at < b.at : a.period < b.period;
          });
          double t = t0;
          bool took = false;
          auto move = [&](double until) {
            const double d = until - t;
            s2[i] += x[i] * x[i] * d + x[i] * c[i] * d * d + c[i] * c[i] * d * d * d / 3.0;
            s1[i] += x[i] * d + c[i] * d * d / 2.0;
            x[i] += c[i] * d;
            t = until;
          };
          while (!q.empty() && q.front().at < t0 + len - 1e-15) {
            const Command cmd = q.front();
            q.erase(q.begin());
            move(std::max(cmd.at, t0));
            if (cmd.period > applied[i]) {
              applied[i] = cmd.period, c[i] = cmd.value, took = true;
            }
          }
          move(t0 + len);
          if (!took && !hold) c[i] = 0.0;
        }
      }
      double m = 0.0;
      for (double v : x) m += v / n;
      for (int i = 0; i < n; ++i) {
        out.num += prob * (s2[i] - 2.0 * m * s1[i] + m * m * horizon);
        out.den += prob * (x0[i] - m) * (x0[i] - m);
      }
    }
  }
  return out;
}

ConsensusModel LateModel(int n, double kappa, core::TimeNs horizon_ns, bool hold,
                         core::TimeNs deadline_ns) {
  ConsensusConfig c;
  c.robots = n;
  c.kappa = kappa;
  c.horizon_ns = horizon_ns;
  c.on_loss.mode = hold ? OnLossConfig::Mode::kHold : OnLossConfig::Mode::kZero;
  c.late_command = LateCommand::kApplyIfNewer;
  c.command_deadline_ns = deadline_ns;
  return *ConsensusModel::Make(c);
}

// Commands applied in the next period, exactly: a link of atoms whose loops take 4 ms (in
// the period), 14 ms (applied 4 ms into the next one, where it ties with the next own command at
// 4 ms: applied oldest first) and 17 ms (past a 16 ms deadline), with
// losses on both directions. Every sequence of every robot's loops over three periods (the last
// one short) is enumerated: 4 robots (pairs conditioned on two other robots' modes occur), hold
// and zero.
TEST(ExactLateFleetAuc, EqualsABruteForceOverEverySequenceOfArrivals) {
  const double tau = 0.010;
  struct Case {
    int n;
    std::vector<std::pair<double, double>> ul_ms;
    double q_ul, q_dl;
    double deadline_ms;
  };
  for (const Case& k : {Case{4, {{4, 0.6}, {14, 0.4}}, 0.9, 1.0, 0.0},
                        Case{3, {{4, 0.5}, {14, 0.3}, {17, 0.2}}, 0.9, 0.95, 16.0}}) {
    MeasuredLink link;
    link.uplink = Atoms(k.ul_ms);
    link.backhaul = Atoms({{0, 1.0}});
    link.downlink = Atoms({{0, 1.0}});
    link.q_ul = k.q_ul, link.q_dl = k.q_dl;
    std::vector<LateLoop> loops{{1 - k.q_ul, false, false, 0.0}};
    if (k.q_dl < 1.0) loops.push_back({k.q_ul * (1 - k.q_dl), true, false, 0.0});
    for (auto [ms, w] : k.ul_ms) loops.push_back({k.q_ul * k.q_dl * w, true, true, ms * 1e-3});
    for (const bool hold : {true, false}) {
      const double kappa = 0.8 / (k.n * tau), last = 0.006;
      const core::TimeNs deadline_ns = static_cast<core::TimeNs>(k.deadline_ms * 1e6);
      const auto model = LateModel(k.n, kappa, 26 * core::kNsPerMs, hold, deadline_ns);
      const auto law = MeasuredLateLoopLaw(model.config(), link);
      ASSERT_TRUE(law.ok()) << law.error().What();
      const auto exact = ExactModalFleetAuc(model, *law, 20.0);
      ASSERT_TRUE(exact.ok()) << exact.error().What();
      const Sums b = BruteForce(k.n, kappa, tau, last, 3, hold,
                                k.deadline_ms > 0 ? k.deadline_ms * 1e-3 : 1.0, loops);
      EXPECT_NEAR(exact->fleet_auc, b.num / b.den, 1e-10 * b.num / b.den)
          << "n " << k.n << " hold " << hold;
      // The late commands matter here: dropping them (the within-period form) is far off.
      ConsensusConfig drop = model.config();
      drop.late_command = LateCommand::kDrop;
      const auto dropped =
          ExactFleetAuc(*ConsensusModel::Make(drop), *MeasuredLoopLaw(drop, link), 20.0);
      EXPECT_GT(std::abs(dropped->fleet_auc / exact->fleet_auc - 1.0), 0.01);
    }
  }
}

// The largest modulus against spectra set by hand: q = V D V^-1, V the identity plus small
// fixed entries, D of 2 x 2 rotation-scalings (complex pairs) and reals, of rank 33 and the rest
// zero, as the late form's maps are. At 131 coordinates (on the range) and 23 (all of them): a
// real eigenvalue above a complex pair at 0.978 of it (the shipped scene's late point), and a
// complex pair on top of a real eigenvalue just below it. Then a rank-one map, whose one
// nonzero eigenvalue is its trace (an Arnoldi solver read 0.66 as 8.39), and the zero map.
TEST(LargestModulus, FindsTheLargestOfASpectrumSetByHand) {
  struct Case {
    int n;
    double real, pair;  // the two largest moduli
  };
  for (const Case c : {Case{131, 1.1117, 1.0874}, Case{131, 1.19, 1.2}, Case{23, 0.9, 0.95},
                       Case{131, 0.45, 0.3}}) {
    const int rows = std::min(35, c.n);  // the blocks lie in the first rows: rank 33, or 21
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(c.n, c.n);
    d(0, 0) = c.real;
    auto pair = [&](int at, double modulus, double angle) {
      d(at, at) = d(at + 1, at + 1) = modulus * std::cos(angle);
      d(at, at + 1) = -modulus * std::sin(angle);
      d(at + 1, at) = modulus * std::sin(angle);
    };
    pair(1, c.pair, 1.7);
    for (int k = 3; k + 2 < rows; k += 3) {  // a pair at k, a real at k + 2
      pair(k, 0.37 * (1.0 - 0.01 * k), 0.3 * k);
      d(k + 2, k + 2) = -0.2 + 0.005 * k;
    }
    Eigen::MatrixXd v = Eigen::MatrixXd::Identity(c.n, c.n);
    for (int i = 0; i < c.n; ++i) {
      for (int j = 0; j < c.n; ++j) v(i, j) += 0.3 * std::sin(1.0 + 7.0 * i + 3.0 * j) / c.n;
    }
    const Eigen::MatrixXd q = v * d * v.inverse();
    const double largest = std::max(c.real, c.pair);
    EXPECT_NEAR(LargestModulus(q), largest, 1e-12 * largest) << c.n << " " << c.real;
  }
  const Eigen::MatrixXd rank_one =
      Eigen::VectorXd::LinSpaced(60, 0.1, 1.0) * Eigen::RowVectorXd::Constant(60, 0.02);
  EXPECT_NEAR(LargestModulus(rank_one), 0.66, 1e-14);  // 0.02 (0.1 + ... + 1.0), 60 terms
  EXPECT_EQ(LargestModulus(Eigen::MatrixXd::Zero(60, 60)), 0.0);
}

// The radius against a closed form: when every loop takes tau + d (nothing lost), the command
// of period k - 1 takes effect d into period k, so each robot's disagreement follows
// e(k+1) = e(k) - kappa N ((tau - d) e(k-1) + d e(k-2)), and the second moments' radius is the
// square of the largest root of z^3 - z^2 + kappa N (tau - d) z + kappa N d (a real root by
// bisection, the other two from the quadratic left: not the moment map). At kappa N tau = 0.8, d =
// 4 ms the roots are 0.6706 +- 0.6985i and -0.3413 (numpy.roots), a radius of 0.9377; at 1.2 the
// pair's modulus is 1.118 and the loop unstable.
TEST(ExactLateFleetAuc, RadiusIsTheSquaredRootOfTheDelayedLoop) {
  const double tau = 0.010, d = 0.004;
  MeasuredLink link;
  link.uplink = Atoms({{(tau + d) * 1e3, 1.0}});
  link.backhaul = Atoms({{0, 1.0}});
  link.downlink = Atoms({{0, 1.0}});
  link.q_ul = link.q_dl = 1.0;
  for (const double gain : {0.8, 1.2}) {
    const int n = 6;
    const auto model = LateModel(n, gain / (n * tau), core::kNsPerS, true, 0);
    const auto law = MeasuredLateLoopLaw(model.config(), link);
    ASSERT_TRUE(law.ok()) << law.error().What();
    const double b = gain / tau * (tau - d), c = gain / tau * d;  // z^3 - z^2 + b z + c
    double lo = -2.0, hi = 2.0;  // the cubic is negative at -2, positive at 2
    for (int i = 0; i < 200; ++i) {
      const double z = (lo + hi) / 2.0;
      (z * z * z - z * z + b * z + c < 0.0 ? lo : hi) = z;
    }
    const double r = lo, s1 = r - 1.0, s0 = b + r * (r - 1.0);  // z^2 + s1 z + s0 is left
    const std::complex<double> disc = std::sqrt(std::complex<double>(s1 * s1 - 4.0 * s0));
    const double root =
        std::max({std::abs(r), std::abs((-s1 + disc) / 2.0), std::abs((-s1 - disc) / 2.0)});
    const auto radius = ModalMeanSquareRadius(model, *law);
    ASSERT_TRUE(radius.ok()) << radius.error().What();
    // |z|^2 of the pair is a multiple eigenvalue of the moment map (z zbar, and the moments
    // conditioned on modes repeat it), which rounding can move by up to about sqrt(eps): the QR
    // iteration on all the map's coordinates was 7e-10 off, on its range it is within 3e-13.
    EXPECT_NEAR(*radius, root * root, 1e-12) << "kappa N tau " << gain;
    if (gain == 0.8) {
      EXPECT_NEAR(root * root, 0.93771, 1e-5);
    }
    EXPECT_EQ(*radius > 1.0, gain > 1.0);
  }
}

// A law of piecewise-uniform bins, as a bins CSV file (lower_ms,upper_ms,weight rows).
std::shared_ptr<const network::DelayLaw> bins(const std::string& name, const std::string& rows) {
  const std::string path = ::testing::TempDir() + "/qocsim_moments_" + name + ".csv";
  std::ofstream(path) << "lower_ms,upper_ms,weight\n" << rows;
  network::DelayLawConfig law;
  law.kind = network::DelayLawKind::kEmpirical;
  law.histogram_csv = path;
  return *network::MakeDelayLaw(law);
}

// Measured laws as the files give them (piecewise-uniform bins), loops of 0.5 to 1.4 periods
// under drop and under a 9 ms deadline: the timed Monte-Carlo kernel (per-packet draws, its own
// code) lies within its CI of the exact value.
TEST(ExactFleetAuc, PerPacketDelaysAgreeWithTheTimedMonteCarlo) {
  MeasuredLink link;
  link.uplink = bins("ul", "1,2,0.3\n2,4,0.5\n4,9,0.2\n");
  link.backhaul = bins("back", "0.2,0.4,0.7\n0.4,1.5,0.3\n");
  link.downlink = bins("dl", "1,1.5,0.6\n1.5,4,0.4\n");
  link.q_ul = 0.98, link.q_dl = 0.97;
  for (auto [late, deadline_ms] :
       {std::pair{LateCommand::kDrop, 0}, {LateCommand::kApplyIfNewer, 9}}) {
    ConsensusConfig config;
    config.robots = 20;
    config.kappa = 0.7 / (20 * 0.010);
    config.late_command = late;
    config.command_deadline_ns = deadline_ms * core::kNsPerMs;
    config.horizon_ns = core::kNsPerS;
    const auto model = *ConsensusModel::Make(config);
    const auto law = MeasuredLoopLaw(config, link);
    ASSERT_TRUE(law.ok()) << law.error().What();
    const auto exact = ExactFleetAuc(model, *law, 20.0);
    ASSERT_TRUE(exact.ok());
    EXPECT_LT(exact->ms_radius, 1.0);
    const auto [ratio, ci] = TimedMonteCarloFleetAuc(model, link, 11);
    EXPECT_NEAR(ratio, exact->fleet_auc, ci) << ToString(late);
    EXPECT_LT(ci, 0.05 * exact->fleet_auc);
  }
}

// What the late form cannot take is refused by name: a loop past two periods (the message says
// the deadline that would make it exact), late_command drop (the within-period form's), a graph
// other than the complete one.
TEST(ExactLateFleetAuc, RefusesWhatItDoesNotCover) {
  MeasuredLink link;
  link.uplink = Atoms({{4, 0.5}, {25, 0.5}});
  link.backhaul = Atoms({{0, 1.0}});
  link.downlink = Atoms({{0, 1.0}});
  ConsensusConfig c;
  c.robots = 4;
  c.late_command = LateCommand::kApplyIfNewer;
  const auto past = MeasuredLateLoopLaw(c, link);
  ASSERT_FALSE(past.ok());
  EXPECT_EQ(past.error().where, "late_command");
  EXPECT_NE(past.error().message.find("command_deadline of at most 20 ms"), std::string::npos)
      << past.error().What();
  c.command_deadline_ns = 20 * core::kNsPerMs;
  const auto within = MeasuredLateLoopLaw(c, link);
  ASSERT_TRUE(within.ok()) << within.error().What();
  EXPECT_NEAR(within->late_share(), 0.5, 1e-15);  // the 25 ms loops, past the deadline
  c.topology.kind = TopologyKind::kRing;
  const auto ring = ExactModalFleetAuc(*ConsensusModel::Make(c), *within, 20.0);
  ASSERT_FALSE(ring.ok());
  EXPECT_EQ(ring.error().where, "topology");
  c.late_command = LateCommand::kDrop;
  EXPECT_EQ(MeasuredLateLoopLaw(c, link).error().where, "late_command");
}

// on_loss timeout W, exactly: the command in W + 1 slots by the periods it missed in a row, a
// miss in the last slot stopping the robot at the loop's switch instant. Every loss pattern of
// every robot is enumerated by the brute force (its own miss counter): 4 robots over 3 periods,
// 3 over 4, 2 over 6 (where three held periods expire), a last period that cuts the loop, a
// one-period delay whose miss instant is the period's end, and per-packet delays of atoms (the
// miss at the period's end). Each W differs from the next, and from hold and zero, by more
// than the tolerance.
TEST(ExactFleetAuc, TimeoutEqualsABruteForceOverEveryLossPattern) {
  const double tau = 0.010;
  struct Case {
    int n, periods;
    double len_last_ms, delay_ms, q_ul, p;
  };
  for (const Case& k : {Case{4, 3, 6, 4, 0.9, 0.6}, Case{3, 4, 10, 10, 0.8, 0.5},
                        Case{3, 4, 3, 7.5, 0.95, 0.7}, Case{2, 6, 10, 2, 0.7, 0.4}}) {
    const LoopParams loop{static_cast<core::TimeNs>(k.delay_ms * 1e6), k.q_ul, k.p};
    ConsensusConfig c;
    c.robots = k.n;
    c.kappa = 1.0 / (k.n * tau);
    c.horizon_ns =
        (k.periods - 1) * 10 * core::kNsPerMs + static_cast<core::TimeNs>(k.len_last_ms * 1e6);
    c.on_loss.mode = OnLossConfig::Mode::kTimeout;
    const Gains gains = CompleteGains(k.n, c.kappa);
    const auto brute = [&](OnMiss on_miss) {
      return Enumerate(gains, FixedSpecs({loop}), k.periods, tau, k.len_last_ms * 1e-3, on_miss,
                       UnitLayouts(k.n))
          .Ratio();
    };
    // A timeout of W can expire from period W + 1 on, within the period from W + 2 on (a last
    // period or a miss instant at the period's end expires it at the end).
    const int longest = k.n == 2 ? k.periods - 2 : 1;
    double shorter = brute({0});
    for (int w = 1; w <= longest; ++w) {
      c.on_loss.timeout_periods = w;
      const auto exact = ExactFleetAuc(*ConsensusModel::Make(c), loop, 20.0);
      ASSERT_TRUE(exact.ok()) << exact.error().What();
      const double expected = brute({w});
      // The brute force sums up to 3^12 patterns: its own rounding is about 1e-12.
      EXPECT_NEAR(exact->fleet_auc, expected, 1e-11 * expected) << "n " << k.n << " W " << w;
      EXPECT_GT(std::abs(shorter / expected - 1.0), 1e-9) << "n " << k.n << " W " << w;
      shorter = expected;
    }
    if (k.n == 4) {  // hold and zero are far outside the tolerance
      c.on_loss.timeout_periods = 1;
      const double one = ExactFleetAuc(*ConsensusModel::Make(c), loop, 20.0)->fleet_auc;
      for (const bool hold : {true, false}) {
        EXPECT_GT(std::abs(brute(Held(hold)) / one - 1.0), 1e-3) << "hold " << hold;
      }
    }
  }
  // Per-packet delays within the period (late commands dropped): atoms of 2, 4 and 9 ms.
  MeasuredLink link;
  link.uplink = Atoms({{1, 0.5}, {3, 0.3}, {8, 0.2}});
  link.backhaul = Atoms({{0.5, 1.0}});
  link.downlink = Atoms({{0.5, 1.0}});
  link.q_ul = 0.9, link.q_dl = 0.8;
  const double a = link.q_ul * link.q_dl;
  const std::vector<Spec> specs{{1 - link.q_ul, false, false, 1.0},
                                {link.q_ul - a, true, false, 1.0},
                                {a * 0.5, true, true, 0.002},
                                {a * 0.3, true, true, 0.004},
                                {a * 0.2, true, true, 0.009}};
  ConsensusConfig c;
  c.robots = 3;
  c.kappa = 1.0 / (3 * tau);
  c.horizon_ns = 27 * core::kNsPerMs;
  c.on_loss.mode = OnLossConfig::Mode::kTimeout;
  for (int w : {1, 2}) {
    c.on_loss.timeout_periods = w;
    const auto model = *ConsensusModel::Make(c);
    const auto within = MeasuredLoopLaw(c, link);
    ASSERT_TRUE(within.ok()) << within.error().What();
    const auto exact = ExactFleetAuc(model, *within, 20.0);
    ASSERT_TRUE(exact.ok()) << exact.error().What();
    const double expected =
        Enumerate(CompleteGains(3, c.kappa), {specs}, 3, tau, 0.007, {w}, UnitLayouts(3)).Ratio();
    EXPECT_NEAR(exact->fleet_auc, expected, 1e-12 * expected) << "W " << w;
  }
}

// What the timeout forms cannot take is refused by name: a timeout past the longest the reduced
// form is built for (by the reduced and the dense form), late commands past the period with a
// timeout (two memories). timeout 0 is zero.
TEST(ExactFleetAuc, TimeoutRefusesWhatItDoesNotCover) {
  ConsensusConfig c;
  c.robots = 4;
  c.on_loss.mode = OnLossConfig::Mode::kTimeout;
  c.on_loss.timeout_periods = kMaxExactTimeoutPeriods;
  const LoopParams loop{4 * core::kNsPerMs, 0.9, 0.6};
  const auto longest = ExactFleetAuc(*ConsensusModel::Make(c), loop, 20.0);
  ASSERT_TRUE(longest.ok()) << longest.error().What();
  EXPECT_TRUE(std::isfinite(longest->fleet_auc) && longest->ms_radius < 1.0);
  c.on_loss.timeout_periods = kMaxExactTimeoutPeriods + 1;
  const auto beyond = ExactFleetAuc(*ConsensusModel::Make(c), loop, 20.0);
  ASSERT_FALSE(beyond.ok());
  EXPECT_EQ(beyond.error().where, "timeout_periods");
  EXPECT_EQ(MeanSquareRadius(*ConsensusModel::Make(c), loop).error().where, "timeout_periods");
  c.topology.kind = TopologyKind::kRing;
  EXPECT_EQ(ExactFleetAuc(*ConsensusModel::Make(c), loop, 20.0).error().where, "timeout_periods");
  c.on_loss.timeout_periods = 1;
  c.topology.kind = TopologyKind::kComplete;
  MeasuredLink link;
  link.uplink = Atoms({{4, 0.5}, {14, 0.5}});
  link.backhaul = Atoms({{0, 1.0}});
  link.downlink = Atoms({{0, 1.0}});
  c.late_command = LateCommand::kApplyIfNewer;
  EXPECT_EQ(MeasuredLateLoopLaw(c, link).error().where, "on_loss");
  c.on_loss.timeout_periods = 0;
  c.late_command = LateCommand::kDrop;
  const auto zero_like = ExactFleetAuc(*ConsensusModel::Make(c), loop, 20.0);
  ASSERT_TRUE(zero_like.ok()) << zero_like.error().What();
  c.on_loss.mode = OnLossConfig::Mode::kZero;
  EXPECT_EQ(zero_like->fleet_auc, ExactFleetAuc(*ConsensusModel::Make(c), loop, 20.0)->fleet_auc);
}

// Measured laws as files give them (piecewise-uniform bins), loops of 0.5 to 1.9 periods, under
// apply_if_newer (no deadline) and with an 18 ms deadline: the timed Monte-Carlo kernel (its own
// code, per-packet draws) lies within its CI of the exact value (whose pair region comes from
// the composite rule over the own instant), and dropping the late commands does not.
TEST(ExactLateFleetAuc, AgreesWithTheTimedMonteCarloOnPiecewiseUniformLaws) {
  MeasuredLink link;
  link.uplink = bins("late_ul", "1,3,0.3\n3,6,0.4\n6,12,0.3\n");
  link.backhaul = bins("late_back", "0.2,0.4,0.7\n0.4,1.5,0.3\n");
  link.downlink = bins("late_dl", "1,2,0.6\n2,5,0.4\n");
  link.q_ul = 0.98, link.q_dl = 0.97;
  for (const int deadline_ms : {0, 18}) {
    ConsensusConfig config;
    config.robots = 20;
    config.kappa = 0.5 / (20 * 0.010);
    config.late_command = LateCommand::kApplyIfNewer;
    config.command_deadline_ns = deadline_ms * core::kNsPerMs;
    config.horizon_ns = core::kNsPerS;
    const auto model = *ConsensusModel::Make(config);
    const auto law = MeasuredLateLoopLaw(config, link);
    ASSERT_TRUE(law.ok()) << law.error().What();
    EXPECT_GT(law->carried(), 0.2);  // a quarter of the commands arrive in the next period
    const auto exact = ExactModalFleetAuc(model, *law, 20.0);
    ASSERT_TRUE(exact.ok());
    EXPECT_LT(exact->ms_radius, 1.0);
    const auto [ratio, ci] = TimedMonteCarloFleetAuc(model, link, 5);
    EXPECT_NEAR(ratio, exact->fleet_auc, ci) << "deadline " << deadline_ms;
    EXPECT_LT(ci, 0.05 * exact->fleet_auc);
    // Dropping the late commands instead is outside the CI: the late form is what is measured.
    ConsensusConfig drop = config;
    drop.late_command = LateCommand::kDrop;
    const auto dropped =
        ExactFleetAuc(*ConsensusModel::Make(drop), *MeasuredLoopLaw(drop, link), 20.0);
    EXPECT_GT(std::abs(dropped->fleet_auc - ratio), 3 * ci);
    // The composite rule of the pair region has converged at its default cells: 16 times as
    // many change the AUC by less than 1e-9 of it, the race's share by less than 1e-5 (it
    // reads the pair's moments directly; the AUC through a small part of the map).
    const auto fine = MeasuredLateLoopLaw(config, link, 16 * kLatePairCells);
    EXPECT_NEAR(ExactModalFleetAuc(model, *fine, 20.0)->fleet_auc, exact->fleet_auc,
                1e-9 * exact->fleet_auc);
    EXPECT_NEAR(fine->out_of_order_share(), law->out_of_order_share(),
                1e-5 * law->out_of_order_share());
    EXPECT_GT(law->out_of_order_share(), 0.01);  // the race is not negligible here
  }
}

// The Monte-Carlo kernel's fleet metric (sum of J over sum of |delta(0)|^2, over runs) lies
// within its confidence interval of the exact value at mean-square-stable lossy points: the
// reduced form on the complete graph, the dense one on a ring.
class MonteCarloAgrees : public ::testing::TestWithParam<TopologyKind> {};

TEST_P(MonteCarloAgrees, WithinItsConfidenceInterval) {
  ConsensusConfig config;
  config.robots = 20;
  config.kappa = 1.0 / (20 * 0.010);
  config.topology.kind = GetParam();
  const auto model = *ConsensusModel::Make(config);
  const std::vector<LoopParams> points{LoopParams::Decomposed(0, 0.99, 0.9, 0.99),
                                       LoopParams::Decomposed(3'000'000, 0.99, 0.8, 0.99),
                                       LoopParams::Decomposed(6'000'000, 0.9, 0.9, 0.95),
                                       LoopParams::SingleP(0, 0.8),
                                       LoopParams::SingleP(2'000'000, 0.9),
                                       LoopParams::SingleP(5'000'000, 0.95)};
  for (std::size_t j = 0; j < points.size(); ++j) {
    const auto exact = ExactFleetAuc(model, points[j], 20.0);
    ASSERT_TRUE(exact.ok());
    const std::vector<LoopParams> loops{points[j]};
    const auto [ratio, ci] =
        MonteCarloFleetAuc(20, 400, 7, [&](int r, const std::vector<Point2>& layout) {
          core::RandomLanes rng(7, {kLoopStream, j, static_cast<std::uint64_t>(r)});
          return SimulateRun(model, {&layout, nullptr, &loops}, rng);
        });
    EXPECT_NEAR(ratio, exact->fleet_auc, ci) << "point " << j;
    EXPECT_LT(ci, 0.2 * exact->fleet_auc) << "point " << j;
  }
}
INSTANTIATE_TEST_SUITE_P(ExactFleetAuc, MonteCarloAgrees,
                         ::testing::Values(TopologyKind::kComplete, TopologyKind::kRing));

}  // namespace
}  // namespace qocsim::control
