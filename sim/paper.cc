#include "sim/paper.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

namespace qocsim::sim {
namespace {

using scheduler::ReliabilityRule;

nlohmann::ordered_json Number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

// The same claim decided on the fleet metric.
const Claim* FleetTwin(const std::vector<Claim>& claims, const Claim& c) {
  for (const Claim& b : claims) {
    if (b.normalisation == control::AucNormalisation::kFleet && b.id == c.id && b.rule == c.rule &&
        b.scope == c.scope) {
      return &b;
    }
  }
  return nullptr;
}

std::string DistributionName(std::size_t index, core::TimeNs sigma) {
  return index < 2 ? fmt::format("d{}", index + 1)
                   : fmt::format("sigma_{}", core::FormatDuration(sigma));
}

}  // namespace

core::Result<PaperResults> RunPaper(const PaperConfig& config,
                                    const std::function<void(std::size_t, std::size_t)>& progress) {
  PaperResults results;
  results.config = config;
  const std::size_t total = config.sigmas.size() * config.rules.size() * config.patterns.size() * 4;
  std::size_t done = 0;
  for (std::size_t d = 0; d < config.sigmas.size(); ++d) {
    for (ReliabilityRule rule : config.rules) {
      std::optional<control::QocTable> shared;  // the e2e table does not depend on the pattern
      for (const std::string& pattern : config.patterns) {
        ScenarioConfig sc = config.base;
        sc.cell.grid.pattern = pattern;
        sc.table.backhaul.sigma_ns = config.sigmas[d];
        sc.rule = rule;
        auto built = BuildScenario(sc, shared ? &*shared : nullptr);
        if (!built.ok()) return built.error();
        if (rule == ReliabilityRule::kE2e && !shared) shared = built->table;
        for (int scheme = 1; scheme <= 4; ++scheme) {
          scheduler::SlotProblem problem = built->problem;
          problem.scheme = static_cast<scheduler::Scheme>(scheme);
          auto plan = scheduler::Solve(problem, config.solve);
          if (!plan.ok()) return plan.error();
          PaperCase pc;
          pc.rule = rule;
          pc.distribution = DistributionName(d, config.sigmas[d]);
          pc.sigma_ns = config.sigmas[d];
          pc.pattern = pattern;
          pc.scheme = scheme;
          pc.solver = plan->solver;
          pc.status = plan->status;
          pc.solve_ms = plan->solve_ms;
          if (scheduler::HasPlan(plan->status)) {
            PlanEvaluationConfig ec;
            ec.scenario = &sc;
            ec.backhaul = built->backhaul;
            ec.runs = config.sim_runs;
            ec.auc_max = built->table.auc_max;
            auto eval = EvaluatePlan(problem, *plan, ec);
            if (!eval.ok()) return eval.error();
            pc.eval = std::move(*eval);
            for (const auto& r : plan->robots) pc.robot_delay_ms.push_back(core::ToMs(r.d_e2e_ns));
          }
          results.cases.push_back(std::move(pc));
          if (progress) progress(++done, total);
        }
      }
    }
  }
  return results;
}

std::string PaperCasesJson(const PaperResults& r, const std::vector<Claim>& claims) {
  using nlohmann::ordered_json;
  ordered_json cases = ordered_json::array();
  for (const PaperCase& c : r.cases) {
    cases.push_back(
        {{"rule", scheduler::ToString(c.rule)},
         {"distribution", c.distribution},
         {"sigma_ms", core::ToMs(c.sigma_ns)},
         {"pattern", c.pattern},
         {"scheme", c.scheme},
         {"solver", c.solver},
         {"status", scheduler::ToString(c.status)},
         {"solve_ms", c.solve_ms},
         {"qoc_pred_mean", c.eval.qoc_pred_mean},
         {"qoc_sim_mean", c.eval.qoc_sim_mean},
         {"qoc_sim_ci95", c.eval.qoc_sim_ci95},
         {"delay_mean_ms", c.eval.delay_mean_ms},
         {"auc_mean",
          std::isfinite(c.eval.auc_mean) ? ordered_json(c.eval.auc_mean) : ordered_json(nullptr)},
         {"energy_mean", std::isfinite(c.eval.energy_mean) ? ordered_json(c.eval.energy_mean)
                                                           : ordered_json(nullptr)},
         {"unstable_fraction", c.eval.unstable_fraction},
         {"fleet_auc_exact", Number(c.eval.fleet_auc_exact)},
         {"qoc_fleet_exact", Number(c.eval.qoc_fleet_exact)},
         {"fleet_auc_sim", Number(c.eval.fleet_auc_sim)},
         {"fleet_auc_sim_ci95", Number(c.eval.fleet_auc_sim_ci95)},
         {"qoc_fleet_sim", Number(c.eval.qoc_fleet_sim)},
         {"qoc_fleet_sim_ci95", Number(c.eval.qoc_fleet_sim_ci95)},
         {"robot_delay_ms", c.robot_delay_ms}});
  }
  ordered_json claims_json = ordered_json::array();
  for (const Claim& c : claims) {
    ordered_json numbers = ordered_json::object();
    for (const ClaimNumber& n : c.numbers) {
      numbers[n.name] = std::isfinite(n.value) ? ordered_json(n.value) : ordered_json(nullptr);
    }
    claims_json.push_back({{"id", c.id},
                           {"rule", scheduler::ToString(c.rule)},
                           {"scope", c.scope},
                           {"normalisation", control::ToString(c.normalisation)},
                           {"statement", c.statement},
                           {"test", c.test},
                           {"numbers", numbers},
                           {"verdict", ToString(c.verdict)}});
  }
  ordered_json changes = ordered_json::array();
  for (const Claim* c : VerdictChanges(claims)) {
    changes.push_back({{"id", c->id},
                       {"rule", scheduler::ToString(c->rule)},
                       {"scope", c->scope},
                       {"robot", ToString(c->verdict)},
                       {"fleet", ToString(FleetTwin(claims, *c)->verdict)}});
  }
  const auto& b = r.config.base;
  ordered_json doc = {{"qocsim_version", QOCSIM_VERSION},
                      {"parameters",
                       {{"robots", b.cell.robots},
                        {"bandwidth_mhz", b.cell.bandwidth_hz / 1e6},
                        {"mu", b.cell.grid.mu},
                        {"period", core::FormatDuration(b.cell.grid.period_ns)},
                        {"mcs", b.cell.link.mcs},
                        {"payload_bits", b.cell.link.payload_bits},
                        {"dimensioning", network::ToString(b.cell.method)},
                        {"table_runs", b.table.runs},
                        {"sim_runs", r.config.sim_runs},
                        {"seed", b.table.seed},
                        {"kappa", b.table.consensus.kappa},
                        {"horizon", core::FormatDuration(b.table.consensus.horizon_ns)},
                        {"q_ul", b.table.q_ul},
                        {"q_dl", b.table.q_dl},
                        {"backhaul_mean", core::FormatDuration(b.table.backhaul.mean_ns)},
                        {"backhaul_bound", network::ToString(b.table.backhaul.bound)},
                        {"allow_split", b.allow_split}}},
                      {"cases", cases},
                      {"claims", claims_json},
                      {"verdict_changes", changes}};
  return doc.dump(2) + "\n";
}

std::string PaperCasesCsv(const PaperResults& r) {
  std::string out =
      "rule,distribution,sigma_ms,pattern,scheme,solver,status,solve_ms,qoc_pred_mean,qoc_sim_mean,"
      "qoc_sim_ci95,delay_mean_ms,auc_mean,energy_mean,unstable_fraction,fleet_auc_exact,"
      "qoc_fleet_exact,fleet_auc_sim,fleet_auc_sim_ci95,qoc_fleet_sim,qoc_fleet_sim_ci95\n";
  for (const PaperCase& c : r.cases) {
    const PlanEvaluation& e = c.eval;
    out +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    scheduler::ToString(c.rule), c.distribution, core::ToMs(c.sigma_ns), c.pattern,
                    c.scheme, c.solver, scheduler::ToString(c.status), c.solve_ms, e.qoc_pred_mean,
                    e.qoc_sim_mean, e.qoc_sim_ci95, e.delay_mean_ms, e.auc_mean, e.energy_mean,
                    e.unstable_fraction, e.fleet_auc_exact, e.qoc_fleet_exact, e.fleet_auc_sim,
                    e.fleet_auc_sim_ci95, e.qoc_fleet_sim, e.qoc_fleet_sim_ci95);
  }
  return out;
}

