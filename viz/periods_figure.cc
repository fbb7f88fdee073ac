#include "viz/periods_figure.h"

#include <fmt/format.h>

namespace qocsim::viz {
namespace {

// How a policy's rows were computed: one method, or each method with its periods (the late
// form is exact only where every command takes effect within two periods).
std::string Methods(const std::vector<studies::PeriodRow>& rows, control::LateCommand late) {
  std::vector<std::pair<std::string, std::vector<double>>> runs;  // method, its periods [ms]
  for (const studies::PeriodRow& r : rows) {
    if (r.late != late) continue;
    const std::string method = control::ToString(r.measured.method);
    if (runs.empty() || runs.back().first != method) runs.push_back({method, {}});
    runs.back().second.push_back(core::ToMs(r.period_ns));
  }
  if (runs.size() <= 1) return runs.empty() ? "" : runs.front().first;
  std::string out;
  for (const auto& [method, periods] : runs) {
    if (!out.empty()) out += ", ";
    out += periods.size() == 1
               ? fmt::format("{} at {:g} ms", method, periods.front())
               : fmt::format("{} at {:g}-{:g} ms", method, periods.front(), periods.back());
  }
  return out;
}

}  // namespace

render::Figure PeriodsFigure(const std::vector<studies::PeriodRow>& rows, const std::string& title,
                             double unstable_auc) {
  render::Panel auc{fmt::format("fleet AUC (above {} s: unstable)", unstable_auc),
                    "control period tau [ms]",
                    "fleet AUC [s]",
                    true,
                    {}};
  render::Panel shares{
      "what became of the commands", "control period tau [ms]", "share of loops", false, {}};
  render::Series perfect{"perfect network", {}, {}, {}, {}, "", true, true};
  for (auto late : {control::LateCommand::kDrop, control::LateCommand::kApplyIfNewer}) {
    render::Series s{fmt::format("measured, {} ({})", control::ToString(late), Methods(rows, late)),
                     {},
                     {},
                     {},
                     {},
                     "",
                     false,
                     true};
    render::Series share{
        late == control::LateCommand::kDrop ? "late, discarded (drop)" : "late, applied (if newer)",
        {},
        {},
        {},
        {},
        "",
        false,
        true};
    for (const studies::PeriodRow& r : rows) {
      if (r.late != late) continue;
      const double x = core::ToMs(r.period_ns);
      s.x.push_back(x), s.y.push_back(r.measured.auc_mean);  // inf: drawn as diverged
      s.lo.push_back(r.measured.auc_mean - r.measured.auc_ci95);
      s.hi.push_back(r.measured.auc_mean + r.measured.auc_ci95);
      share.x.push_back(x);
      share.y.push_back(late == control::LateCommand::kDrop ? r.measured.late_share
                                                            : r.measured.applied_late_share);
      if (late == control::LateCommand::kDrop)
        perfect.x.push_back(x), perfect.y.push_back(r.perfect_auc);
    }
    auc.series.push_back(s);
    shares.series.push_back(share);
  }
  auc.series.push_back(perfect);
  shares.y_from_zero = true;
  render::Figure fig;
  fig.title = title;
  fig.panels = {auc, shares};
  return fig;
}

}  // namespace qocsim::viz
