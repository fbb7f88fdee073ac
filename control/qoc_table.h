#pragma once
// The Monte-Carlo QoC table (docs/model.md §7): mean AUC over robots and runs as a function of loop
// delay and reliability, its 95% confidence interval, and the QoC derived from it.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/consensus.h"
#include "control/late_moments.h"
#include "control/moments.h"
#include "control/monte_carlo.h"
#include "control/timed_loop.h"
#include "core/enum_names.h"
#include "core/result.h"
#include "network/delay_law.h"
#include "network/dimensioning.h"
#include "network/slot_grid.h"

namespace qocsim::control {

enum class Curve {
  kDeterministic,  // delay d on the slot grid 0..tau, p = 1
  kReliability,    // d = 0, single-p loop with p from 0 to 1
  kStochastic,     // delay d, p = q_ul * F_back(d) * q_dl (the e2e rule)
  kGrid,      // G(d_e2e, d_alloc) over the slot pairs a pattern allows, p = q_ul F(d_alloc) q_dl
  kMeasured,  // one point: the measured link, UL + D_back + DL drawn per packet (Monte-Carlo)
};
inline constexpr core::EnumName<Curve> kCurveNames[] = {{Curve::kDeterministic, "deterministic"},
                                                        {Curve::kReliability, "reliability"},
                                                        {Curve::kStochastic, "stochastic"},
                                                        {Curve::kGrid, "grid"},
                                                        {Curve::kMeasured, "measured"}};

// How a table point's AUC is computed.
enum class TableMethod {
  kAuto,        // exact where it covers the model and the fleet normalisation, else Monte-Carlo
  kMonteCarlo,  // sampled over layouts and losses, with a 95% CI
  kExact,       // by moment recursion (control/moments.h): no sampling, no CI
  kBoth,        // both, side by side, the Monte-Carlo rows with their distance from the exact
};
inline constexpr core::EnumName<TableMethod> kTableMethodNames[] = {
    {TableMethod::kAuto, "auto"},
    {TableMethod::kMonteCarlo, "montecarlo"},
    {TableMethod::kExact, "exact"},
    {TableMethod::kBoth, "both"}};
const char* ToString(TableMethod method);
core::Result<TableMethod> ParseTableMethod(const std::string& text);

// What the AUC of a point is normalised by (docs/model.md §6, §13).
enum class AucNormalisation {
  kFleet,  // E[sum_i J_i] / E[sum_i |delta_i(0)|^2]: well posed, exact where covered
  kRobot,  // the paper's mean of J_i / |delta_i(0)|^2: no finite expectation for p < 1
};
inline constexpr core::EnumName<AucNormalisation> kNormalisationNames[] = {
    {AucNormalisation::kFleet, "fleet"}, {AucNormalisation::kRobot, "robot"}};
const char* ToString(AucNormalisation normalisation);
core::Result<AucNormalisation> ParseAucNormalisation(const std::string& text);

// A QoC table's options beside its consensus law and slot grid: what a scenario states for its
// table (ScenarioTable), whose fleet size, period, slot grid and curves are the cell's and rule's.
struct TableOptions {
  TableMethod method = TableMethod::kAuto;
  AucNormalisation normalisation = AucNormalisation::kFleet;
  int runs = 1000;  // Monte-Carlo runs per point, >= 2
  std::uint64_t seed = 1;
  int threads = 0;                   // 0: one per core; results do not depend on it
  double square_side = 20.0;         // initial layout: uniform in this square [m]
  int reliability_points = 21;       // p = 0, 1/(n-1), ..., 1
  double q_ul = 0.99;                // uplink success probability
  double q_dl = 0.99;                // downlink success probability
  network::DelayLawConfig backhaul;  // D_back
  // The measured link's one-way radio delays (curve measured; docs/model.md §4b).
  network::DelayLawConfig uplink = ZeroDelay(), downlink = ZeroDelay();
  static network::DelayLawConfig ZeroDelay() {
    network::DelayLawConfig c;
    c.kind = network::DelayLawKind::kConstant;
    c.mean_ns = 0;
    return c;
  }
  // Whether a direction is left at its default (no delay): the measured curve is not meant.
  static bool IsZeroDelay(const network::DelayLawConfig& c) {
    return c.kind == network::DelayLawKind::kConstant && c.mean_ns == 0 &&
           c.histogram_csv.empty() && c.format == network::HistogramFormat::kAuto &&
           c.unit == network::TimeUnit::kUnset;
  }
};

struct QocTableConfig : TableOptions {
  ConsensusConfig consensus;  // N, kappa, tau, T, topology, on_loss
  std::vector<Curve> curves = {Curve::kDeterministic, Curve::kReliability, Curve::kStochastic};
  network::SlotPattern slot_grid;  // mu sets the delay step; pattern for kGrid (tau: consensus)
};

struct TableRow {
  Curve curve = Curve::kDeterministic;
  core::TimeNs d_e2e_ns = 0;
  std::optional<core::TimeNs> d_alloc_ns;         // grid points only
  double p = 1.0;                                 // loop reliability
  TableMethod method = TableMethod::kMonteCarlo;  // the one that computed the row
  AucNormalisation normalisation = AucNormalisation::kFleet;
  // Mean-square spectral radius of the disagreement per period (< 1: stable); NaN where the
  // exact method does not cover the model.
  double ms_radius = std::numeric_limits<double>::quiet_NaN();
  double auc_mean = 0.0;  // over robots and runs [s] (exact: the fleet AUC)
  double auc_ci95 = 0.0;  // half-width, from the runs (exact: 0)
  // robot normalisation: median and 90th percentile of the robots' AUC over robots and runs.
  double auc_median = std::numeric_limits<double>::quiet_NaN();
  double auc_p90 = std::numeric_limits<double>::quiet_NaN();
  // method both, Monte-Carlo rows: (Monte-Carlo AUC - exact AUC) / the Monte-Carlo CI.
  double diff_ci = std::numeric_limits<double>::quiet_NaN();
  // curve measured: shares of the loops whose command was discarded as late, applied in a later
  // period, discarded as out of order (NaN elsewhere).
  double late_share = std::numeric_limits<double>::quiet_NaN();
  double applied_late_share = std::numeric_limits<double>::quiet_NaN();
  double out_of_order_share = std::numeric_limits<double>::quiet_NaN();
  double qoc = 0.0;                // (AUC_max - auc_mean) / AUC_max; 0 if unstable
  double energy_mean = 0.0;        // integral |u|^2 [m^2/s]
  double unstable_fraction = 0.0;  // robot-runs with AUC_i > threshold or diverged
  int diverged_runs = 0;
  std::int64_t excluded_robots = 0;  // robot-runs with |delta(0)| ~ 0
};

struct QocTable {
  std::vector<TableRow> rows;
  double auc_max = 0.0;          // largest stable mean AUC of the table
  std::string backhaul;          // the delay law, described
  std::string uplink, downlink;  // the measured link's laws, described (curve measured)
};

// One point of a table: its row identity and loop, and the key its streams derive from.
struct TablePoint {
  TableRow row;  // identity filled in; statistics after the runs
  LoopParams loop;
  std::uint64_t key;  // (curve, index within curve): independent of the other curves asked
  std::shared_ptr<const MeasuredLink> measured;  // curve measured: per-packet delays
  // The loop as the exact engine sees it (control/moments.h), built once; null where it does
  // not cover the measured link.
  std::shared_ptr<const LoopLaw> law;
  // The same for apply_if_newer commands that take effect in the next period
  // (control/late_moments.h); null otherwise.
  std::shared_ptr<const LateLoopLaw> late_law;
};

// A table ready to run: the checked config, the consensus model (N, tau, T), the backhaul law
// and the points in row order. Immutable; shared by the worker threads.
struct QocTableModel {
  QocTableConfig config;
  ConsensusModel consensus;
  std::shared_ptr<const network::DelayLaw> backhaul;
  std::vector<TablePoint> points;
  std::shared_ptr<const MeasuredLink> measured;  // built when the curve measured is asked
};

// Checks every parameter (naming the field) and builds the model. `backhaul`, when given, is the
// law already built from config.backhaul (an empirical histogram is then not read again).
core::Result<QocTableModel> CompileQocTable(const QocTableConfig& config,
                                            std::shared_ptr<const network::DelayLaw> backhaul = {});
core::Status ValidateQocTableConfig(const QocTableConfig& config);
// The measured link of a config: its uplink and downlink laws, `backhaul` and q_ul, q_dl.
core::Result<std::shared_ptr<const MeasuredLink>> MakeMeasuredLink(
    const QocTableConfig& config, std::shared_ptr<const network::DelayLaw> backhaul);
// The method a config resolves to: auto is exact where it covers the model and the
// normalisation, Monte-Carlo elsewhere; an explicit exact that cannot apply is an error.
// `link`: the measured link already built from the config (else built here when asked).
core::Result<TableMethod> ResolveTableMethod(const QocTableConfig& config,
                                             const MeasuredLink* link = nullptr);

// Every row's QoC against `auc_max`: one AUC_max shared by several tables (the largest stable AUC
// over all of them) makes their Q comparable.
void ApplyAucMax(QocTable& table, double auc_max, double unstable_auc);

// progress(done, total) is called serialised as runs complete.
QocTable ComputeQocTable(const QocTableModel& model, const ProgressFn& progress = {});
core::Result<QocTable> ComputeQocTable(const QocTableConfig& config,
                                       const ProgressFn& progress = {});

// Run `run` of table point `point` (in row order) alone: the same numbers the table's Monte-Carlo
// drew for it, from its key (seed, point, run) only.
core::Result<RunMetrics> ReplayTableRun(const QocTableConfig& config, std::size_t point,
                                        std::size_t run);

// The (d_e2e, d_alloc) pairs in slots that a pattern allows: some UL slots s0 <= sU and DL
// slots sU < f <= l give d_e2e = l + 1 - s0, d_alloc = f - sU - 1. Sorted, unique.
std::vector<std::pair<int, int>> ReachableDelayPairs(const network::SlotGrid& grid);

const char* ToString(Curve curve);
core::Result<Curve> ParseCurve(const std::string& text);

// How the table behind a plan is computed (scene section scheduler; flags of schedule, paper).
template <typename A>
void TableMethodFields(A& a, TableOptions& c, const char* method_key = "table_method") {
  namespace f = core::fields;
  a.Field(method_key, c.method, f::Choice(kTableMethodNames, "table method"),
          "QoC table: auto (exact where it applies) | exact (moment recursion) | montecarlo | "
          "both (table only)");
  a.Field("normalisation", c.normalisation, f::Choice(kNormalisationNames, "normalisation"),
          "AUC: fleet (sum J / sum |delta(0)|^2) | robot (the paper's per-robot mean)");
}

// The table's fields (the flags of `qocsim table`).
template <typename A>
void Fields(A& a, QocTableConfig& c) {
  namespace f = core::fields;
  TableMethodFields(a, c, "method");
  a.List("curve", c.curves, f::Choice(kCurveNames, "curve"),
         "curves: deterministic, reliability, stochastic, grid, measured (comma-separated)");
  a.Field("runs", c.runs, f::Int(2, 1'000'000'000), "Monte-Carlo runs per table point");
  network::FleetSizeField(a, c.consensus.robots);
  ControllerFields(a, c.consensus);
  HorizonField(a, c.consensus.horizon_ns);
  network::PeriodField(a, c.consensus.period_ns);
  a.Field("unstable_auc", c.consensus.unstable_auc, f::Real(1e-12, 1e300),
          "AUC [s] above which a robot is unstable");
  a.Field("mu", c.slot_grid.mu, f::Int(0, 4), "NR numerology (slot = 1 ms / 2^mu): the delay step");
  a.Field("pattern", c.slot_grid.pattern, f::Text(), "TDD pattern over U/D, for the grid curve");
  a.Field("reliability_points", c.reliability_points, f::Int(2, 1'000'000),
          "points of the reliability curve");
  LinkReliabilityFields(a, c.q_ul, c.q_dl);
  a.Field("square", c.square_side, f::Real(1e-3, kMaxSquareSide), "side of the initial square [m]");
  a.Field("threads", c.threads, f::Int(0, 4096),
          "worker threads (0: one per core); results do not change");
  SeedField(a, c.seed);
  a.Section("backhaul", [&] { network::Fields(a, c.backhaul); });
  a.Section("uplink", [&] { network::Fields(a, c.uplink); });
  a.Section("downlink", [&] { network::Fields(a, c.downlink); });
}

}  // namespace qocsim::control
