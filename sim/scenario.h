#pragma once
// One scheduling scenario (the paper's §IV set-up): the cell is dimensioned (PRBs per robot and
// per slot), the QoC table of the reliability rule is computed on the pattern's slot grid, and
// the slot problem is assembled from both.
#include <functional>
#include <memory>
#include <string>

#include "control/qoc_table.h"
#include "core/enum_names.h"
#include "network/dimensioning.h"
#include "scheduler/slot_problem.h"
#include "scheduler/solvers.h"

namespace qocsim::sim {

// Whether a robot may spread its PRBs over several slots. auto: yes under the rate
// dimensioning (a data rate, the paper's), no under tbs ("one transport block per slot carries
// the whole packet").
enum class SplitMode { kAuto, kYes, kNo };
inline constexpr core::EnumName<SplitMode> kSplitModeNames[] = {
    {SplitMode::kAuto, "auto"}, {SplitMode::kYes, "true"}, {SplitMode::kNo, "false"}};

// The radio link: the TDD slot grid with a slot plan (docs/model.md §3-§4), or measured one-way
// delays drawn per packet with no plan (§4b).
enum class LinkModel { kSlots, kMeasured };
inline constexpr core::EnumName<LinkModel> kLinkModelNames[] = {{LinkModel::kSlots, "slots"},
                                                                {LinkModel::kMeasured, "measured"}};

// A scenario's QoC table: its options and consensus law. Its fleet size, period and slot grid
// are the cell's and its curves the reliability rule's (TableConfigFor joins them), so each of
// those has one holder.
struct ScenarioTable : control::TableOptions {
  control::ConsensusLaw consensus;  // kappa, T, topology, on_loss, late commands
};

struct ScenarioConfig {
  network::DimensioningConfig cell;  // robots, bandwidth, mu, period, pattern, MCS, payload
  ScenarioTable table;               // consensus law, runs, seed, backhaul, q_ul, q_dl
  scheduler::ReliabilityRule rule = scheduler::ReliabilityRule::kAlloc;
  scheduler::Scheme scheme = scheduler::Scheme::kMaxQoc;
  SplitMode split = SplitMode::kAuto;
  LinkModel link = LinkModel::kSlots;
  std::string trace;  // replay this packet trace instead of drawing (docs/model.md §4b)
  bool PerPacketDelays() const { return link == LinkModel::kMeasured || !trace.empty(); }
  bool AllowSplit() const {
    return split == SplitMode::kAuto ? cell.method == network::DimensioningMethod::kRate
                                     : split == SplitMode::kYes;
  }
};

template <typename A>
void SplitField(A& a, SplitMode& split) {
  a.Field("split", split, core::fields::Choice(kSplitModeNames, "split"),
          "a robot may spread its PRBs over several slots: auto (yes for rate, no for tbs "
          "dimensioning) | true | false");
}

// A scenario ready to schedule, each part built once: the dimensioned cell, the slot grid, the
// backhaul law and the QoC table of the reliability rule, compiled (not yet computed).
struct ScenarioModel {
  network::DimensioningResult dimensioning;
  network::SlotGrid grid;
  std::shared_ptr<const network::DelayLaw> backhaul;
  control::QocTableModel table;
};

// Where a library error goes: `section` is the group of keys its field belongs to ("network",
// "network.backhaul", "controller"); a scene turns that into its key and file:line.
using LocateError = std::function<core::Error(const char* section, const core::Error& error)>;

// Checks the cell and everything the table needs, naming the field, and builds the model.
core::Result<ScenarioModel> CompileScenario(const ScenarioConfig& config,
                                            const LocateError& locate = {});
core::Status ValidateScenario(const ScenarioConfig& config);

// The slot problem of a compiled scenario with its computed table.
core::Result<scheduler::SlotProblem> MakeSlotProblem(const ScenarioConfig& config,
                                                     const ScenarioModel& model,
                                                     const control::QocTable& table);

struct Scenario {
  network::DimensioningResult dimensioning;
  std::shared_ptr<const network::DelayLaw> backhaul;
  control::QocTable table;
  scheduler::SlotProblem problem;
};

// Compiles the scenario, computes the table (grid curve for alloc, stochastic curve for e2e) and
// builds the problem. `table_override`, when given, is used instead of computing one.
core::Result<Scenario> BuildScenario(const ScenarioConfig& config,
                                     const control::QocTable* table_override = nullptr);

// The QoC-table config a scenario computes: its curves for the rule, its pattern and period.
control::QocTableConfig TableConfigFor(const ScenarioConfig& config);

// A scenario's fields (the flags of schedule and paper).
template <typename A>
void Fields(A& a, ScenarioConfig& c) {
  namespace f = core::fields;
  network::FleetSizeField(a, c.cell.robots);
  network::CellFields(a, c.cell);
  control::ControllerFields(a, c.table.consensus);
  control::HorizonField(a, c.table.consensus.horizon_ns);
  a.Field("reliability_rule", c.rule, f::Choice(scheduler::kRuleNames, "reliability rule"),
          "the backhaul deadline: alloc (d_alloc, slot-accurate) | e2e (d_e2e, the paper's table)");
  SplitField(a, c.split);
  a.Field("table_runs", c.table.runs, f::Int(2, 1'000'000'000),
          "Monte-Carlo runs per QoC-table point");
  TableMethodFields(a, c.table);
  control::LinkReliabilityFields(a, c.table.q_ul, c.table.q_dl);
  a.Field("threads", c.table.threads, f::Int(0, 4096), "worker threads (0: one per core)");
  control::SeedField(a, c.table.seed);
  a.Section("backhaul", [&] { network::Fields(a, c.table.backhaul); });
}

}  // namespace qocsim::sim
