#include "viz/table_figure.h"

#include <fmt/format.h>

#include <map>

namespace qocsim::viz {
namespace {

// The method the figure draws: exact where the table has it (a `both` table holds both, the
// comparison is in table.csv), else Monte-Carlo.
control::TableMethod Drawn(const control::QocTable& table) {
  for (const auto& r : table.rows) {
    if (r.method == control::TableMethod::kExact) return control::TableMethod::kExact;
  }
  return control::TableMethod::kMonteCarlo;
}

render::Series CurveSeries(const control::QocTable& table, control::Curve curve, bool x_is_p,
                           const std::string& name) {
  render::Series s;
  s.name = name;
  const control::TableMethod drawn = Drawn(table);
  for (const auto& r : table.rows) {
    if (r.curve != curve || r.method != drawn) continue;
    s.x.push_back(x_is_p ? r.p : core::ToMs(r.d_e2e_ns));
    s.y.push_back(r.auc_mean);
    s.lo.push_back(r.auc_mean - r.auc_ci95);
    s.hi.push_back(r.auc_mean + r.auc_ci95);
  }
  return s;
}

bool Has(const control::QocTableConfig& c, control::Curve curve) {
  return std::find(c.curves.begin(), c.curves.end(), curve) != c.curves.end();
}

}  // namespace

render::Figure TableFigure(const control::QocTable& table, const control::QocTableConfig& c) {
  using control::Curve;
  render::Figure fig;
  // How the rows were computed: exactly, or sampled with their CI bands.
  const std::string how =
      Drawn(table) == control::TableMethod::kExact ? "exact" : fmt::format("{} runs", c.runs);
  // The loss policy where it is not the paper's hold (a timeout names its held periods).
  const control::OnLossConfig& loss = c.consensus.on_loss;
  const std::string on_miss = loss.mode == control::OnLossConfig::Mode::kHold
                                  ? ""
                                  : ", on a miss: " + control::Describe(loss);
  fig.title = fmt::format("AUC vs delay and reliability (N={}, {}, backhaul {}{})",
                          c.consensus.robots, how, table.backhaul, on_miss);
  const std::string y_label = fmt::format(
      "{} AUC [s]", c.normalisation == control::AucNormalisation::kFleet ? "fleet" : "mean robot");
  if (Has(c, Curve::kDeterministic) || Has(c, Curve::kStochastic) || Has(c, Curve::kMeasured)) {
    render::Panel p{"AUC vs loop delay", "loop delay d_e2e [ms]", y_label, true, {}};
    if (Has(c, Curve::kDeterministic)) {
      p.series.push_back(CurveSeries(table, Curve::kDeterministic, false, "deterministic (p = 1)"));
    }
    if (Has(c, Curve::kStochastic)) {
      p.series.push_back(CurveSeries(table, Curve::kStochastic, false, "stochastic (p = F(d))"));
    }
    if (Has(c, Curve::kMeasured)) {  // one point, at its mean loop delay
      render::Series m = CurveSeries(table, Curve::kMeasured, false,
                                     fmt::format("measured link, {} (at its mean loop delay)",
                                                 control::ToString(c.consensus.late_command)));
      m.dashed = true;
      p.series.push_back(m);
    }
    fig.panels.push_back(p);
  }
  if (Has(c, Curve::kReliability)) {
    render::Panel p{"AUC vs reliability (d = 0)", "loop reliability p", y_label, true, {}};
    p.series.push_back(CurveSeries(table, Curve::kReliability, true, "reliability"));
    fig.panels.push_back(p);
  }
  if (Has(c, Curve::kGrid)) {
    render::Panel p{fmt::format("QoC table G(d_e2e, d_alloc), {}", c.slot_grid.pattern),
                    "d_e2e [ms]",
                    y_label,
                    true,
                    {}};
    std::map<core::TimeNs, render::Series> by_alloc;
    for (const auto& r : table.rows) {
      if (r.curve != Curve::kGrid || r.method != Drawn(table)) continue;
      render::Series& s = by_alloc[*r.d_alloc_ns];
      s.name = fmt::format("d_alloc = {} ms", core::ToMs(*r.d_alloc_ns));
      s.x.push_back(core::ToMs(r.d_e2e_ns));
      s.y.push_back(r.auc_mean);
    }
    for (auto& [alloc, s] : by_alloc) p.series.push_back(std::move(s));
    if (p.series.size() > 8) p.series.resize(8);  // legend stays readable; the CSV has all
    fig.panels.push_back(p);
  }
  return fig;
}

}  // namespace qocsim::viz
