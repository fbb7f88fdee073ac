#include "control/qoc_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "control/moments.h"
#include "control/monte_carlo.h"
#include "core/enum_names.h"

namespace qocsim::control {
namespace {

using core::AtKey;
using core::BadInput;

using Point = TablePoint;

// What a table point keeps of one run.
struct RunSummary {
  double auc_sum = 0.0;
  double energy_sum = 0.0;
  double j_sum = 0.0, delta0_sum = 0.0;  // fleet: sum_i J_i, sum_i |delta_i(0)|^2
  int included = 0;
  int unstable = 0;
  int excluded = 0;
  bool diverged = false;
  std::vector<float> aucs;  // robot normalisation: the included robots' AUC, for quantiles
  std::int64_t loops = 0, late = 0, applied_late = 0, out_of_order = 0;
};

RunSummary Summarise(const RunMetrics& m, bool keep_aucs) {
  RunSummary s;
  const RunMetrics::FleetSums fleet = m.Fleet();
  s.j_sum = fleet.cost, s.delta0_sum = fleet.delta0_sq;
  for (const RobotMetrics& r : m.robots) {
    if (keep_aucs && !r.excluded) s.aucs.push_back(static_cast<float>(r.auc));
    if (r.excluded) {
      ++s.excluded;
      continue;
    }
    s.auc_sum += r.auc;
    s.energy_sum += r.energy;
    ++s.included;
    s.unstable += r.unstable;
  }
  s.diverged = m.diverged;
  s.loops = m.loops, s.late = m.commands_late, s.applied_late = m.commands_applied_late;
  s.out_of_order = m.commands_out_of_order;
  return s;
}

RunMetrics SimulatePoint(const QocTableConfig& c, const ConsensusModel& model, const Point& point,
                         std::size_t run) {
  core::RandomStream layout_rng = LayoutStream(c.seed, run);
  const std::vector<Point2> initial =
      UniformSquareLayout(c.consensus.robots, c.square_side, layout_rng);
  const std::vector<LoopParams> loops{point.loop};
  core::RandomLanes loop_rng(c.seed, {kLoopStream, point.key, run});
  if (point.measured) {
    return SimulateTimedRun(model, {&initial, nullptr, &loops}, *point.measured, loop_rng);
  }
  return SimulateRun(model, {&initial, nullptr, &loops}, loop_rng);
}

TableRow MakeRow(Curve curve, core::TimeNs d_e2e_ns, double p) {
  TableRow row;
  row.curve = curve;
  row.d_e2e_ns = d_e2e_ns;
  row.p = p;
  return row;
}

core::Result<std::vector<Point>> MakePoints(const QocTableConfig& c, const network::SlotGrid& grid,
                                            const network::DelayLaw& backhaul,
                                            const std::shared_ptr<const MeasuredLink>& measured) {
  std::vector<Point> points;
  const core::TimeNs h = grid.slot_ns();
  const int slots = grid.slots_per_period();
  auto key = [](Curve curve, std::size_t index) {
    return (static_cast<std::uint64_t>(curve) << 32) | index;
  };
  for (Curve curve : c.curves) {
    switch (curve) {
      case Curve::kDeterministic:
        for (int j = 0; j <= slots; ++j) {
          points.push_back(
              {MakeRow(curve, j * h, 1.0), LoopParams::SingleP(j * h, 1.0), key(curve, j)});
        }
        break;
      case Curve::kReliability:
        for (int j = 0; j < c.reliability_points; ++j) {
          const double p = static_cast<double>(j) / (c.reliability_points - 1);
          points.push_back({MakeRow(curve, 0, p), LoopParams::SingleP(0, p), key(curve, j)});
        }
        break;
      case Curve::kStochastic:
        for (int j = 0; j <= slots; ++j) {
          const LoopParams lp =
              LoopParams::Decomposed(j * h, c.q_ul, backhaul.Cdf(core::ToSeconds(j * h)), c.q_dl);
          points.push_back({MakeRow(curve, j * h, lp.p), lp, key(curve, j)});
        }
        break;
      case Curve::kGrid: {
        const auto pairs = ReachableDelayPairs(grid);
        for (std::size_t j = 0; j < pairs.size(); ++j) {
          const auto [e2e, alloc] = pairs[j];
          const LoopParams lp = LoopParams::Decomposed(
              e2e * h, c.q_ul, backhaul.Cdf(core::ToSeconds(alloc * h)), c.q_dl);
          TableRow row = MakeRow(curve, e2e * h, lp.p);
          row.d_alloc_ns = alloc * h;
          points.push_back({row, lp, key(curve, j)});
        }
        break;
      }
      case Curve::kMeasured: {
        // The row shows the mean loop delay and the share of loops whose packets both arrive.
        const double mean = MeanDelay(*measured->uplink) + MeanDelay(*measured->backhaul) +
                            MeanDelay(*measured->downlink);
        TableRow row = MakeRow(curve, std::llround(mean * 1e9), measured->q_ul * measured->q_dl);
        points.push_back({row, LoopParams::SingleP(0, 1.0), key(curve, 0), measured});
        break;
      }
    }
  }
  return points;
}

}  // namespace

std::vector<std::pair<int, int>> ReachableDelayPairs(const network::SlotGrid& grid) {
  std::set<std::pair<int, int>> pairs;
  const auto& ul = grid.ul_slots();
  const auto& dl = grid.dl_slots();
  for (std::size_t a = 0; a < ul.size(); ++a) {
    for (std::size_t b = a; b < ul.size(); ++b) {
      for (std::size_t f = 0; f < dl.size(); ++f) {
        if (dl[f] <= ul[b]) continue;
        for (std::size_t l = f; l < dl.size(); ++l) {
          pairs.insert({dl[l] + 1 - ul[a], dl[f] - ul[b] - 1});
        }
      }
    }
  }
  return {pairs.begin(), pairs.end()};
}

namespace {

// The parameter checks of a table; the models it needs are checked as they are built.
core::Status CheckParameters(const QocTableConfig& c) {
  if (c.runs < 2) return BadInput(fmt::format("must be >= 2, got {}", c.runs), AtKey("runs"));
  if (!(c.square_side > 0.0 && c.square_side <= kMaxSquareSide)) {
    return BadInput(fmt::format("must be in (0, {}] m", kMaxSquareSide), AtKey("square"));
  }
  if (c.curves.empty()) return BadInput("no curve asked for", AtKey("curve"));
  if (c.reliability_points < 2) return BadInput("must be >= 2", AtKey("reliability_points"));
  for (auto [q, name] : {std::pair{c.q_ul, "q_ul"}, std::pair{c.q_dl, "q_dl"}}) {
    if (!(q >= 0.0 && q <= 1.0))
      return BadInput(fmt::format("must be in [0, 1], got {}", q), AtKey(name));
  }
  return core::Ok{};
}

}  // namespace

core::Result<std::shared_ptr<const MeasuredLink>> MakeMeasuredLink(
    const QocTableConfig& c, std::shared_ptr<const network::DelayLaw> backhaul) {
  auto link = std::make_shared<MeasuredLink>();
  link->backhaul = std::move(backhaul);
  link->q_ul = c.q_ul, link->q_dl = c.q_dl;
  for (auto [config, law, name] : {std::tuple{&c.uplink, &link->uplink, "uplink"},
                                   {&c.downlink, &link->downlink, "downlink"}}) {
    auto made = network::MakeDelayLaw(*config);
    if (!made.ok()) {
      core::Error e = made.error();
      // A field of the law is named under its direction; a file it read keeps its file:line.
      if (e.AtField()) e.where = fmt::format("{}.{}", name, e.where);
      return e;
    }
    *law = std::move(*made);
  }
  return std::shared_ptr<const MeasuredLink>(std::move(link));
}

core::Result<TableMethod> ResolveTableMethod(const QocTableConfig& c, const MeasuredLink* link) {
  core::Status covered = CheckExactCovers(c.consensus);
  if (covered.ok() && std::count(c.curves.begin(), c.curves.end(), Curve::kMeasured) > 0) {
    std::shared_ptr<const MeasuredLink> built;
    if (!link) {
      auto backhaul = network::MakeDelayLaw(c.backhaul);
      if (!backhaul.ok()) return backhaul.error();
      auto made = MakeMeasuredLink(c, std::move(*backhaul));
      if (!made.ok()) return made.error();
      built = std::move(*made);
      link = built.get();
    }
    if (c.consensus.topology.kind != TopologyKind::kComplete) {
      covered = BadInput(
          "the exact method covers per-packet delays (curve measured) on the complete graph only "
          "(use the Monte-Carlo method)",
          AtKey("topology"));
    } else if (core::Status within = MeasuredLoopCovers(c.consensus, *link); !within.ok()) {
      // apply_if_newer past the period: the late form, if its commands take effect by the next
      // period; its refusal names its own limit.
      if (c.consensus.late_command == LateCommand::kApplyIfNewer) {
        within = LateFormCovers(c.consensus, *link);
      }
      // Named as asked (the method), with the field that keeps it from applying.
      if (!within.ok()) {
        covered = BadInput(fmt::format("{}: {}", within.error().where, within.error().message),
                           AtKey("method"));
      }
    }
  }
  const bool fleet = c.normalisation == AucNormalisation::kFleet;
  switch (c.method) {
    case TableMethod::kAuto:
      return covered.ok() && fleet ? TableMethod::kExact : TableMethod::kMonteCarlo;
    case TableMethod::kMonteCarlo:
      return TableMethod::kMonteCarlo;
    case TableMethod::kExact:
    case TableMethod::kBoth:  // both needs what exact needs
      if (!covered.ok()) return covered.error();
      if (!fleet) {
        return BadInput(
            "the exact method computes the fleet AUC; the robot normalisation needs "
            "the Monte-Carlo method",
            AtKey("normalisation"));
      }
      return c.method;
  }
  return TableMethod::kMonteCarlo;
}

namespace {

double Quantile(std::vector<float>& v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::ptrdiff_t>(std::floor(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

void ApplyAucMax(QocTable& table, double auc_max, double unstable_auc) {
  table.auc_max = auc_max;
  for (TableRow& row : table.rows) row.qoc = RobotQoc(row.auc_mean, auc_max, unstable_auc);
}

namespace {

// AUC_max, the largest stable AUC of the paper network's curves (not the measured point's: a
// measured scene's Q stays on the paper network's scale, docs/model.md §4b), and every row's QoC
// from it.
QocTable FinishTable(const QocTableConfig& c, QocTable table) {
  const double threshold = c.consensus.unstable_auc;
  double auc_max = 0.0;
  for (const TableRow& row : table.rows) {
    if (row.curve != Curve::kMeasured && row.auc_mean <= threshold) {
      auc_max = std::max(auc_max, row.auc_mean);
    }
  }
  ApplyAucMax(table, auc_max, threshold);
  return table;
}

}  // namespace

core::Result<QocTableModel> CompileQocTable(const QocTableConfig& c,
                                            std::shared_ptr<const network::DelayLaw> backhaul) {
  auto model = ConsensusModel::Make(c.consensus);
  if (!model.ok()) return model.error();
  QOCSIM_TRY(CheckParameters(c));
  auto grid = network::SlotGrid::Make(c.slot_grid.WithPeriod(c.consensus.period_ns));
  if (!grid.ok()) return grid.error();
  if (!backhaul) {
    auto law = network::MakeDelayLaw(c.backhaul);
    if (!law.ok()) return law.error();
    backhaul = std::move(*law);
  }
  // The link is checked whether or not its curve is asked: nothing given is silently unused.
  auto link = MakeMeasuredLink(c, backhaul);
  if (!link.ok()) return link.error();
  auto method = ResolveTableMethod(c, link->get());
  if (!method.ok()) return method.error();
  std::shared_ptr<const MeasuredLink> measured;
  if (std::count(c.curves.begin(), c.curves.end(), Curve::kMeasured) > 0) {
    measured = std::move(*link);
  } else {
    for (auto [config, name] :
         {std::pair{&c.uplink, "uplink.law"}, {&c.downlink, "downlink.law"}}) {
      if (!QocTableConfig::IsZeroDelay(*config)) {
        return BadInput("is read only by the measured curve: add it to the curves, or drop it",
                        AtKey(name));
      }
    }
  }
  auto points = MakePoints(c, *grid, *backhaul, measured);
  if (!points.ok()) return points.error();
  for (TablePoint& p : *points) {
    if (!p.measured) {
      p.law = std::make_shared<const LoopLaw>(FixedLoopLaw(p.loop));
    } else if (auto law = MeasuredLoopLaw(c.consensus, *p.measured); law.ok()) {
      p.law = std::make_shared<const LoopLaw>(std::move(*law));
    } else if (auto late = MeasuredLateLoopLaw(c.consensus, *p.measured); late.ok()) {
      p.late_law = std::make_shared<const LateLoopLaw>(std::move(*late));
    }
  }
  QocTableModel m{c, *model, std::move(backhaul), std::move(*points), measured};
  m.config.method = *method;
  return m;
}

core::Status ValidateQocTableConfig(const QocTableConfig& c) {
  auto model = CompileQocTable(c);
  if (!model.ok()) return model.error();
  return core::Ok{};
}

core::Result<QocTable> ComputeQocTable(const QocTableConfig& c, const ProgressFn& progress) {
  auto model = CompileQocTable(c);
  if (!model.ok()) return model.error();
  return ComputeQocTable(*model, progress);
}

namespace {

// The exact method: each point's fleet AUC by moment recursion, one work item per point.
std::vector<TableRow> ExactRows(const QocTableModel& model, const ProgressFn& progress) {
  const QocTableConfig& c = model.config;
  return RunMonteCarlo<TableRow>(
      model.points.size(), 1, static_cast<unsigned>(c.threads),
      [&](std::size_t j, std::size_t) {
        TableRow row = model.points[j].row;
        row.method = TableMethod::kExact;
        const TablePoint& point = model.points[j];
        ExactPoint e;
        if (point.late_law) {
          e = *ExactModalFleetAuc(model.consensus, *point.late_law, c.square_side);
        } else if (point.measured) {
          e = *ExactFleetAuc(model.consensus, *point.law, c.square_side);
        } else {
          e = *ExactFleetAuc(model.consensus, point.loop, c.square_side);
        }
        if (point.late_law) {
          row.late_share = point.late_law->late_share();
          row.applied_late_share = point.late_law->applied_late_share();
          row.out_of_order_share = point.late_law->out_of_order_share();
        } else if (point.measured) {
          // Within its period or never: no command is applied late or out of order.
          row.late_share = point.law->late, row.applied_late_share = 0.0;
          row.out_of_order_share = 0.0;
        }
        row.auc_mean = e.fleet_auc;
        row.ms_radius = e.ms_radius;
        row.energy_mean = e.energy_mean;
        row.diverged_runs = e.diverged;
        row.unstable_fraction = row.auc_mean <= c.consensus.unstable_auc ? 0.0 : 1.0;
        return row;
      },
      progress);
}

}  // namespace

namespace {

// The Monte-Carlo method: runs x points work items, then each point's statistics.
std::vector<TableRow> MonteCarloRows(const QocTableModel& model, const ProgressFn& progress) {
  const QocTableConfig& c = model.config;
  const std::vector<Point>& points = model.points;
  std::vector<TableRow> rows;
  const std::size_t runs = static_cast<std::size_t>(c.runs);
  const bool robot = c.normalisation == AucNormalisation::kRobot;
  const std::vector<RunSummary> summaries = RunMonteCarlo<RunSummary>(
      points.size(), runs, c.threads,
      [&](std::size_t j, std::size_t r) {
        return Summarise(SimulatePoint(c, model.consensus, points[j], r), robot);
      },
      progress);

  for (std::size_t j = 0; j < points.size(); ++j) {
    TableRow row = points[j].row;
    double auc_sum = 0.0, energy_sum = 0.0;
    std::int64_t included = 0, unstable = 0;
    std::vector<double> run_means(runs), j_sums(runs), delta0_sums(runs);
    std::vector<float> aucs;
    std::int64_t loops = 0, late = 0, applied_late = 0, out_of_order = 0;
    for (std::size_t r = 0; r < runs; ++r) {
      const RunSummary& s = summaries[j * runs + r];
      loops += s.loops, late += s.late, applied_late += s.applied_late;
      out_of_order += s.out_of_order;
      j_sums[r] = s.j_sum, delta0_sums[r] = s.delta0_sum;
      aucs.insert(aucs.end(), s.aucs.begin(), s.aucs.end());
      auc_sum += s.auc_sum;
      energy_sum += s.energy_sum;
      included += s.included;
      unstable += s.unstable;
      row.excluded_robots += s.excluded;
      row.diverged_runs += s.diverged;
      run_means[r] = s.included > 0 ? s.auc_sum / s.included : 0.0;
    }
    row.method = TableMethod::kMonteCarlo;
    row.normalisation = c.normalisation;
    if (points[j].measured) {
      const double n = static_cast<double>(loops);
      row.late_share = late / n, row.applied_late_share = applied_late / n;
      row.out_of_order_share = out_of_order / n;
    }
    row.energy_mean = energy_sum / static_cast<double>(included);
    if (robot) {
      row.auc_mean = auc_sum / static_cast<double>(included);
      row.auc_ci95 = EstimateMean(run_means).ci95;
      row.auc_median = Quantile(aucs, 0.5);
      row.auc_p90 = Quantile(aucs, 0.9);
    } else {
      const Estimate fleet = EstimateRatio(j_sums, delta0_sums);
      row.auc_mean = fleet.mean, row.auc_ci95 = fleet.ci95;
    }
    if (row.diverged_runs > 0) row.auc_ci95 = std::numeric_limits<double>::infinity();
    row.unstable_fraction = static_cast<double>(unstable) / static_cast<double>(included);
    if (points[j].late_law) {
      if (const auto rho = ModalMeanSquareRadius(model.consensus, *points[j].late_law); rho.ok()) {
        row.ms_radius = *rho;
      }
    } else if (points[j].law) {
      if (const auto rho = MeanSquareRadius(model.consensus, *points[j].law); rho.ok()) {
        row.ms_radius = *rho;
      }
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

QocTable ComputeQocTable(const QocTableModel& model, const ProgressFn& progress) {
  const QocTableConfig& c = model.config;
  QocTable table;
  table.backhaul = model.backhaul->Describe();
  if (model.measured) {
    table.uplink = model.measured->uplink->Describe();
    table.downlink = model.measured->downlink->Describe();
  }
  if (c.method != TableMethod::kBoth) {
    table.rows = c.method == TableMethod::kExact ? ExactRows(model, progress)
                                                 : MonteCarloRows(model, progress);
    return FinishTable(c, std::move(table));
  }
  // Both, side by side: each point's Monte-Carlo row, its distance from the exact value in
  // units of its CI, then the exact row. QoC and AUC_max come from the exact rows.
  QocTable exact = FinishTable(c, {ExactRows(model, {}), 0.0, {}});
  QocTable sampled = FinishTable(c, {MonteCarloRows(model, progress), 0.0, {}});
  for (std::size_t j = 0; j < exact.rows.size(); ++j) {
    TableRow mc = sampled.rows[j];
    const double gap = mc.auc_mean - exact.rows[j].auc_mean;
    if (mc.auc_ci95 > 1e-9 * std::abs(mc.auc_mean))
      mc.diff_ci = gap / mc.auc_ci95;  // else: no noise
    mc.qoc = RobotQoc(mc.auc_mean, exact.auc_max, c.consensus.unstable_auc);
    table.rows.push_back(mc);
    table.rows.push_back(exact.rows[j]);
  }
  table.auc_max = exact.auc_max;
  return table;
}

core::Result<RunMetrics> ReplayTableRun(const QocTableConfig& c, std::size_t point,
                                        std::size_t run) {
  auto model = CompileQocTable(c);
  if (!model.ok()) return model.error();
  if (point >= model->points.size()) return BadInput("no such table point", AtKey("point"));
  return SimulatePoint(c, model->consensus, model->points[point], run);
}

const char* ToString(Curve curve) { return core::NameOf(kCurveNames, curve); }
const char* ToString(TableMethod method) { return core::NameOf(kTableMethodNames, method); }
core::Result<TableMethod> ParseTableMethod(const std::string& text) {
  return core::ParseName(kTableMethodNames, text, "table method");
}
const char* ToString(AucNormalisation n) { return core::NameOf(kNormalisationNames, n); }
core::Result<AucNormalisation> ParseAucNormalisation(const std::string& text) {
  return core::ParseName(kNormalisationNames, text, "normalisation");
}
core::Result<Curve> ParseCurve(const std::string& text) {
  return core::ParseName(kCurveNames, text, "curve");
}

}  // namespace qocsim::control
