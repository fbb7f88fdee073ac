#include "api/outputs.h"

#include <fmt/format.h>

#include "batch/sweep.h"
#include "control/qoc_table_io.h"
#include "control/stability.h"
#include "core/columns.h"
#include "sim/packet_trace.h"
#include "sim/recording.h"
#include "sim/run_io.h"
#include "studies/ablation.h"
#include "studies/paper.h"
#include "studies/periods.h"
#include "studies/validity.h"

namespace qocsim::api {

const std::vector<OutputTable>& OutputTables() {
  using core::MarkdownColumns;
  static const std::vector<OutputTable> tables = {
      {"table.csv", "qocsim table; a row per (curve, delay, reliability) point; table.json's rows",
       MarkdownColumns(control::TableColumns())},
      {"stability.csv", "qocsim stability; a row per (gain, delay)",
       MarkdownColumns(control::StabilityColumns())},
      {"metrics.json (fleet)",
       "qocsim run; the fleet block's metrics, then the declared limits (v_max_mps, a_max_mps2, "
       "omega_max_radps), physical_fault, diverged, diverged_reason and consensus_point; the "
       "metrics a sweep may average",
       MarkdownColumns(sim::FleetMetricColumns())},
      {"metrics.json (robots)", "qocsim run; an object per robot",
       MarkdownColumns(sim::RobotMetricColumns())},
      {"trajectory.csv", "qocsim run; a row per (frame, robot)",
       MarkdownColumns(sim::TrajectoryColumns())},
      {"contacts.csv", "qocsim run; a row per robot-robot contact episode (physics models)",
       MarkdownColumns(sim::ContactColumns())},
      {"trace.csv", "qocsim run --trace, read by network.trace; a row per (period, robot)",
       MarkdownColumns(sim::TraceColumns())},
      {"ablation.csv", "qocsim ablation; a row per physical-effects level; ablation.json's levels",
       MarkdownColumns(studies::AblationColumns())},
      {"validity.csv", "qocsim validity; a row per (gain, spread) cell; validity.json's cells",
       MarkdownColumns(studies::ValidityColumns())},
      {"periods.csv, design.csv",
       "qocsim periods, qocsim design; a row per (period, gain, late-command policy)",
       MarkdownColumns(studies::PeriodColumns())},
      {"results.csv", "qocsim paper; a row per case; results.json's cases",
       MarkdownColumns(studies::PaperCaseColumns())},
      {"sweep.csv (compute plan)",
       "qocsim sweep; after the point and its axis values; a record's plan object",
       MarkdownColumns(batch::PlanSummaryColumns())},
  };
  return tables;
}

std::string OutputsMarkdown() {
  std::string md =
      "# Output columns\n\n"
      "Every table qocsim writes, column by column, as `qocsim columns` prints it (this page is "
      "that print; a test holds them equal). The columns are declared once in the code, and the "
      "CSV header, the CSV rows, the JSON objects and the Python columns are generated from that "
      "one list. Python gives a column `NAME_ms` as `NAME`, in seconds. An empty cell is a value "
      "that does not apply (JSON null, NaN in Python); `nan` and `inf` are numbers.\n";
  for (const OutputTable& t : OutputTables()) {
    md += fmt::format("\n## {}\n\n{}.\n\n{}", t.file, t.written, t.columns);
  }
  return md;
}

}  // namespace qocsim::api
