#pragma once
// The QoC table as CSV (one row per point) and JSON (the rows plus every parameter used).
#include <string>

#include "control/qoc_table.h"
#include "core/columns.h"

namespace qocsim::control {

// The table's columns, in CSV order: the CSV, the JSON rows and the Python columns follow it.
const core::Columns<TableRow>& TableColumns();
std::string TableCsvHeader();

std::string TableToCsv(const QocTable& table);
// `command_line` is recorded so a reader can rerun it; may be empty.
std::string TableToJson(const QocTable& table, const QocTableConfig& config,
                        const std::string& command_line);

}  // namespace qocsim::control
