#include "sim/paper.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

namespace qocsim::sim {
namespace {

using scheduler::ReliabilityRule;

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
          PaperCase pc{rule,
                       DistributionName(d, config.sigmas[d]),
                       config.sigmas[d],
                       pattern,
                       scheme,
                       plan->solver,
                       plan->status,
                       plan->solve_ms,
                       {},
                       {}};
          if (scheduler::HasPlan(plan->status)) {
            PlanEvaluationConfig ec;
            ec.consensus = TableConfigFor(sc).consensus;
            ec.runs = config.sim_runs;
            ec.seed = sc.table.seed;
            ec.threads = sc.table.threads;
            ec.square_side = sc.table.square_side;
            ec.q_ul = sc.table.q_ul;
            ec.q_dl = sc.table.q_dl;
            ec.backhaul = built->backhaul;
            ec.rule = rule;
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

std::string PaperCasesJson(const PaperResults& r) {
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
         {"robot_delay_ms", c.robot_delay_ms}});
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
                      {"cases", cases}};
  return doc.dump(2) + "\n";
}

std::string PaperCasesCsv(const PaperResults& r) {
  std::string out =
      "rule,distribution,sigma_ms,pattern,scheme,solver,status,solve_ms,qoc_pred_mean,qoc_sim_mean,"
      "qoc_sim_ci95,delay_mean_ms,auc_mean,energy_mean,unstable_fraction\n";
  for (const PaperCase& c : r.cases) {
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                       scheduler::ToString(c.rule), c.distribution, core::ToMs(c.sigma_ns),
                       c.pattern, c.scheme, c.solver, scheduler::ToString(c.status), c.solve_ms, c.eval.qoc_pred_mean,
                       c.eval.qoc_sim_mean, c.eval.qoc_sim_ci95, c.eval.delay_mean_ms,
                       c.eval.auc_mean, c.eval.energy_mean, c.eval.unstable_fraction);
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

std::string Verdict(bool holds) { return holds ? "**holds**" : "**does not hold**"; }

}  // namespace

