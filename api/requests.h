#pragma once
// What the commands compute, apart from how they take their options and print: the command line
// and the Python module (python/) fill the same requests and get the same results. Errors name
// the field ("target_bler"); the CLI shows it as its flag, Python as its argument.
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "control/qoc_table.h"
#include "core/fields.h"
#include "core/result.h"
#include "network/dimensioning.h"
#include "network/tbs.h"
#include "scheduler/solvers.h"
#include "sim/experiment.h"
#include "sim/scenario.h"
#include "studies/paper.h"

namespace qocsim::api {

// qocsim table: the table of the fields, or of a scene with its overrides.
struct TableRequest {
  control::QocTableConfig config;  // the fields write straight into it
  std::string scene;               // the scene's table instead of the fields'
  std::vector<std::string> set;    // with scene: key.path=value
  std::string scene_name = "--scene", set_name = "--set";  // how the caller spells them
  std::vector<std::string> fields_given;  // with a scene they are refused, naming the first
};
// Checks everything and compiles the table (its config is model.config).
core::Result<control::QocTableModel> CompileTable(const TableRequest& request);

// qocsim paper: the evaluation sweeps the pattern and sigma itself (kPaperKeysSwept).
inline const std::set<std::string> kPaperKeysSwept = {"pattern", "sigma"};
template <typename A>
void Fields(A& a, studies::PaperConfig& c) {
  a.Field("runs", c.sim_runs, core::fields::Int(2, 1'000'000'000),
          "closed-loop Monte-Carlo runs per case");
  sim::Fields(a, c.base);
  scheduler::Fields(a, c.solve);
}

// qocsim ablation: the seeds (>= 2, named `seeds_name`) and the work estimate of every level's
// runs, checked before anything is written.
core::Status CheckAblation(const sim::Experiment& experiment, int seeds, bool force,
                           const std::string& seeds_name);

// qocsim schedule: one plan of one scheme.
struct ScheduleRequest {
  sim::ScenarioConfig config;  // the fields write straight into it
  scheduler::SolveOptions solve;
  int scheme = 1;
};
struct ScheduleReport {
  sim::ScenarioConfig config;  // with the scheme
  sim::Scenario scenario;
  scheduler::SlotPlan plan;
};
core::Result<ScheduleReport> Schedule(const ScheduleRequest& request);
// plan.json: the problem and plan, with the parameters behind them and `command`.
std::string PlanJson(const ScheduleReport& report, const std::string& command);

struct DimensionRequest {
  network::DimensioningConfig cell;
  std::optional<double> sinr_db;  // picks the highest MCS meeting target_bler
  double target_bler = 0.1;
};

template <typename A>
void Fields(A& a, DimensionRequest& r) {
  network::FleetSizeField(a, r.cell.robots);
  network::CellFields(a, r.cell);
  network::LinkFields(a, r.cell.link);
}

struct DimensionReport {
  network::DimensioningConfig config;  // with the MCS the SINR chose
  network::DimensioningResult result;
  std::optional<double> block_error;  // at the SINR, when one was given
};
// Errors name the field ("target_bler", "sinr", "mcs", ...).
core::Result<DimensionReport> Dimension(const DimensionRequest& request);
nlohmann::ordered_json ToJson(const DimensionReport& report);

// One allocation: --mcs (with --mcs-table) or --qm with --rate (R x 1024).
struct TbsRequest {
  int prbs = 1, mcs = -1, mcs_table = 1, qm = 0, symbols = 14, dmrs_re = 12, overhead_re = 0,
      layers = 1;
  double rate_x1024 = 0, scaling = 1.0;
};

// The ranges are ComputeTbs's to check, with its messages.
template <typename A>
void Fields(A& a, TbsRequest& r) {
  namespace f = core::fields;
  const int lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  const double inf = std::numeric_limits<double>::infinity();
  a.Field("prbs", r.prbs, f::Int(lo, hi), "allocated PRBs");
  a.Field("mcs", r.mcs, f::Int(lo, hi), "MCS index (with mcs_table)");
  a.Field("mcs_table", r.mcs_table, f::Int(lo, hi), "1: 64QAM, 2: 256QAM");
  a.Field("qm", r.qm, f::Int(lo, hi), "modulation order (with rate)");
  a.Field("rate", r.rate_x1024, f::Real(-inf, inf), "target code rate R x 1024 (with qm)");
  a.Field("symbols", r.symbols, f::Int(lo, hi), "OFDM symbols of the allocation");
  a.Field("dmrs_re", r.dmrs_re, f::Int(lo, hi), "DM-RS REs per PRB");
  a.Field("overhead_re", r.overhead_re, f::Int(lo, hi), "N_oh REs per PRB: 0, 6, 12, 18");
  a.Field("layers", r.layers, f::Int(lo, hi), "MIMO layers, 1..4");
  a.Field("scaling", r.scaling, f::Real(-inf, inf), "TB scaling S: 1, 0.5, 0.25");
}

struct TbsReport {
  network::TbsParams params;
  network::TbsResult result;
};
core::Result<TbsReport> Tbs(const TbsRequest& request);
nlohmann::ordered_json ToJson(const TbsReport& report);

}  // namespace qocsim::api
