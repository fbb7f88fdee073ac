#include "studies/paper.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>

namespace qocsim::studies {
namespace {

using scheduler::ReliabilityRule;

// A hand-made evaluation: per (distribution, pattern, scheme) a simulated QoC, CI, delay and
// energy, for one rule; the fleet metric's QoC is the same unless `fleet` says otherwise.
using Key = std::tuple<std::string, std::string, int>;

PaperResults Results(const std::map<Key, std::tuple<double, double, double, double>>& cases,
                     const std::map<Key, double>& fleet = {}) {
  PaperResults r;
  r.config.rules = {ReliabilityRule::kAlloc};
  for (const auto& [key, v] : cases) {
    PaperCase c{};
    c.rule = ReliabilityRule::kAlloc;
    std::tie(c.distribution, c.pattern, c.scheme) = key;
    std::tie(c.eval.qoc_sim_mean, c.eval.qoc_sim_ci95, c.eval.delay_mean_ms, c.eval.energy_mean) =
        v;
    c.eval.energy_mean_stable = c.eval.energy_mean;
    c.eval.qoc_fleet_sim = fleet.count(key) ? fleet.at(key) : c.eval.qoc_sim_mean;
    c.eval.qoc_fleet_sim_ci95 = c.eval.qoc_sim_ci95;
    r.cases.push_back(c);
  }
  return r;
}

const Claim& Find(const std::vector<Claim>& claims, const std::string& id,
                  const std::string& scope) {
  for (const Claim& c : claims) {
    if (c.id == id && c.scope == scope) return c;
  }
  ADD_FAILURE() << "no claim " << id << " on " << scope;
  static const Claim none{};
  return none;
}

// The paper's picture, on every pattern: d1 alike but 3, d2 1 > 4 > 2 (on UUUDD only just, where
// 1 ~ 2 ~ 4), delays 3 > 1 > 2 = 4 with 1 within 1 ms of them, energy 1 below 4 by 25%.
TEST(PaperClaims, TheyHoldWhereThePaperSaysAndTheNumbersAreKept) {
  std::map<std::tuple<std::string, std::string, int>, std::tuple<double, double, double, double>>
      cases;
  for (const std::string pat : {"UDUUD", "UUDUD", "UUUDD"}) {
    const double gap = pat == "UUUDD" ? 0.012 : 0.2;
    cases[{"d1", pat, 1}] = {0.90, 0.005, 2.0, 75.0};
    cases[{"d1", pat, 2}] = {0.89, 0.005, 1.5, 80.0};
    cases[{"d1", pat, 3}] = {0.10, 0.005, 10.0, 90.0};
    cases[{"d1", pat, 4}] = {0.90, 0.005, 1.5, 100.0};
    cases[{"d2", pat, 1}] = {0.95, 0.005, 2.5, 75.0};
    cases[{"d2", pat, 2}] = {0.95 - 2 * gap, 0.005, 1.6, 80.0};
    cases[{"d2", pat, 3}] = {0.10, 0.005, 10.0, 90.0};
    cases[{"d2", pat, 4}] = {0.95 - gap, 0.005, 1.6, 100.0};
  }
  const auto claims = EvaluateClaims(Results(cases));
  EXPECT_EQ(claims.size(), 2 * (3 * (1 + 4 + 1) + 2u));  // the paper's metric, then the fleet's
  for (const Claim& c : claims) EXPECT_EQ(c.verdict, Verdict::kHolds) << c.id << " " << c.scope;
  EXPECT_TRUE(VerdictChanges(claims).empty());
  const Claim& energy = Find(claims, "energy.saving", "all");
  ASSERT_FALSE(energy.numbers.empty());
  EXPECT_EQ(energy.numbers.back().name, "largest saving");
  EXPECT_DOUBLE_EQ(energy.numbers.back().value, 25.0);
  EXPECT_EQ(energy.note, "the largest saving, 25.0%, is below the paper's 32%");
  const Claim& tdd = Find(claims, "d2.tdd_advantage", "all");
  EXPECT_NEAR(tdd.numbers[2].value, 0.012, 1e-12);  // UUUDD: Q1 - max(Q2, Q4)
  // Scheme 1's fleet QoC on UUDUD at d2 below scheme 4's: the claims that read it change, only
  // they.
  const auto changed = EvaluateClaims(Results(cases, {{{"d2", "UUDUD", 1}, 0.70}}));
  std::vector<std::string> ids;
  for (const Claim* c : VerdictChanges(changed)) ids.push_back(c->id + " " + c->scope);
  EXPECT_EQ(ids, (std::vector<std::string>{"d2.scheme1_best UUDUD", "d2.scheme4_between UUDUD",
                                           "d2.tdd_advantage all"}));
}

// What the tests decide, as the claims say it: a gap within the CIs is inconclusive; "unchanged"
// has an absolute floor (0.0000 against 0.0047 is unchanged); "2 and 4 lowest" fails when 4 is far
// above 2 and 1; the TDD claim's "1 ~ 2 ~ 4 on UUUDD" half is tested; the saving is compared with
// the paper's 32%.
TEST(PaperClaims, TestsDecideWhatTheClaimsSay) {
  std::map<std::tuple<std::string, std::string, int>, std::tuple<double, double, double, double>>
      cases;
  for (const std::string pat : {"UDUUD", "UUDUD", "UUUDD"}) {
    cases[{"d1", pat, 1}] = {0.90, 0.005, 2.0, 57.0};
    cases[{"d1", pat, 2}] = {0.89, 0.005, 1.5, 80.0};
    cases[{"d1", pat, 3}] = {0.0, 0.0, 10.0, 90.0};
    cases[{"d1", pat, 4}] = {0.90, 0.005, 1.5, 100.0};
    cases[{"d2", pat, 1}] = {0.95, 0.02, 2.7, 75.0};     // 0.01 above Q4, CIs 0.02: inconclusive
    cases[{"d2", pat, 2}] = {0.40, 0.005, 1.675, 80.0};  // UUUDD: S2 = 0.4 where S1 = S4
    cases[{"d2", pat, 3}] = {0.0047, 0.001, 10.0, 90.0};
    cases[{"d2", pat, 4}] = {0.94, 0.02, 3.675, 100.0};  // D4 far above D2 and D1
  }
  const auto claims = EvaluateClaims(Results(cases));
  std::map<std::string, Verdict> first;
  std::map<std::string, std::string> notes;
  for (const Claim& c : claims) first.emplace(c.id, c.verdict), notes.emplace(c.id, c.note);
  EXPECT_EQ(first["d2.scheme1_best"], Verdict::kInconclusive);
  EXPECT_EQ(first["d2.scheme3_unchanged"], Verdict::kHolds);
  EXPECT_EQ(first["d2.mean_delay_order"], Verdict::kDoesNotHold);
  EXPECT_EQ(first["d2.tdd_advantage"], Verdict::kDoesNotHold);  // 1 ~ 2 ~ 4 fails on UUUDD
  EXPECT_EQ(first["energy.saving"], Verdict::kHolds);
  EXPECT_EQ(notes["energy.saving"], "the largest saving, 43.0%, exceeds the paper's 32%");
}

// The AUC-curve claim on a distribution's table: it holds on curves shaped as the paper says
// (a diverging point, an infinite AUC, is outside the stable region it is judged on) and fails
// when the deterministic curve dips.
TEST(PaperClaims, TheAucCurveClaimReadsTheTable) {
  auto table = [](double dip) {
    control::QocTable t;
    auto row = [&](control::Curve curve, double d_ms, double p, double auc) {
      control::TableRow r;
      r.curve = curve;
      r.d_e2e_ns = static_cast<core::TimeNs>(d_ms * 1e6);
      r.p = p;
      r.auc_mean = auc;
      t.rows.push_back(r);
    };
    const double det[] = {0.01, 0.02, 0.03 - dip, 0.05}, sto[] = {2.0, 0.5, 0.04, 0.051};
    for (int k = 0; k < 4; ++k) row(control::Curve::kDeterministic, 2.0 * k, 1.0, det[k]);
    const double rel[] = {2.0, std::numeric_limits<double>::infinity(), 0.3, 0.01};
    for (int k = 0; k < 4; ++k) row(control::Curve::kReliability, 0.0, k / 3.0, rel[k]);
    for (int k = 0; k < 4; ++k) row(control::Curve::kStochastic, 2.0 * k, 0.9, sto[k]);
    return t;
  };
  for (const double dip : {0.0, 0.02}) {
    PaperResults r = Results({});
    r.curves = {{"d2", table(dip)}};
    const auto claims = EvaluateClaims(r);
    const Claim& c = Find(claims, "auc.curves", "d2");
    EXPECT_EQ(c.verdict, dip == 0.0 ? Verdict::kHolds : Verdict::kDoesNotHold) << dip;
  }
}

// Each claim fails when its own condition breaks, and only that claim.
TEST(PaperClaims, EachFailsOnItsOwnCondition) {
  std::map<std::tuple<std::string, std::string, int>, std::tuple<double, double, double, double>>
      cases;
  for (const std::string pat : {"UDUUD", "UUDUD", "UUUDD"}) {
    cases[{"d1", pat, 1}] = {0.90, 0.01, 2.0, 100.0};
    cases[{"d1", pat, 2}] = {0.60, 0.01, 1.5, 80.0};  // not alike: d1 claim fails
    cases[{"d1", pat, 3}] = {0.10, 0.01, 10.0, 90.0};
    cases[{"d1", pat, 4}] = {0.90, 0.01, 1.5, 100.0};
    cases[{"d2", pat, 1}] = {0.70, 0.01, 1.0, 120.0};  // not best, delay below 2 and 4, more energy
    cases[{"d2", pat, 2}] = {0.80, 0.01, 1.6, 80.0};
    cases[{"d2", pat, 3}] = {0.50, 0.01, 10.0, 90.0};  // changed from d1
    cases[{"d2", pat, 4}] = {0.75, 0.01, 1.6, 100.0};
  }
  const auto claims = EvaluateClaims(Results(cases));
  std::map<std::string, Verdict> first;
  for (const Claim& c : claims) first.emplace(c.id, c.verdict);
  EXPECT_EQ(first["d1.schemes_124_alike_3_lower"], Verdict::kDoesNotHold);
  EXPECT_EQ(first["d2.scheme1_best"], Verdict::kDoesNotHold);
  EXPECT_EQ(first["d2.scheme2_poor"], Verdict::kDoesNotHold);  // Q2 above Q4 and Q1
  EXPECT_EQ(first["d2.scheme4_between"], Verdict::kDoesNotHold);
  EXPECT_EQ(first["d2.scheme3_unchanged"], Verdict::kDoesNotHold);
  EXPECT_EQ(first["d2.mean_delay_order"], Verdict::kDoesNotHold);
  // Equal advantages everywhere (no gap either way), and 1, 2, 4 not alike on UUUDD: the second
  // half fails, so the claim does.
  EXPECT_EQ(first["d2.tdd_advantage"], Verdict::kDoesNotHold);
  EXPECT_EQ(first["energy.saving"], Verdict::kDoesNotHold);  // d2 E1 > E4, d1 E1 = E4
}

}  // namespace
}  // namespace qocsim::studies
