#pragma once
// The QoC table as CSV (one row per point) and JSON (the rows plus every parameter used).
#include <string>

#include "control/qoc_table.h"

namespace qocsim::control {

inline constexpr const char* kTableCsvHeader =
    "curve,d_e2e_ms,d_alloc_ms,p,auc_mean,auc_ci95,qoc,energy_mean,unstable_fraction,method,"
    "normalisation,ms_radius,auc_median,auc_p90,diff_ci,late_share,applied_late_share,"
    "out_of_order_share";

std::string TableToCsv(const QocTable& table);
// `command_line` is recorded so a reader can rerun it; may be empty.
std::string TableToJson(const QocTable& table, const QocTableConfig& config,
                        const std::string& command_line);

}  // namespace qocsim::control