std::string PaperReport(const PaperResults& r) {
  Index idx;
  for (const PaperCase& c : r.cases) {
    idx.by_key[{static_cast<int>(c.rule), c.distribution, c.pattern, c.scheme}] = &c;
  }
  std::string md = "# The paper's claims, reproduced\n\n";
  md += fmt::format(
      "{} robots, {} MHz, mu {}, period {}, MCS {} ({} dimensioning), table {} runs, closed loop "
      "{} runs per case, seed {}. QoC values are the simulated means over robots and runs "
      "(Q_i from each robot's AUC), with the 95% CI. `alloc` and `e2e` are MODEL.md §4's "
      "reliability rules. Generated by `qocsim paper`.\n\n",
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
  md += "\n";
  auto q = [&](ReliabilityRule rule, const char* dist, const std::string& pattern, int s) {
    const PaperCase* c = idx.Get(rule, dist, pattern, s);
    return c ? c->eval.qoc_sim_mean : std::nan("");
  };
  auto ci = [&](ReliabilityRule rule, const char* dist, const std::string& pattern, int s) {
    const PaperCase* c = idx.Get(rule, dist, pattern, s);
    return c ? c->eval.qoc_sim_ci95 : 0.0;
  };
  auto delay = [&](ReliabilityRule rule, const char* dist, const std::string& pattern, int s) {
    const PaperCase* c = idx.Get(rule, dist, pattern, s);
    return c ? c->eval.delay_mean_ms : std::nan("");
  };
  for (ReliabilityRule rule : r.config.rules) {
    const char* rn = scheduler::ToString(rule);
    md += fmt::format("## Rule `{}`\n\n", rn);
    // d1: 1, 2, 4 about the same (within 5% of the best of them); 3 lower.
    md += "**d1: schemes 1, 2, 4 give about the same QoC (within 5%); scheme 3 is lower.**\n\n";
    for (const auto& pat : r.config.patterns) {
      const double a = q(rule, "d1", pat, 1), b = q(rule, "d1", pat, 2), c = q(rule, "d1", pat, 3),
                   d = q(rule, "d1", pat, 4);
      const double top = std::max({a, b, d}), low = std::min({a, b, d});
      const bool same = top - low <= 0.05 * top;
      const bool lower = c + ci(rule, "d1", pat, 3) < low - ci(rule, "d1", pat, 1);
      md += fmt::format("- {}: Q1 {:.4f}, Q2 {:.4f}, Q4 {:.4f} (spread {:.1f}%), Q3 {:.4f}: {}\n",
                        pat, a, b, d, top > 0 ? 100 * (top - low) / top : 0.0, c,
                        Verdict(same && lower));
    }
    md +=
        "\n**d2: scheme 1 clearly best; scheme 2 poor; scheme 4 between; scheme 3 unchanged from "
        "d1.**\n\n";
    for (const auto& pat : r.config.patterns) {
      const double a = q(rule, "d2", pat, 1), b = q(rule, "d2", pat, 2), c = q(rule, "d2", pat, 3),
                   d = q(rule, "d2", pat, 4), c1 = q(rule, "d1", pat, 3);
      const bool best =
          a - ci(rule, "d2", pat, 1) >
          std::max({b, c, d}) +
              std::max({ci(rule, "d2", pat, 2), ci(rule, "d2", pat, 3), ci(rule, "d2", pat, 4)});
      const bool poor = b < d && b < a;
      const bool between = b <= d && d <= a;
      const bool unchanged = std::abs(c - c1) <= 0.05 * std::max(c1, 1e-9);
      md += fmt::format(
          "- {}: Q1 {:.4f}, Q2 {:.4f}, Q3 {:.4f} (d1: {:.4f}), Q4 {:.4f}: best {}, 2 poor {}, 4 "
          "between {}, 3 unchanged {}\n",
          pat, a, b, c, c1, d, Verdict(best), Verdict(poor), Verdict(between), Verdict(unchanged));
    }
    md +=
        "\n**Mean delay (d2): scheme 3 highest, schemes 2 and 4 lowest, scheme 1 slightly above "
        "them.**\n\n";
    for (const auto& pat : r.config.patterns) {
      const double a = delay(rule, "d2", pat, 1), b = delay(rule, "d2", pat, 2),
                   c = delay(rule, "d2", pat, 3), d = delay(rule, "d2", pat, 4);
      const bool holds = c > std::max({a, b, d}) && a >= std::max(b, d);
      md += fmt::format("- {}: D1 {:.3f} ms, D2 {:.3f}, D3 {:.3f}, D4 {:.3f}: {}\n", pat, a, b, c,
                        d, Verdict(holds));
    }
    md +=
        "\n**TDD (d2): scheme 1's advantage over the better of 2 and 4 is larger for UUDUD and "
        "UDUUD than for UUUDD, where 1 ~ 2 ~ 4.**\n\n";
    std::map<std::string, double> adv;
    for (const auto& pat : r.config.patterns) {
      adv[pat] = q(rule, "d2", pat, 1) - std::max(q(rule, "d2", pat, 2), q(rule, "d2", pat, 4));
      md += fmt::format("- {}: advantage {:.4f}\n", pat, adv[pat]);
    }
    if (adv.count("UUUDD") && adv.count("UUDUD") && adv.count("UDUUD")) {
      const bool holds = adv["UUDUD"] > adv["UUUDD"] && adv["UDUUD"] > adv["UUUDD"];
      md += fmt::format("- {}\n", Verdict(holds));
    }
    md += "\n**Energy: scheme 1 uses up to 32% less control energy than scheme 4 (SOTA).**\n\n";
    double best_saving = -1e9;
    std::string where;
    for (const char* dist : {"d1", "d2"}) {
      for (const auto& pat : r.config.patterns) {
        const PaperCase* s1 = idx.Get(rule, dist, pat, 1);
        const PaperCase* s4 = idx.Get(rule, dist, pat, 4);
        if (!s1 || !s4 || !(s4->eval.energy_mean > 0)) continue;
        const double saving = (s4->eval.energy_mean - s1->eval.energy_mean) / s4->eval.energy_mean;
        md += fmt::format("- {} {}: E1 {:.1f}, E4 {:.1f} m^2/s: saving {:.1f}%\n", dist, pat,
                          s1->eval.energy_mean, s4->eval.energy_mean, 100 * saving);
        if (saving > best_saving) best_saving = saving, where = fmt::format("{} {}", dist, pat);
      }
    }
    md += fmt::format("- largest saving {:.1f}% ({}); the paper reports up to 32%: {}\n\n",
                      100 * best_saving, where, Verdict(best_saving > 0));
  }
  return md;
}

}  // namespace qocsim::sim
