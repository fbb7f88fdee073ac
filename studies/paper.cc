#include "studies/paper.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "core/columns.h"
#include "core/json.h"
#include "sim/resources.h"

namespace qocsim::studies {
namespace {

using scheduler::ReliabilityRule;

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
  if (config.patterns.empty())
    return core::BadInput("give at least one pattern", core::AtKey("patterns"));
  if (config.sigmas.empty())
    return core::BadInput("give at least one sigma", core::AtKey("sigmas"));
  PaperResults results;
  results.config = config;
  const std::size_t total = config.sigmas.size() * config.rules.size() * config.patterns.size() * 4;
  auto scenario = [&](std::size_t d, ReliabilityRule rule, const std::string& pattern) {
    sim::ScenarioConfig sc = config.base;
    sc.cell.grid.pattern = pattern;
    sc.table.backhaul.sigma_ns = config.sigmas[d];
    sc.rule = rule;
    return sc;
  };
  // Every table first (the e2e one does not depend on the pattern), then one AUC_max for all.
  std::map<std::tuple<std::size_t, int, std::string>, control::QocTable> tables;
  for (std::size_t d = 0; d < config.sigmas.size(); ++d) {
    for (ReliabilityRule rule : config.rules) {
      const control::QocTable* shared = nullptr;
      for (const std::string& pattern : config.patterns) {
        auto built = sim::BuildScenario(scenario(d, rule, pattern), shared);
        if (!built.ok()) return built.error();
        auto& table = tables[{d, static_cast<int>(rule), pattern}] = built->table;
        results.auc_max = std::max(results.auc_max, table.auc_max);
        if (rule == ReliabilityRule::kE2e) shared = &table;
      }
    }
  }
  const double unstable_auc = config.base.table.consensus.unstable_auc;
  for (auto& [key, table] : tables) control::ApplyAucMax(table, results.auc_max, unstable_auc);
  // The AUC curves of each distribution, for the first claim.
  for (std::size_t d = 0; d < config.sigmas.size(); ++d) {
    control::QocTableConfig t =
        sim::TableConfigFor(scenario(d, ReliabilityRule::kE2e, config.patterns.front()));
    t.curves = {control::Curve::kDeterministic, control::Curve::kReliability,
                control::Curve::kStochastic};
    auto curves = control::ComputeQocTable(t);
    if (!curves.ok()) return curves.error();
    results.curves.emplace_back(DistributionName(d, config.sigmas[d]), std::move(*curves));
  }
  std::size_t done = 0;
  for (std::size_t d = 0; d < config.sigmas.size(); ++d) {
    for (ReliabilityRule rule : config.rules) {
      for (const std::string& pattern : config.patterns) {
        const sim::ScenarioConfig sc = scenario(d, rule, pattern);
        auto built = sim::BuildScenario(sc, &tables.at({d, static_cast<int>(rule), pattern}));
        if (!built.ok()) return built.error();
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
            ec.auc_max = results.auc_max;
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
    cases.push_back(core::JsonObject(PaperCaseColumns(), c));
    cases.back()["robot_delay_ms"] = c.robot_delay_ms;
  }
  ordered_json claims_json = ordered_json::array();
  for (const Claim& c : claims) {
    ordered_json numbers = ordered_json::object();
    for (const ClaimNumber& n : c.numbers) {
      numbers[n.name] = core::JsonNumber(n.value);
    }
    claims_json.push_back({{"id", c.id},
                           {"rule", scheduler::ToString(c.rule)},
                           {"scope", c.scope},
                           {"normalisation", control::ToString(c.normalisation)},
                           {"statement", c.statement},
                           {"test", c.test},
                           {"numbers", numbers},
                           {"verdict", ToString(c.verdict)},
                           {"note", c.note}});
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
  const double results_auc_max = r.auc_max;
  ordered_json doc = {
      {"qocsim_version", QOCSIM_VERSION},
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
        {"allow_split", b.AllowSplit()},
        {"split_note", b.AllowSplit() ? "a robot's PRBs may be spread over several slots"
                                      : "each robot's packet in one slot per direction"}}},
      {"auc_max", results_auc_max},
      {"cases", cases},
      {"claims", claims_json},
      {"verdict_changes", changes}};
  return doc.dump(2) + "\n";
}

const core::Columns<PaperCase>& PaperCaseColumns() {
  using core::Cell, core::CellKind;
  using C = PaperCase;
  static const core::Columns<PaperCase> columns = {
      {"rule", "", CellKind::kText, "the reliability rule (alloc or e2e)",
       [](const C& c) { return Cell(std::string(scheduler::ToString(c.rule))); }},
      {"distribution", "", CellKind::kText, "the robot distribution (d1, d2)",
       [](const C& c) { return Cell(c.distribution); }},
      {"sigma_ms", "ms", CellKind::kNumber, "the backhaul's delay spread",
       [](const C& c) { return Cell(core::ToMs(c.sigma_ns)); }},
      {"pattern", "", CellKind::kText, "the TDD pattern",
       [](const C& c) { return Cell(c.pattern); }},
      {"scheme", "", CellKind::kInteger, "the scheduling scheme (1-4)",
       [](const C& c) { return core::Integer(c.scheme); }},
      {"solver", "", CellKind::kText, "the solver that planned it",
       [](const C& c) { return Cell(c.solver); }},
      {"status", "", CellKind::kText, "the plan's status",
       [](const C& c) { return Cell(std::string(scheduler::ToString(c.status))); }},
      {"solve_ms", "ms", CellKind::kNumber, "the solver's wall time",
       [](const C& c) { return Cell(c.solve_ms); }},
      {"qoc_pred_mean", "", CellKind::kNumber, "mean planned q",
       [](const C& c) { return Cell(c.eval.qoc_pred_mean); }},
      {"qoc_sim_mean", "", CellKind::kNumber, "mean Q_i over robots and runs",
       [](const C& c) { return Cell(c.eval.qoc_sim_mean); }},
      {"qoc_sim_ci95", "", CellKind::kNumber, "95% CI half-width of qoc_sim_mean",
       [](const C& c) { return Cell(c.eval.qoc_sim_ci95); }},
      {"delay_mean_ms", "ms", CellKind::kNumber, "mean planned d_e2e",
       [](const C& c) { return Cell(c.eval.delay_mean_ms); }},
      {"auc_mean", "s", CellKind::kNumber, "mean AUC over every run (infinite if one diverged)",
       [](const C& c) { return Cell(c.eval.auc_mean); }},
      {"control_effort_mean", "m^2/s", CellKind::kNumber, "mean control effort over every run",
       [](const C& c) { return Cell(c.eval.energy_mean); }},
      {"unstable_fraction", "", CellKind::kNumber, "share of robot-runs unstable",
       [](const C& c) { return Cell(c.eval.unstable_fraction); }},
      {"fleet_auc_exact", "s", CellKind::kNumber, "fleet AUC, exact moments of the plan",
       [](const C& c) { return Cell(c.eval.fleet_auc_exact); }},
      {"qoc_fleet_exact", "", CellKind::kNumber, "QoC of fleet_auc_exact",
       [](const C& c) { return Cell(c.eval.qoc_fleet_exact); }},
      {"fleet_auc_sim", "s", CellKind::kNumber, "fleet AUC of the closed-loop runs",
       [](const C& c) { return Cell(c.eval.fleet_auc_sim); }},
      {"fleet_auc_sim_ci95", "s", CellKind::kNumber, "95% CI half-width of fleet_auc_sim",
       [](const C& c) { return Cell(c.eval.fleet_auc_sim_ci95); }},
      {"qoc_fleet_sim", "", CellKind::kNumber, "QoC of fleet_auc_sim",
       [](const C& c) { return Cell(c.eval.qoc_fleet_sim); }},
      {"qoc_fleet_sim_ci95", "", CellKind::kNumber, "95% CI half-width of qoc_fleet_sim",
       [](const C& c) { return Cell(c.eval.qoc_fleet_sim_ci95); }},
      {"diverged_share", "", CellKind::kNumber, "share of runs that diverged",
       [](const C& c) { return Cell(c.eval.diverged_share); }},
      {"auc_mean_stable", "s", CellKind::kNumber, "mean AUC over the runs that did not diverge",
       [](const C& c) { return Cell(c.eval.auc_mean_stable); }},
      {"auc_median_stable", "s", CellKind::kNumber, "median AUC over the runs that did not diverge",
       [](const C& c) { return Cell(c.eval.auc_median_stable); }},
      {"control_effort_mean_stable", "m^2/s", CellKind::kNumber,
       "mean control effort over the runs that did not diverge",
       [](const C& c) { return Cell(c.eval.energy_mean_stable); }},
      {"control_effort_median_stable", "m^2/s", CellKind::kNumber,
       "median control effort over the runs that did not diverge",
       [](const C& c) { return Cell(c.eval.energy_median_stable); }},
  };
  return columns;
}

std::string PaperCasesCsv(const PaperResults& r) { return core::Csv(PaperCaseColumns(), r.cases); }

namespace {

struct Index {
  std::map<std::tuple<int, std::string, std::string, int>, const PaperCase*> by_key;
  const PaperCase* Get(ReliabilityRule rule, const std::string& dist, const std::string& pattern,
                       int scheme) const {
    auto it = by_key.find({static_cast<int>(rule), dist, pattern, scheme});
    return it == by_key.end() ? nullptr : it->second;
  }
};

Index MakeIndex(const PaperResults& r) {
  Index idx;
  for (const PaperCase& c : r.cases) {
    idx.by_key[{static_cast<int>(c.rule), c.distribution, c.pattern, c.scheme}] = &c;
  }
  return idx;
}

}  // namespace

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kHolds:
      return "holds";
    case Verdict::kDoesNotHold:
      return "does not hold";
    case Verdict::kInconclusive:
      return "inconclusive";
  }
  return "";
}

