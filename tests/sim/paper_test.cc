#include "sim/paper.h"

#include <gtest/gtest.h>

#include <map>

namespace qocsim::sim {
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

// The paper's picture, on every pattern: d1 alike but 3, d2 1 > 4 > 2, delays 3 > 1 > 2 = 4,
// energy 1 below 4 by 25%, and the TDD advantage smallest on UUUDD.
TEST(PaperClaims, TheyHoldWhereThePaperSaysAndTheNumbersAreKept) {
  std::map<std::tuple<std::string, std::string, int>, std::tuple<double, double, double, double>>
      cases;
  for (const std::string pat : {"UDUUD", "UUDUD", "UUUDD"}) {
    const double gap = pat == "UUUDD" ? 0.05 : 0.2;
    cases[{"d1", pat, 1}] = {0.90, 0.01, 2.0, 75.0};
    cases[{"d1", pat, 2}] = {0.89, 0.01, 1.5, 80.0};
    cases[{"d1", pat, 3}] = {0.10, 0.01, 10.0, 90.0};
    cases[{"d1", pat, 4}] = {0.90, 0.01, 1.5, 100.0};
    cases[{"d2", pat, 1}] = {0.95, 0.01, 2.5, 75.0};
    cases[{"d2", pat, 2}] = {0.95 - 2 * gap, 0.01, 1.6, 80.0};
    cases[{"d2", pat, 3}] = {0.10, 0.01, 10.0, 90.0};
    cases[{"d2", pat, 4}] = {0.95 - gap, 0.01, 1.6, 100.0};
  }
  const auto claims = EvaluateClaims(Results(cases));
  EXPECT_EQ(claims.size(), 2 * (3 * (1 + 4 + 1) + 2u));  // the paper's metric, then the fleet's
  for (const Claim& c : claims) EXPECT_EQ(c.verdict, Verdict::kHolds) << c.id << " " << c.scope;
  EXPECT_TRUE(VerdictChanges(claims).empty());
  // Scheme 1's fleet QoC on UUDUD at d2 below scheme 4's: the claims that read it change, only they.
  const auto changed = EvaluateClaims(Results(cases, {{{"d2", "UUDUD", 1}, 0.70}}));
  std::vector<std::string> ids;
  for (const Claim* c : VerdictChanges(changed)) ids.push_back(c->id + " " + c->scope);
  EXPECT_EQ(ids, (std::vector<std::string>{"d2.scheme1_best UUDUD", "d2.scheme4_between UUDUD",
                                           "d2.tdd_advantage all"}));
  const Claim& energy = Find(claims, "energy.saving", "all");
  ASSERT_FALSE(energy.numbers.empty());
  EXPECT_EQ(energy.numbers.back().name, "largest saving");
  EXPECT_DOUBLE_EQ(energy.numbers.back().value, 25.0);
  const Claim& tdd = Find(claims, "d2.tdd_advantage", "all");
  EXPECT_NEAR(tdd.numbers[2].value, 0.05, 1e-12);  // UUUDD: Q1 - max(Q2, Q4)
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
  EXPECT_EQ(first["d2.tdd_advantage"], Verdict::kDoesNotHold);  // equal advantages everywhere
  EXPECT_EQ(first["energy.saving"], Verdict::kDoesNotHold);     // d2 E1 > E4, d1 E1 = E4
}

}  // namespace
}  // namespace qocsim::sim
