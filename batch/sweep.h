#pragma once
// Parameter sweeps (docs/sweeps.md). A spec names a base scene and axes over its keys; a point is
// the scene with one value of every axis set; a work item is one (point, seed) closed-loop run,
// or one point's QoC table. An item is a pure function of the spec and its index (its random
// streams are keyed by the seed), so shards of the items, run anywhere in any order, merge to
// the bytes of one run.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/columns.h"
#include "core/result.h"
#include "scheduler/slot_problem.h"

namespace qocsim::batch {

enum class SweepCompute { kRun, kTable, kPlan };

// One axis: a key with its values, or several keys zipped (advanced together).
struct SweepAxis {
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> values;  // values[i][k]: the i-th value of keys[k]
  std::string where;                             // file:line of the axis
  std::vector<std::string> value_where;          // file:line of each value
};

struct SweepSpec {
  std::string source;  // the spec file, as given
  std::string text;    // its bytes (the sweep's identity; copied into every output)
  std::string base;    // the base scene, absolute
  std::string base_text;
  std::vector<std::pair<std::string, std::string>> set;  // fixed overrides of every point
  SweepCompute compute =
      SweepCompute::kRun;            // run: closed loops; table: QoC tables; plan: slot plans
  std::vector<SweepAxis> axes;       // the first varies slowest
  std::vector<std::uint64_t> seeds;  // run: one item per seed; empty: the scene's own seed
  std::vector<std::string> metrics;  // run: the fleet metrics of sweep.csv, with their CIs
  bool curves = false;               // run: each point's mean disagreement curve
  bool reference = false;            // run: each item also runs with a perfect network (Q_net)
  std::size_t max_points = 10000;    // more need --yes
  double max_core_hours = 12;        // estimated work above it [h on one core] needs --yes

  std::size_t points() const;
  std::size_t runs() const {
    return compute == SweepCompute::kRun && !seeds.empty() ? seeds.size() : 1;
  }
  std::size_t items() const { return points() * runs(); }
  // The axis keys in column order (zipped keys side by side).
  std::vector<std::string> AxisKeys() const;
  // The axis values of point p, in AxisKeys() order.
  std::vector<std::string> PointValues(std::size_t p) const;
  // The overrides of item i: the fixed set, the point's values, the seed.
  std::vector<std::string> ItemOverrides(std::size_t item) const;
};

// The fleet metrics a spec may name (keys of metrics.json's fleet block that are numbers).
const std::vector<std::string>& SweepMetricNames();

// Parses a spec's text (no file is touched: merge reads the copy a shard holds). Errors name
// the key with path:line.
core::Result<SweepSpec> ParseSweepSpec(const std::string& text, const std::string& path);
// Reads a spec, reads its base scene, and checks every axis value on it (each value set alone,
// the scene compiled), so a bad key or value is refused before any work.
core::Result<SweepSpec> LoadSweepSpec(const std::string& path);

// The sweep's identity: a digest of the qocsim version, the spec and the base scene.
std::string SweepId(const SweepSpec& spec);

// The expected cost of each point's items [s on one core] (the resource estimates').
core::Result<std::vector<double>> PointCosts(const SweepSpec& spec);
// The spec's work within its own limits: max_points and max_core_hours, unless `yes` (named
// `yes_name` in the error: "--yes", "yes=True"); the point costs on success. Errors name the spec.
core::Result<std::vector<double>> CheckSweepBudget(const SweepSpec& spec, bool yes,
                                                   const std::string& yes_name);
// The items [first, last) of shard k of n: contiguous, balanced by expected cost, every item in
// exactly one shard.
struct ItemRange {
  std::size_t first = 0, last = 0;
};
ItemRange ShardItems(const std::vector<double>& point_costs, std::size_t runs, std::size_t k,
                     std::size_t n);

// One item's result, as one line of JSON beginning {"item":<index>, (the journal's record).
core::Result<std::string> RunSweepItem(const SweepSpec& spec, std::size_t item);
// A run item's values, typed (compute: run): its fleet metrics in sim::FleetMetricColumns' order
// and its plan's objective. The same run as RunSweepItem's record.
struct SweepRunValues {
  std::vector<core::Cell> fleet;
  double plan_objective = 0.0;
};
core::Result<SweepRunValues> RunSweepValues(const SweepSpec& spec, std::size_t item);
// The item index of a record (from its prefix; the record is checked whole when merged).
core::Result<std::size_t> RecordItem(std::string_view record);

// A compute-plan point's summary: its record's "plan" object and its sweep.csv columns.
struct PlanSummary {
  scheduler::Scheme scheme;
  const scheduler::SlotPlan* plan;
};
const core::Columns<PlanSummary>& PlanSummaryColumns();

// The merged results of every item: `record(i)` gives item i's record, `write(name, content,
// append)` writes (or appends to) one output file. Files: sweep.csv, sweep.json, spec.yaml,
// points/<p>/... One point's records are held at a time; sweep.csv is appended point by point.
using OutputWriter = std::function<core::Status(const std::string&, const std::string&, bool)>;
// What a figure of the sweep needs (compute: run): each point's mean and CI of spec.metrics.
struct SweepSummary {
  std::vector<std::vector<double>> mean, ci95;  // [point][metric]; NaN: no mean
};
core::Result<SweepSummary> WriteSweepResults(
    const SweepSpec& spec, const std::function<core::Result<std::string>(std::size_t)>& record,
    const OutputWriter& write);

}  // namespace qocsim::batch