namespace {

struct Index {
  std::map<std::tuple<int, std::string, std::string, int>, const PaperCase*> by_key;
  const PaperCase* Get(ReliabilityRule rule, const std::string& dist, const std::string& pattern,
                       int scheme) const {
    auto it = by_key.find({static_cast<int>(rule), dist, pattern, scheme});
    return it == by_key.end() ? nullptr : it->second;
  }
};

Verdict Decide(bool holds) { return holds ? Verdict::kHolds : Verdict::kDoesNotHold; }

Index MakeIndex(const PaperResults& r) {
  Index idx;
  for (const PaperCase& c : r.cases) {
    idx.by_key[{static_cast<int>(c.rule), c.distribution, c.pattern, c.scheme}] = &c;
  }
  return idx;
}

}  // namespace

const char* ToString(Verdict verdict) {
  return verdict == Verdict::kHolds ? "holds" : "does not hold";
}

namespace {

std::vector<Claim> ClaimsOn(const PaperResults& r, control::AucNormalisation normalisation) {
  const Index idx = MakeIndex(r);
  const bool fleet = normalisation == control::AucNormalisation::kFleet;
  // The fleet metric is decided on its exact value where the recursion covers the loop (no
  // sampling noise: the heavy tails of unstable plans make its Monte-Carlo CI wide), else on the
  // simulated one.
  auto exact = [](const PaperCase* c) { return std::isfinite(c->eval.qoc_fleet_exact); };
  auto q = [&](ReliabilityRule rule, const char* dist, const std::string& pattern, int s) {
    const PaperCase* c = idx.Get(rule, dist, pattern, s);
    if (!c) return std::nan("");
    if (!fleet) return c->eval.qoc_sim_mean;
    return exact(c) ? c->eval.qoc_fleet_exact : c->eval.qoc_fleet_sim;
  };
  auto ci = [&](ReliabilityRule rule, const char* dist, const std::string& pattern, int s) {
    const PaperCase* c = idx.Get(rule, dist, pattern, s);
    if (!c) return 0.0;
    if (!fleet) return c->eval.qoc_sim_ci95;
    return exact(c) ? 0.0 : c->eval.qoc_fleet_sim_ci95;
  };
  auto delay = [&](ReliabilityRule rule, const char* dist, const std::string& pattern, int s) {
    const PaperCase* c = idx.Get(rule, dist, pattern, s);
    return c ? c->eval.delay_mean_ms : std::nan("");
  };
  std::vector<Claim> claims;
  for (ReliabilityRule rule : r.config.rules) {
    auto add = [&](const char* id, const char* statement, const char* test, std::string scope,
                   std::vector<ClaimNumber> numbers, bool holds) {
      claims.push_back({id, statement, test, rule, std::move(scope), normalisation,
                        std::move(numbers), Decide(holds)});
    };
    for (const auto& pat : r.config.patterns) {
      const double a = q(rule, "d1", pat, 1), b = q(rule, "d1", pat, 2), c = q(rule, "d1", pat, 3),
                   d = q(rule, "d1", pat, 4);
      const double top = std::max({a, b, d}), low = std::min({a, b, d});
      const bool same = top - low <= 0.05 * top;
      const bool lower = c + ci(rule, "d1", pat, 3) < low - ci(rule, "d1", pat, 1);
      add("d1.schemes_124_alike_3_lower",
          "d1: schemes 1, 2, 4 give about the same QoC; scheme 3 is lower",
          "spread of Q1, Q2, Q4 within 5% of the best; Q3 below the lowest by more than the CIs",
          pat,
          {{"Q1", a, ""},
           {"Q2", b, ""},
           {"Q4", d, ""},
           {"spread", top > 0 ? 100 * (top - low) / top : 0.0, "%"},
           {"Q3", c, ""}},
          same && lower);
    }
    for (const auto& pat : r.config.patterns) {
      const double a = q(rule, "d2", pat, 1), b = q(rule, "d2", pat, 2), c = q(rule, "d2", pat, 3),
                   d = q(rule, "d2", pat, 4), c1 = q(rule, "d1", pat, 3);
      const std::vector<ClaimNumber> numbers{
          {"Q1", a, ""}, {"Q2", b, ""}, {"Q3", c, ""}, {"Q3 at d1", c1, ""}, {"Q4", d, ""}};
      const double worst_ci =
          std::max({ci(rule, "d2", pat, 2), ci(rule, "d2", pat, 3), ci(rule, "d2", pat, 4)});
      add("d2.scheme1_best", "d2: scheme 1 clearly best",
          "Q1 - CI1 above max(Q2, Q3, Q4) + the largest of their CIs", pat, numbers,
          a - ci(rule, "d2", pat, 1) > std::max({b, c, d}) + worst_ci);
      add("d2.scheme2_poor", "d2: scheme 2 poor", "Q2 below Q4 and Q1", pat, numbers,
          b < d && b < a);
      add("d2.scheme4_between", "d2: scheme 4 between", "Q2 <= Q4 <= Q1", pat, numbers,
          b <= d && d <= a);
      add("d2.scheme3_unchanged", "d2: scheme 3 unchanged from d1",
          "|Q3 - Q3 at d1| within 5% of Q3 at d1", pat, numbers,
          std::abs(c - c1) <= 0.05 * std::max(c1, 1e-9));
    }
    for (const auto& pat : r.config.patterns) {
      const double a = delay(rule, "d2", pat, 1), b = delay(rule, "d2", pat, 2),
                   c = delay(rule, "d2", pat, 3), d = delay(rule, "d2", pat, 4);
      add("d2.mean_delay_order",
          "Average delay (d2): scheme 3 highest, schemes 2 and 4 lowest, scheme 1 slightly above "
          "them",
          "D3 above D1, D2, D4; D1 >= D2 and D1 >= D4", pat,
          {{"D1", a, "ms"}, {"D2", b, "ms"}, {"D3", c, "ms"}, {"D4", d, "ms"}},
          c > std::max({a, b, d}) && a >= std::max(b, d));
    }
    std::map<std::string, double> adv;
    std::vector<ClaimNumber> advantages;
    for (const auto& pat : r.config.patterns) {
      adv[pat] = q(rule, "d2", pat, 1) - std::max(q(rule, "d2", pat, 2), q(rule, "d2", pat, 4));
      advantages.push_back({"advantage " + pat, adv[pat], ""});
    }
    if (adv.count("UUUDD") && adv.count("UUDUD") && adv.count("UDUUD")) {
      add("d2.tdd_advantage",
          "TDD: scheme 1's advantage is larger for UUDUD and UDUUD than for UUUDD, where 1 ~ 2 ~ 4",
          "Q1 - max(Q2, Q4) at d2 larger on UUDUD and on UDUUD than on UUUDD", "all", advantages,
          adv["UUDUD"] > adv["UUUDD"] && adv["UDUUD"] > adv["UUUDD"]);
    }
    double best_saving = -1e9;
    std::vector<ClaimNumber> savings;
    for (const char* dist : {"d1", "d2"}) {
      for (const auto& pat : r.config.patterns) {
        const PaperCase* s1 = idx.Get(rule, dist, pat, 1);
        const PaperCase* s4 = idx.Get(rule, dist, pat, 4);
        if (!s1 || !s4 || !(s4->eval.energy_mean > 0)) continue;
        const double saving = (s4->eval.energy_mean - s1->eval.energy_mean) / s4->eval.energy_mean;
        savings.push_back({fmt::format("saving {} {}", dist, pat), 100 * saving, "%"});
        best_saving = std::max(best_saving, saving);
      }
    }
    savings.push_back({"largest saving", 100 * best_saving, "%"});
    add("energy.saving", "Scheme 1 uses up to 32% less control energy than scheme 4 (SOTA)",
        "(E4 - E1) / E4 > 0 in some case", "all", savings, best_saving > 0);
  }
  return claims;
}

}  // namespace

