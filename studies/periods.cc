#include "studies/periods.h"

#include <fmt/format.h>

#include <cmath>

#include "core/columns.h"
#include "sim/experiment.h"

namespace qocsim::studies {
core::Result<PeriodRow> ComputeRow(const sim::SceneConfig& base, core::TimeNs period,
                                   double product, control::LateCommand late) {
  sim::SceneConfig s = base;
  s.scenario.cell.grid.period_ns = period;
  control::ConsensusLaw& k = s.scenario.table.consensus;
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
  // A lossless loop never misses a command: what a miss would do cannot change its value, and
  // hold takes the cheapest exact form (a timeout the modal one, at every delay of the curve).
  perfect.consensus.on_loss.mode = control::OnLossConfig::Mode::kHold;
  auto reference = control::ComputeQocTable(perfect);
  if (!reference.ok()) return reference.error();
  return PeriodRow{
      period, product, k.kappa, late, table->rows.front(), reference->rows.front().auc_mean};
}

double GainProduct(const sim::SceneConfig& scene) {
  return scene.scenario.table.consensus.kappa * scene.robots_count() *
         core::ToSeconds(scene.period_ns());
}

core::Status CheckMeasuredScene(const sim::SceneConfig& scene,
                                const std::vector<core::TimeNs>& periods, const char* command) {
  if (!scene.scenario.PerPacketDelays()) {
    return scene.Fail("network.link", fmt::format("qocsim {} needs per-packet delays: set it to "
                                                  "measured",
                                                  command));
  }
  if (!scene.scenario.trace.empty()) {
    return scene.Fail("network.trace", fmt::format("a trace is tied to its period: qocsim {} "
                                                   "draws from the measured laws",
                                                   command));
  }
  for (core::TimeNs p : periods) {
    sim::SceneConfig s = scene;
    s.scenario.cell.grid.period_ns = p;
    if (auto e = sim::CompileExperiment(s, sim::Stage::kModel); !e.ok()) return e.error();
  }
  return core::Ok{};
}

const core::Columns<PeriodRow>& PeriodColumns() {
  using core::Cell, core::CellKind;
  using R = PeriodRow;
  static const core::Columns<PeriodRow> columns = {
      {"period_ms", "ms", CellKind::kNumber, "the control period",
       [](const R& r) { return Cell(core::ToMs(r.period_ns)); }},
      {"gain_product", "", CellKind::kNumber, "kappa N tau",
       [](const R& r) { return Cell(r.product); }},
      {"kappa", "1/s", CellKind::kNumber, "the consensus gain",
       [](const R& r) { return Cell(r.kappa); }},
      {"late_command", "", CellKind::kText, "what a command later than its period does",
       [](const R& r) { return Cell(std::string(control::ToString(r.late))); }},
      {"mean_loop_ms", "ms", CellKind::kNumber, "the measured link's mean loop delay",
       [](const R& r) { return Cell(core::ToMs(r.measured.d_e2e_ns)); }},
      {"method", "", CellKind::kText, "how fleet_auc was computed: exact | montecarlo",
       [](const R& r) { return Cell(std::string(control::ToString(r.measured.method))); }},
      {"fleet_auc", "s", CellKind::kNumber,
       "fleet AUC over the measured link (empty: a Monte-Carlo run diverged)",
       [](const R& r) { return core::IfFinite(r.measured.auc_mean); }},
      {"ms_radius", "", CellKind::kNumber,
       "mean-square spectral radius per period (< 1: stable; empty where not computed)",
       [](const R& r) { return core::IfApplies(r.measured.ms_radius); }},
      {"auc_ci95", "s", CellKind::kNumber, "95% CI half-width of fleet_auc (exact: 0)",
       [](const R& r) { return core::IfFinite(r.measured.auc_ci95); }},
      {"diverged_runs", "", CellKind::kInteger, "runs that diverged",
       [](const R& r) { return core::Integer(r.measured.diverged_runs); }},
      {"late_share", "", CellKind::kNumber, "share of loops whose late command was discarded",
       [](const R& r) { return core::IfApplies(r.measured.late_share); }},
      {"applied_late_share", "", CellKind::kNumber, "share of loops applied in a later period",
       [](const R& r) { return core::IfApplies(r.measured.applied_late_share); }},
      {"out_of_order_share", "", CellKind::kNumber, "share of loops discarded as out of order",
       [](const R& r) { return core::IfApplies(r.measured.out_of_order_share); }},
      {"perfect_network_auc", "s", CellKind::kNumber, "fleet AUC of a perfect network (exact)",
       [](const R& r) { return Cell(r.perfect_auc); }},
  };
  return columns;
}

bool Stable(const PeriodRow& row, double unstable_auc) {
  const control::TableRow& m = row.measured;
  if (!std::isnan(m.ms_radius)) return m.ms_radius < 1.0;
  return m.diverged_runs == 0 && m.auc_mean <= unstable_auc;
}

std::string PeriodsCsv(const std::vector<PeriodRow>& rows) {
  return core::Csv(PeriodColumns(), rows);
}

}  // namespace qocsim::studies
