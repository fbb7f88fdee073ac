#include "studies/periods.h"

#include <fmt/format.h>

#include <cmath>

#include "sim/experiment.h"

namespace qocsim::studies {
namespace {
std::string Num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "inf"; }
}  // namespace

core::Result<PeriodRow> ComputeRow(const sim::SceneConfig& base, core::TimeNs period,
                                   double product, control::LateCommand late) {
  sim::SceneConfig s = base;
  s.scenario.cell.grid.period_ns = period;
  control::ConsensusConfig& k = s.scenario.table.consensus;
  k.kappa = product / (s.robots_count() * core::ToSeconds(period));
  k.late_command = late;
  auto e = sim::CompileExperiment(s, sim::Stage::kModel);
  if (!e.ok()) return e.error();
  control::QocTableConfig measured = e->model.table.config;
  measured.curves = {control::Curve::kMeasured};
  auto table = control::ComputeQocTable(measured);
  if (!table.ok()) return table.error();
  control::QocTableConfig perfect = measured;
  perfect.curves = {control::Curve::kDeterministic};
  perfect.method = control::TableMethod::kAuto;
  perfect.uplink = perfect.downlink = control::QocTableConfig::ZeroDelay();
  auto reference = control::ComputeQocTable(perfect);
  if (!reference.ok()) return reference.error();
  return PeriodRow{period, k.kappa, late, table->rows.front(), reference->rows.front().auc_mean};
}

std::string PeriodsCsv(const std::vector<PeriodRow>& rows) {
  std::string out =
      "period_ms,kappa,late_command,mean_loop_ms,fleet_auc,auc_ci95,diverged_runs,late_share,"
      "applied_late_share,out_of_order_share,perfect_network_auc\n";
  for (const PeriodRow& r : rows) {
    const control::TableRow& m = r.measured;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", core::ToMs(r.period_ns), r.kappa,
                       control::ToString(r.late), core::ToMs(m.d_e2e_ns), Num(m.auc_mean),
                       Num(m.auc_ci95), m.diverged_runs, m.late_share, m.applied_late_share,
                       m.out_of_order_share, Num(r.perfect_auc));
  }
  return out;
}

}  // namespace qocsim::studies