std::vector<Claim> EvaluateClaims(const PaperResults& r) {
  std::vector<Claim> claims = ClaimsOn(r, control::AucNormalisation::kRobot);
  const std::vector<Claim> fleet = ClaimsOn(r, control::AucNormalisation::kFleet);
  claims.insert(claims.end(), fleet.begin(), fleet.end());
  return claims;
}

std::vector<const Claim*> VerdictChanges(const std::vector<Claim>& claims) {
  std::vector<const Claim*> changed;
  for (const Claim& a : claims) {
    if (a.normalisation != control::AucNormalisation::kRobot) continue;
    const Claim* fleet = FleetTwin(claims, a);
    if (fleet && fleet->verdict != a.verdict) changed.push_back(&a);
  }
  return changed;
}

std::string PaperReport(const PaperResults& r, const std::vector<Claim>& claims) {
  const Index idx = MakeIndex(r);
  std::string md = "# The paper's claims, reproduced\n\n";
  md += fmt::format(
      "{} robots, {} MHz, mu {}, period {}, MCS {} ({} dimensioning), table {} runs, closed loop "
      "{} runs per case, seed {}. QoC values are the simulated means over robots and runs "
      "(Q_i from each robot's AUC), with the 95% CI. `alloc` and `e2e` are the reliability rules "
      "of docs/model.md §4. Generated by `qocsim paper`.\n\n",
      r.config.base.cell.robots, r.config.base.cell.bandwidth_hz / 1e6, r.config.base.cell.grid.mu,
      core::FormatDuration(r.config.base.cell.grid.period_ns), r.config.base.cell.link.mcs,
      network::ToString(r.config.base.cell.method), r.config.base.table.runs, r.config.sim_runs,
      r.config.base.table.seed);
  md +=
      "## Mean QoC per case\n\n| rule | dist | pattern | scheme 1 | scheme 2 | scheme 3 | scheme 4 "
      "|\n|---|---|---|---|---|---|---|\n";
  for (ReliabilityRule rule : r.config.rules) {
    for (const char* dist : {"d1", "d2"}) {
      for (const auto& pattern : r.config.patterns) {
        md += fmt::format("| {} | {} | {} |", scheduler::ToString(rule), dist, pattern);
        for (int s = 1; s <= 4; ++s) {
          const PaperCase* c = idx.Get(rule, dist, pattern, s);
          md += c ? fmt::format(" {:.4f} ± {:.4f} (pred {:.4f}, {:.2f} ms) |", c->eval.qoc_sim_mean,
                                c->eval.qoc_sim_ci95, c->eval.qoc_pred_mean, c->eval.delay_mean_ms)
                  : " – |";
        }
        md += "\n";
      }
    }
  }
  md +=
      "\n## Fleet QoC per case: predicted (exact) and simulated\n\n"
      "Q of the fleet AUC sum_i J_i / sum_i |delta_i(0)|^2 against the same AUC_max: predicted "
      "exactly by the moment recursion with every robot's planned delay and reliability and the "
      "rest before the first sample (docs/model.md §13), simulated over the closed-loop runs "
      "(95% CI). Claims on the fleet metric are decided on the exact value where it exists.\n\n| rule | dist | pattern | scheme 1 | scheme 2 | scheme 3 | scheme 4 "
      "|\n|---|---|---|---|---|---|---|\n";
  for (ReliabilityRule rule : r.config.rules) {
    for (const char* dist : {"d1", "d2"}) {
      for (const auto& pattern : r.config.patterns) {
        md += fmt::format("| {} | {} | {} |", scheduler::ToString(rule), dist, pattern);
        for (int s = 1; s <= 4; ++s) {
          const PaperCase* c = idx.Get(rule, dist, pattern, s);
          md += c ? fmt::format(" {:.4f} / {:.4f} ± {:.4f} |", c->eval.qoc_fleet_exact,
                                c->eval.qoc_fleet_sim, c->eval.qoc_fleet_sim_ci95)
                  : " – |";
        }
        md += "\n";
      }
    }
  }
  md += "\n";
  const std::vector<const Claim*> changed = VerdictChanges(claims);
  md += "## The paper's metric against the fleet metric\n\n";
  if (changed.empty()) {
    md +=
        "Every claim has the same verdict on the fleet metric as on the paper's per-robot one.\n\n";
  } else {
    md += "These verdicts change when the claims are decided on the fleet metric:\n\n";
    for (const Claim* c : changed) {
      md += fmt::format("- `{}` ({}, {}): {} on the paper's metric, {} on the fleet metric\n",
                        c->id, scheduler::ToString(c->rule), c->scope, ToString(c->verdict),
                        ToString(FleetTwin(claims, *c)->verdict));
    }
    md += "\n";
  }
  // The claims by rule, then by statement (in the order first met): one line per scope.
  for (ReliabilityRule rule : r.config.rules) {
    md += fmt::format("## Rule `{}`\n\n", scheduler::ToString(rule));
    std::vector<std::string> statements;
    for (const Claim& c : claims) {
      if (c.rule == rule && c.normalisation == control::AucNormalisation::kRobot &&
          std::find(statements.begin(), statements.end(), c.statement) == statements.end()) {
        statements.push_back(c.statement);
      }
    }
    for (const std::string& statement : statements) {
      bool first = true;
      for (const Claim& c : claims) {
        if (c.rule != rule || c.statement != statement ||
            c.normalisation != control::AucNormalisation::kRobot) {
          continue;
        }
        if (first) md += fmt::format("**{}.** Test: {}.\n\n", c.statement, c.test);
        first = false;
        std::string numbers;
        for (const ClaimNumber& n : c.numbers) {
          numbers += fmt::format("{}{} {:.4g}{}{}", numbers.empty() ? "" : ", ", n.name, n.value,
                                 n.unit.empty() || n.unit == "%" ? "" : " ", n.unit);
        }
        const Claim* fleet = FleetTwin(claims, c);
        md += fmt::format("- {}: {}: **{}** (fleet metric: {})\n", c.scope, numbers,
                          ToString(c.verdict), fleet ? ToString(fleet->verdict) : "–");
      }
      md += "\n";
    }
  }
  return md;
}

}  // namespace qocsim::sim
