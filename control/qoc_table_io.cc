#include "control/qoc_table_io.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/columns.h"
#include "core/json.h"

namespace qocsim::control {

using nlohmann::ordered_json;

// Empty cells: NaN where a quantity does not apply (IfApplies), and a Monte-Carlo mean over runs
// of which one diverged (stopped at 1e6 initial spreads), which does not exist (IfFinite):
// diverged_runs says why. Exact values are always finite.
using core::IfApplies, core::IfFinite;

const core::Columns<TableRow>& TableColumns() {
  using core::Cell, core::CellKind;
  static const core::Columns<TableRow> columns = {
      {"curve", "", CellKind::kText, "deterministic, reliability, stochastic or measured",
       [](const TableRow& r) { return Cell(std::string(ToString(r.curve))); }},
      {"d_e2e_ms", "ms", CellKind::kNumber, "the loop's end-to-end delay",
       [](const TableRow& r) { return Cell(core::ToMs(r.d_e2e_ns)); }},
      {"d_alloc_ms", "ms", CellKind::kNumber, "the allocation delay (grid points only)",
       [](const TableRow& r) {
         return r.d_alloc_ns ? Cell(core::ToMs(*r.d_alloc_ns)) : Cell(core::NoValue{});
       }},
      {"p", "", CellKind::kNumber, "loop reliability", [](const TableRow& r) { return Cell(r.p); }},
      {"auc_mean", "s", CellKind::kNumber,
       "mean AUC (exact: the fleet AUC; empty: a Monte-Carlo run diverged, no estimate)",
       [](const TableRow& r) { return IfFinite(r.auc_mean); }},
      {"auc_ci95", "s", CellKind::kNumber, "95% CI half-width of auc_mean (exact: 0)",
       [](const TableRow& r) { return IfFinite(r.auc_ci95); }},
      {"qoc", "", CellKind::kNumber, "(AUC_max - auc_mean) / AUC_max; 0 if unstable",
       [](const TableRow& r) { return Cell(r.qoc); }},
      {"control_effort_mean", "m^2/s", CellKind::kNumber, "mean control effort, integral |u|^2",
       [](const TableRow& r) { return IfFinite(r.energy_mean); }},
      {"unstable_fraction", "", CellKind::kNumber, "share of robot-runs unstable or diverged",
       [](const TableRow& r) { return Cell(r.unstable_fraction); }},
      {"method", "", CellKind::kText, "the method that computed the row",
       [](const TableRow& r) { return Cell(std::string(ToString(r.method))); }},
      {"normalisation", "", CellKind::kText, "fleet or robot",
       [](const TableRow& r) { return Cell(std::string(ToString(r.normalisation))); }},
      {"ms_radius", "", CellKind::kNumber, "mean-square spectral radius per period (< 1: stable)",
       [](const TableRow& r) { return IfApplies(r.ms_radius); }},
      {"auc_median", "s", CellKind::kNumber, "median robot AUC (robot normalisation)",
       [](const TableRow& r) { return IfApplies(r.auc_median); }},
      {"auc_p90", "s", CellKind::kNumber, "90th percentile robot AUC (robot normalisation)",
       [](const TableRow& r) { return IfApplies(r.auc_p90); }},
      {"diff_ci", "", CellKind::kNumber, "(Monte-Carlo - exact) / Monte-Carlo CI (method both)",
       [](const TableRow& r) { return IfFinite(r.diff_ci); }},
      {"late_share", "", CellKind::kNumber, "share of loops whose late command was discarded",
       [](const TableRow& r) { return IfApplies(r.late_share); }},
      {"applied_late_share", "", CellKind::kNumber, "share of loops applied in a later period",
       [](const TableRow& r) { return IfApplies(r.applied_late_share); }},
      {"out_of_order_share", "", CellKind::kNumber, "share of loops discarded as out of order",
       [](const TableRow& r) { return IfApplies(r.out_of_order_share); }},
      {"diverged_runs", "", CellKind::kInteger, "runs that diverged",
       [](const TableRow& r) { return core::Integer(r.diverged_runs); }},
      {"excluded_robots", "", CellKind::kInteger, "robot-runs with |delta(0)| ~ 0, not counted",
       [](const TableRow& r) { return core::Integer(r.excluded_robots); }},
  };
  return columns;
}

std::string TableCsvHeader() { return core::CsvHeader(TableColumns()); }

std::string TableToCsv(const QocTable& table) { return core::Csv(TableColumns(), table.rows); }

std::string TableToJson(const QocTable& table, const QocTableConfig& c,
                        const std::string& command_line) {
  const ordered_json rows = core::JsonArray(TableColumns(), table.rows);
  const ConsensusConfig& k = c.consensus;
  ordered_json curves = ordered_json::array();
  for (Curve curve : c.curves) curves.push_back(ToString(curve));
  const network::DelayLawConfig& b = c.backhaul;
  auto measured_law = [](const network::DelayLawConfig& d, const std::string& described) {
    return ordered_json{{"law", network::ToString(d.kind)},
                        {"described", described},
                        {"histogram", d.histogram_csv},
                        {"format", network::ToString(d.format)},
                        {"unit", network::ToString(d.unit)}};
  };
  ordered_json doc = {
      {"qocsim_version", QOCSIM_VERSION},
      {"command", command_line},
      {"seed", c.seed},
      {"parameters",
       {{"method", ToString(c.method)},
        {"normalisation", ToString(c.normalisation)},
        {"curves", curves},
        {"runs", c.runs},
        {"robots", k.robots},
        {"kappa", k.kappa},
        {"period", core::FormatDuration(k.period_ns)},
        {"horizon", core::FormatDuration(k.horizon_ns)},
        {"mu", c.slot_grid.mu},
        {"slot", core::FormatDuration(network::SlotLengthNs(c.slot_grid.mu))},
        {"pattern", c.slot_grid.pattern},
        {"topology", ToString(k.topology.kind)},
        {"topology_radius_m", k.topology.radius},
        {"on_loss", ToString(k.on_loss.mode)},
        {"on_loss_timeout_periods", k.on_loss.timeout_periods},
        {"unstable_auc_s", k.unstable_auc},
        {"consensus_point", k.initial_centroid ? "initial_centroid" : "final_centroid"},
        {"square_side_m", c.square_side},
        {"reliability_points", c.reliability_points},
        {"q_ul", c.q_ul},
        {"q_dl", c.q_dl},
        {"backhaul",
         {{"law", network::ToString(b.kind)},
          {"described", table.backhaul},
          {"mean", core::FormatDuration(b.mean_ns)},
          {"sigma", core::FormatDuration(b.sigma_ns)},
          {"lo", core::FormatDuration(b.lo_ns)},
          {"hi", core::FormatDuration(b.hi_ns)},
          {"bound", network::ToString(b.bound)}}},
        {"late_command", ToString(k.late_command)},
        {"command_deadline", core::FormatDuration(k.command_deadline_ns)},
        {"uplink", measured_law(c.uplink, table.uplink)},
        {"downlink", measured_law(c.downlink, table.downlink)}}},
      {"auc_max", table.auc_max},
      {"rows", rows}};
  return doc.dump(2) + "\n";
}

}  // namespace qocsim::control