namespace {

// A test's outcome from the margin by which it passes (> 0) or fails (< 0) and the noise on that
// margin (the CIs of the estimates in it, added in quadrature: independent runs): within the
// noise it is inconclusive.
Verdict Compare(double margin, double noise) {
  if (!std::isfinite(margin)) return Verdict::kDoesNotHold;
  if (noise == 0.0) return margin > 0.0 ? Verdict::kHolds : Verdict::kDoesNotHold;  // exact
  if (margin > noise) return Verdict::kHolds;
  if (margin < -noise) return Verdict::kDoesNotHold;
  return Verdict::kInconclusive;
}

// Every part must hold: one that does not decides; else one that is inconclusive does.
Verdict All(std::initializer_list<Verdict> parts) {
  Verdict v = Verdict::kHolds;
  for (Verdict p : parts) {
    if (p == Verdict::kDoesNotHold) return p;
    if (p == Verdict::kInconclusive) v = p;
  }
  return v;
}

// Values alike: the spread of the largest and the smallest within max(5% of the largest, 0.01).
Verdict Alike(std::initializer_list<std::pair<double, double>> values) {
  double top = -1e300, low = 1e300, noise2 = 0.0;
  for (auto [v, ci] : values) top = std::max(top, v), low = std::min(low, v), noise2 += ci * ci;
  return Compare(std::max(0.05 * top, 0.01) - (top - low), std::sqrt(noise2));
}

constexpr double kSlightlyAboveMs = 1.0;  // "scheme 1 slightly above 2 and 4": within 1 ms
constexpr double kPaperSaving = 0.32, kSavingMatch = 0.05;  // "up to 32%", matched within 5 pts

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
    const double v = !fleet ? c->eval.qoc_sim_ci95 : exact(c) ? 0.0 : c->eval.qoc_fleet_sim_ci95;
    return std::isfinite(v) ? v : 1.0;  // no interval: nothing can be decided on it
  };
  auto delay = [&](ReliabilityRule rule, const char* dist, const std::string& pattern, int s) {
    const PaperCase* c = idx.Get(rule, dist, pattern, s);
    return c ? c->eval.delay_mean_ms : std::nan("");
  };
  std::vector<Claim> claims;
  for (ReliabilityRule rule : r.config.rules) {
    auto add = [&](const char* id, const char* statement, const char* test, std::string scope,
                   std::vector<ClaimNumber> numbers, Verdict verdict, std::string note = "") {
      claims.push_back({id, statement, test, rule, std::move(scope), normalisation,
                        std::move(numbers), verdict, std::move(note)});
    };
    // The AUC curves of each distribution's table (exact where the table method is).
    for (const auto& [dist, table] : r.curves) {
      std::vector<std::pair<double, double>> det, rel, sto;  // (delay or p, AUC)
      for (const control::TableRow& row : table.rows) {
        const double d = core::ToMs(row.d_e2e_ns);
        if (row.curve == control::Curve::kDeterministic) det.push_back({d, row.auc_mean});
        if (row.curve == control::Curve::kReliability) rel.push_back({row.p, row.auc_mean});
        if (row.curve == control::Curve::kStochastic) sto.push_back({d, row.auc_mean});
      }
      if (det.size() < 2 || rel.size() < 2 || sto.size() != det.size()) continue;
      // Monotone over the stable points (AUC <= the instability threshold): a diverging point is
      // infinite, and p = 0 never moves (AUC = T).
      const double threshold = r.config.base.table.consensus.unstable_auc;
      auto least_step = [&](const std::vector<std::pair<double, double>>& curve, double sign) {
        double least = 1e300;
        const std::pair<double, double>* prev = nullptr;
        for (const auto& point : curve) {
          if (!(point.second <= threshold)) continue;
          if (prev) least = std::min(least, sign * (point.second - prev->second));
          prev = &point;
        }
        return least;
      };
      const double grows = least_step(det, +1.0), falls = least_step(rel, -1.0);
      // "Joins" where the loop is stable: the last delay at which both AUCs are below the
      // table's instability threshold (at one period's delay the lossy loop diverges).
      std::size_t last = 0;
      for (std::size_t k = 0; k < det.size(); ++k) {
        if (det[k].second <= threshold && sto[k].second <= threshold) last = k;
      }
      const double gap_small = sto.front().second - det.front().second;
      const double gap_large = sto[last].second - det[last].second;
      const double tol = 1e-12 * det.back().second;  // exact tables: rounding only
      add("auc.curves",
          "AUC grows with deterministic delay, falls to its minimum as reliability rises; the "
          "stochastic curve is high at small delays and joins the deterministic one as delay grows",
          "over the stable points (AUC <= the instability threshold): deterministic AUC "
          "non-decreasing in delay, reliability AUC non-increasing in p; the stochastic curve "
          "above "
          "the deterministic one at 0 and its gap at the largest delay where both are stable below "
          "a tenth of that",
          dist,
          {{"AUC det 0 ms", det.front().second, "s"},
           {"AUC det max", det.back().second, "s"},
           {"AUC p=0", rel.front().second, "s"},
           {"AUC p=1", rel.back().second, "s"},
           {"gap at 0 ms", gap_small, "s"},
           {"largest stable delay", det[last].first, "ms"},
           {"gap there", gap_large, "s"}},
          All({Compare(grows + tol, 0.0), Compare(falls + tol, 0.0),
               Compare(0.1 * gap_small - gap_large, 0.0), Compare(gap_large + tol, 0.0)}));
    }
    for (const auto& pat : r.config.patterns) {
      const double a = q(rule, "d1", pat, 1), b = q(rule, "d1", pat, 2), c = q(rule, "d1", pat, 3),
                   d = q(rule, "d1", pat, 4);
      const double ca = ci(rule, "d1", pat, 1), cb = ci(rule, "d1", pat, 2),
                   cc = ci(rule, "d1", pat, 3), cd = ci(rule, "d1", pat, 4);
      const double top = std::max({a, b, d}), low = std::min({a, b, d});
      add("d1.schemes_124_alike_3_lower",
          "d1: schemes 1, 2, 4 give about the same QoC; scheme 3 is lower",
          "Q1, Q2, Q4 within max(5% of the best, 0.01) of each other; Q3 below the lowest of them "
          "(beyond the CIs, else inconclusive)",
          pat,
          {{"Q1", a, ""},
           {"Q2", b, ""},
           {"Q4", d, ""},
           {"spread", top > 0 ? 100 * (top - low) / top : 0.0, "%"},
           {"Q3", c, ""}},
          All({Alike({{a, ca}, {b, cb}, {d, cd}}),
               Compare(low - c, std::hypot(cc, std::max({ca, cb, cd})))}));
    }
    for (const auto& pat : r.config.patterns) {
      const double a = q(rule, "d2", pat, 1), b = q(rule, "d2", pat, 2), c = q(rule, "d2", pat, 3),
                   d = q(rule, "d2", pat, 4), c1 = q(rule, "d1", pat, 3);
      const double ca = ci(rule, "d2", pat, 1), cb = ci(rule, "d2", pat, 2),
                   cc = ci(rule, "d2", pat, 3), cd = ci(rule, "d2", pat, 4),
                   cc1 = ci(rule, "d1", pat, 3);
      const std::vector<ClaimNumber> numbers{
          {"Q1", a, ""}, {"Q2", b, ""}, {"Q3", c, ""}, {"Q3 at d1", c1, ""}, {"Q4", d, ""}};
      const double rival = std::max({b, c, d});
      const double rival_ci = rival == b ? cb : rival == c ? cc : cd;
      add("d2.scheme1_best", "d2: scheme 1 clearly best", "Q1 above max(Q2, Q3, Q4) beyond the CIs",
          pat, numbers, Compare(a - rival, std::hypot(ca, rival_ci)));
      add("d2.scheme2_poor", "d2: scheme 2 poor", "Q2 below Q4 and below Q1", pat, numbers,
          All({Compare(d - b, std::hypot(cb, cd)), Compare(a - b, std::hypot(ca, cb))}));
      add("d2.scheme4_between", "d2: scheme 4 between", "Q2 < Q4 < Q1", pat, numbers,
          All({Compare(d - b, std::hypot(cb, cd)), Compare(a - d, std::hypot(ca, cd))}));
      add("d2.scheme3_unchanged", "d2: scheme 3 unchanged from d1",
          "|Q3 - Q3 at d1| within max(5% of Q3 at d1, 0.01)", pat, numbers,
          Compare(std::max(0.05 * c1, 0.01) - std::abs(c - c1), std::hypot(cc, cc1)));
    }
    for (const auto& pat : r.config.patterns) {
      const double a = delay(rule, "d2", pat, 1), b = delay(rule, "d2", pat, 2),
                   c = delay(rule, "d2", pat, 3), d = delay(rule, "d2", pat, 4);
      const double lowest = std::max(b, d);  // the larger of the two "lowest"
      // Planned delays are exact: no noise.
      add("d2.mean_delay_order",
          "Average delay (d2): scheme 3 highest, schemes 2 and 4 lowest, scheme 1 slightly above "
          "them",
          "D3 above D1, D2, D4; D2 and D4 below D1; D1 above both by at most 1 ms", pat,
          {{"D1", a, "ms"}, {"D2", b, "ms"}, {"D3", c, "ms"}, {"D4", d, "ms"}},
          All({Compare(c - std::max({a, b, d}), 0.0), Compare(a - lowest, 0.0),
               Compare(kSlightlyAboveMs - (a - lowest), 0.0)}));
    }
    std::map<std::string, double> adv, adv_ci;
    std::vector<ClaimNumber> advantages;
    for (const auto& pat : r.config.patterns) {
      const double b = q(rule, "d2", pat, 2), d = q(rule, "d2", pat, 4);
      adv[pat] = q(rule, "d2", pat, 1) - std::max(b, d);
      adv_ci[pat] = std::hypot(ci(rule, "d2", pat, 1),
                               b >= d ? ci(rule, "d2", pat, 2) : ci(rule, "d2", pat, 4));
      advantages.push_back({"advantage " + pat, adv[pat], ""});
    }
    if (adv.count("UUUDD") && adv.count("UUDUD") && adv.count("UDUUD")) {
      const double a = q(rule, "d2", "UUUDD", 1), b = q(rule, "d2", "UUUDD", 2),
                   d = q(rule, "d2", "UUUDD", 4);
      advantages.push_back({"UUUDD Q1", a, ""});
      advantages.push_back({"UUUDD Q2", b, ""});
      advantages.push_back({"UUUDD Q4", d, ""});
      add("d2.tdd_advantage",
          "TDD: scheme 1's advantage is larger for UUDUD and UDUUD than for UUUDD, where 1 ~ 2 ~ 4",
          "Q1 - max(Q2, Q4) at d2 larger on UUDUD and on UDUUD than on UUUDD (beyond the CIs), and "
          "on UUUDD Q1, Q2, Q4 within max(5%, 0.01) of each other",
          "all", advantages,
          All({Compare(adv["UUDUD"] - adv["UUUDD"], std::hypot(adv_ci["UUDUD"], adv_ci["UUUDD"])),
               Compare(adv["UDUUD"] - adv["UUUDD"], std::hypot(adv_ci["UDUUD"], adv_ci["UUUDD"])),
               Alike({{a, ci(rule, "d2", "UUUDD", 1)},
                      {b, ci(rule, "d2", "UUUDD", 2)},
                      {d, ci(rule, "d2", "UUUDD", 4)}})}));
    }
    double best_saving = -1e9;
    std::vector<ClaimNumber> savings;
    for (const char* dist : {"d1", "d2"}) {
      for (const auto& pat : r.config.patterns) {
        const PaperCase* s1 = idx.Get(rule, dist, pat, 1);
        const PaperCase* s4 = idx.Get(rule, dist, pat, 4);
        if (!s1 || !s4 || !(s4->eval.energy_mean > 0) || s1->eval.diverged_runs ||
            s4->eval.diverged_runs) {
          continue;  // a mean over diverged runs is no energy to compare
        }
        const double saving = (s4->eval.energy_mean_stable - s1->eval.energy_mean_stable) /
                              s4->eval.energy_mean_stable;
        savings.push_back({fmt::format("saving {} {}", dist, pat), 100 * saving, "%"});
        best_saving = std::max(best_saving, saving);
      }
    }
    savings.push_back({"largest saving", 100 * best_saving, "%"});
    const char* against = best_saving > kPaperSaving + kSavingMatch    ? "exceeds"
                          : best_saving >= kPaperSaving - kSavingMatch ? "matches"
                                                                       : "is below";
    add("energy.saving", "Scheme 1 uses up to 32% less control energy than scheme 4 (SOTA)",
        "(E4 - E1) / E4 > 0 in some case; the largest saving compared with the paper's 32% "
        "(matches within 5 points)",
        "all", savings, Compare(best_saving, 0.0),
        fmt::format("the largest saving, {:.1f}%, {} the paper's 32%", 100 * best_saving, against));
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
      "of docs/model.md §4. One AUC_max for the whole evaluation, the largest stable AUC over "
      "its {} tables: {:.6g} s, so Q is comparable across patterns and distributions. Packets "
      "{}. Generated by `qocsim paper`.\n\n",
      r.config.base.cell.robots, r.config.base.cell.bandwidth_hz / 1e6, r.config.base.cell.grid.mu,
      core::FormatDuration(r.config.base.cell.grid.period_ns), r.config.base.cell.link.mcs,
      network::ToString(r.config.base.cell.method), r.config.base.table.runs, r.config.sim_runs,
      r.config.base.table.seed,
      r.config.sigmas.size() * r.config.rules.size() * r.config.patterns.size(), r.auc_max,
      r.config.base.AllowSplit()
          ? "may be split: a robot's PRBs may be spread over several slots (`--split false` "
            "keeps each packet in one slot)"
          : "are not split: each robot's packet is in one slot per direction");
  // A table of the cases, rule x distribution x pattern by scheme, one cell per case.
  auto cases_table = [&](const std::string& heading,
                         const std::function<std::string(const PlanEvaluation&)>& cell) {
    md += heading +
          "| rule | dist | pattern | scheme 1 | scheme 2 | scheme 3 | scheme 4 |\n"
          "|---|---|---|---|---|---|---|\n";
    for (ReliabilityRule rule : r.config.rules) {
      for (const char* dist : {"d1", "d2"}) {
        for (const auto& pattern : r.config.patterns) {
          md += fmt::format("| {} | {} | {} |", scheduler::ToString(rule), dist, pattern);
          for (int s = 1; s <= 4; ++s) {
            const PaperCase* c = idx.Get(rule, dist, pattern, s);
            md += c ? " " + cell(c->eval) + " |" : " – |";
          }
          md += "\n";
        }
      }
    }
  };
  cases_table("## Mean QoC per case\n\n", [](const PlanEvaluation& e) {
    return fmt::format("{:.4f} ± {:.4f} (pred {:.4f}, {:.2f} ms{})", e.qoc_sim_mean, e.qoc_sim_ci95,
                       e.qoc_pred_mean, e.delay_mean_ms,
                       e.diverged_share > 0
                           ? fmt::format(", {:.0f}% of runs diverged", 100 * e.diverged_share)
                           : "");
  });
  cases_table(
      "\n## Fleet QoC per case: predicted (exact) and simulated\n\n"
      "Q of the fleet AUC sum_i J_i / sum_i |delta_i(0)|^2 against the same AUC_max: predicted "
      "exactly by the moment recursion with every robot's planned delay and reliability and the "
      "rest before the first sample (docs/model.md §10), simulated over the closed-loop runs "
      "(95% CI). Claims on the fleet metric are decided on the exact value where it exists.\n\n",
      [](const PlanEvaluation& e) {
        return fmt::format("{:.4f} / {:.4f} ± {:.4f}", e.qoc_fleet_exact, e.qoc_fleet_sim,
                           e.qoc_fleet_sim_ci95);
      });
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
        md += fmt::format("- {}: {}: **{}** (fleet metric: {}){}\n", c.scope, numbers,
                          ToString(c.verdict), fleet ? ToString(fleet->verdict) : "–",
                          c.note.empty() ? "" : "; " + c.note);
      }
      md += "\n";
    }
  }
  return md;
}

