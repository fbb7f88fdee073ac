#include "control/qoc_table_io.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/json.h"

namespace qocsim::control {
namespace {

using nlohmann::ordered_json;

// Shortest round-trip decimal; non-finite values as text so a CSV reader still parses them.
std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

}  // namespace

std::string TableToCsv(const QocTable& table) {
  std::string out = std::string(kTableCsvHeader) + "\n";
  for (const TableRow& r : table.rows) {
    out +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", ToString(r.curve),
                    Num(core::ToMs(r.d_e2e_ns)), r.d_alloc_ns ? Num(core::ToMs(*r.d_alloc_ns)) : "",
                    Num(r.p), Num(r.auc_mean), Num(r.auc_ci95), Num(r.qoc), Num(r.energy_mean),
                    Num(r.unstable_fraction), ToString(r.method), ToString(r.normalisation),
                    Num(r.ms_radius), Num(r.auc_median), Num(r.auc_p90), Num(r.diff_ci),
                    Num(r.late_share), Num(r.applied_late_share), Num(r.out_of_order_share));
  }
  return out;
}

std::string TableToJson(const QocTable& table, const QocTableConfig& c,
                        const std::string& command_line) {
  ordered_json rows = ordered_json::array();
  for (const TableRow& r : table.rows) {
    rows.push_back({{"curve", ToString(r.curve)},
                    {"d_e2e_ms", core::ToMs(r.d_e2e_ns)},
                    {"d_alloc_ms", r.d_alloc_ns ? ordered_json(core::ToMs(*r.d_alloc_ns))
                                                : ordered_json(nullptr)},
                    {"p", r.p},
                    {"auc_mean", core::JsonNumber(r.auc_mean)},
                    {"auc_ci95", core::JsonNumber(r.auc_ci95)},
                    {"qoc", r.qoc},
                    {"energy_mean", core::JsonNumber(r.energy_mean)},
                    {"unstable_fraction", r.unstable_fraction},
                    {"diverged_runs", r.diverged_runs},
                    {"excluded_robots", r.excluded_robots},
                    {"method", ToString(r.method)},
                    {"normalisation", ToString(r.normalisation)},
                    {"ms_radius", core::JsonNumber(r.ms_radius)},
                    {"auc_median", core::JsonNumber(r.auc_median)},
                    {"auc_p90", core::JsonNumber(r.auc_p90)},
                    {"diff_ci", core::JsonNumber(r.diff_ci)},
                    {"late_share", core::JsonNumber(r.late_share)},
                    {"applied_late_share", core::JsonNumber(r.applied_late_share)},
                    {"out_of_order_share", core::JsonNumber(r.out_of_order_share)}});
  }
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