namespace {
// One of the 48 cases: its plan (schemes 2-4 and the d2 law solve longer than scheme 1) and its
// evaluation's set-up (measured 7.2 s for the 48 at 10 runs).
constexpr double kPaperCaseSeconds = 0.13;
}  // namespace

core::WorkEstimate EstimatePaper(const PaperConfig& c) {
  const control::QocTableConfig t = sim::TableConfigFor(c.base);  // the cell's N and tau
  const double tables = static_cast<double>(c.sigmas.size() * c.rules.size() * c.patterns.size());
  const double cases = 4 * tables;
  const std::size_t grid_points = sim::GridPoints(t.consensus.period_ns, c.base.cell.grid.mu);
  const core::WorkEstimate table = sim::EstimateTable(t, grid_points);
  const double n = t.consensus.robots;
  const double periods = static_cast<double>(t.consensus.horizon_ns) /
                             static_cast<double>(std::max<core::TimeNs>(1, t.consensus.period_ns)) +
                         1;
  core::WorkEstimate e;
  e.seconds =
      tables * table.seconds +
      cases * (kPaperCaseSeconds + sim::SampledRunSeconds(t.consensus.robots, periods, c.sim_runs));
  e.bytes = table.bytes + static_cast<double>(c.sim_runs) * n * 8 * 4;
  e.what = fmt::format("{:.0f} tables of {} points and {:.0f} cases x {} runs of {} robots", tables,
                       grid_points, cases, c.sim_runs, t.consensus.robots);
  e.field = "--runs";
  return e;
}

}  // namespace qocsim::studies
