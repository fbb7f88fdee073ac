#include "sim/experiment.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "control/monte_carlo.h"
#include "core/assignment.h"
#include "core/input_file.h"
#include "network/link_loss.h"
#include "scheduler/solvers.h"
#include "sim/footprint.h"
#include "sim/packet_trace.h"

namespace qocsim::sim {
namespace {

constexpr std::uint64_t kHeadingStream = 0x48454144ULL;  // "HEAD"
constexpr std::uint64_t kRunStream = 0x52554EULL;        // "RUN"
constexpr std::uint64_t kChannelStream = 0x4348414EULL;  // "CHAN"

Footprint FootprintOf(const SceneConfig& s) {
  return {s.robots.agv.length, s.robots.agv.width, s.robots.agv.lookahead};
}

// Ideal robots are points (the paper's i.i.d. uniform layouts); physical ones are bodies that
// must not overlap at t = 0.
bool HasBodies(const SceneConfig& s) { return s.robots.model != RobotModel::kIdeal; }

// Uniform in the square; bodies by rejection: a draw whose body is not clear of the robots
// already placed is drawn again, within a budget of draws. Without overlaps the layout is the
// same as the points' one. The controlled points also start at least the barrier's distance
// apart (body diagonal + 2 lookahead + robots.safety.margin, agv/safety.h), where its guarantee
// holds, whatever the safety mode: the modes of one scene and seed start from the same layout.
core::Result<std::vector<core::Point2>> UniformLayout(const SceneConfig& s,
                                                      const std::vector<double>& yaw) {
  const RobotsConfig& r = s.robots;
  const int n = s.robots_count();
  core::RandomStream rng = control::LayoutStream(s.seed(), 0);
  if (!HasBodies(s)) return control::UniformSquareLayout(n, r.square, rng);
  const Footprint f = FootprintOf(s);
  std::vector<core::Point2> pts;
  const double apart = SlotPitch(f, r.safety.margin);
  const long budget = 1000L * n;
  long draws = 0;
  while (static_cast<int>(pts.size()) < n) {
    if (++draws > budget) {
      return s.Fail(
          "robots.square",
          fmt::format("{} bodies {} m apart{} do not fit a {} m square ({} placed after "
                      "{} draws): enlarge robots.square or lower robots.clearance",
                      n, r.clearance, fmt::format(" (controlled points {:.3g} m apart)", apart),
                      r.square, pts.size(), budget));
    }
    core::Point2 p;
    p.x = rng.Uniform(-0.5 * r.square, 0.5 * r.square);
    p.y = rng.Uniform(-0.5 * r.square, 0.5 * r.square);
    const std::size_t i = pts.size();
    bool clear = true;
    for (std::size_t j = 0; j < i && clear; ++j) {
      clear = Clear(f, pts[j], yaw[j], p, yaw[i], r.clearance) &&
              std::hypot(p.x - pts[j].x, p.y - pts[j].y) >= apart;
    }
    if (clear) pts.push_back(p);
  }
  return pts;
}

core::Result<std::vector<core::Point2>> FormationSlots(const SceneConfig& s);

// A file of x,y lines [m] (lines starting '#' or 'x' skipped), each named by file:line.
core::Result<std::vector<core::Point2>> ReadPointsCsv(const std::string& path, const char* what) {
  auto text = core::ReadInputFile(path, 64 * core::kMiB, what);
  if (!text.ok()) return text.error();
  std::vector<core::Point2> pts;
  std::istringstream in(*text);
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.empty() || line[0] == '#' || line[0] == 'x') continue;
    const auto row = core::ParseCsvNumbers(line, 2);
    if (!row) {
      return core::BadInput("expected 'x,y': two finite numbers in metres",
                            core::AtFile(fmt::format("{}:{}", path, line_no)));
    }
    if (!(std::abs((*row)[0]) <= control::kMaxSquareSide &&
          std::abs((*row)[1]) <= control::kMaxSquareSide)) {
      return core::BadInput(fmt::format("a position beyond {} m", control::kMaxSquareSide),
                            core::AtFile(fmt::format("{}:{}", path, line_no)));
    }
    pts.push_back({(*row)[0], (*row)[1]});
  }
  return pts;
}

core::Result<std::vector<core::Point2>> InitialLayout(const SceneConfig& s,
                                                      const std::vector<double>& yaw) {
  const RobotsConfig& r = s.robots;
  const int n = s.robots_count();
  std::vector<core::Point2> pts;
  if (r.layout == Layout::kUniform) return UniformLayout(s, yaw);
  if (r.layout == Layout::kSlots) {
    // Each robot near its own slot: the disturbance a formation-keeping loop corrects.
    auto slots = FormationSlots(s);
    if (!slots.ok()) return slots.error();
    core::RandomStream rng = control::LayoutStream(s.seed(), 0);
    for (const core::Point2& slot : *slots) {
      pts.push_back(
          {slot.x + rng.Uniform(-r.jitter, r.jitter), slot.y + rng.Uniform(-r.jitter, r.jitter)});
    }
    if (HasBodies(s)) {
      if (auto pair = FirstOverlap(FootprintOf(s), pts, yaw, r.clearance)) {
        return s.Fail("robots.jitter",
                      fmt::format("robots {} and {} are closer than robots.clearance = {} m off "
                                  "their slots",
                                  pair->first, pair->second, r.clearance));
      }
    }
    return pts;
  }
  if (r.layout == Layout::kGrid) {
    const int w = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) {
      pts.push_back({(i % w - (w - 1) / 2.0) * r.spacing, (i / w - (w - 1) / 2.0) * r.spacing});
    }
    if (HasBodies(s)) {
      if (auto pair = FirstOverlap(FootprintOf(s), pts, yaw, r.clearance)) {
        return s.Fail("robots.spacing",
                      fmt::format("robots {} and {} are closer than robots.clearance = {} m at "
                                  "this spacing and their headings (any headings are clear from "
                                  "{:.3g} m)",
                                  pair->first, pair->second, r.clearance,
                                  SlotPitch(FootprintOf(s), r.clearance)));
      }
    }
    return pts;
  }
  auto read = ReadPointsCsv(r.csv, "layout file");
  if (!read.ok()) return read.error();
  pts = std::move(*read);
  if (static_cast<int>(pts.size()) != n) {
    return core::BadInput(fmt::format("has {} positions for robots.count = {}", pts.size(), n),
                          core::AtFile(r.csv));
  }
  if (HasBodies(s)) {
    if (auto pair = FirstOverlap(FootprintOf(s), pts, yaw, r.clearance)) {
      return core::BadInput(
          fmt::format("the bodies of robots {} and {} (data rows {} and {}) are closer than "
                      "robots.clearance = {} m",
                      pair->first, pair->second, pair->first + 1, pair->second + 1, r.clearance),
          core::AtFile(r.csv));
    }
  }
  return pts;
}

// The formation's slots around the origin, at least SlotPitch apart, so bodies there are clear
// whatever their headings (empty without a formation).
core::Result<std::vector<core::Point2>> FormationSlots(const SceneConfig& s) {
  const int n = s.robots_count();
  // Robots that start off their slots (layout slots) keep their clearance: up to jitter per
  // axis each, so neighbours 2 sqrt(2) jitter further apart.
  const double jitter =
      s.robots.layout == Layout::kSlots ? 2 * std::sqrt(2.0) * s.robots.jitter : 0;
  const double pitch = SlotPitch(FootprintOf(s), s.robots.clearance) + jitter;
  std::vector<core::Point2> out;
  if (s.formation.shape == Formation::kCircle) {
    // Default radius: neighbouring slots one pitch apart.
    const double radius =
        s.formation.radius > 0 ? s.formation.radius : pitch / (2 * std::sin(M_PI / n));
    if (2 * radius * std::sin(M_PI / n) < pitch * (1 - 1e-12)) {
      return s.Fail(
          "formation.radius",
          fmt::format("slots {:.3g} m apart: the bodies need {:.3g} m (radius >= {:.3g} m)",
                      2 * radius * std::sin(M_PI / n), pitch, pitch / (2 * std::sin(M_PI / n))));
    }
    for (int i = 0; i < n; ++i) {
      out.push_back({radius * std::cos(2 * M_PI * i / n), radius * std::sin(2 * M_PI * i / n)});
    }
  } else if (s.formation.shape == Formation::kCsv) {
    auto read = ReadPointsCsv(s.formation.csv, "formation file");
    if (!read.ok()) return read.error();
    out = std::move(*read);
    if (static_cast<int>(out.size()) != n) {
      return core::BadInput(fmt::format("has {} slots for robots.count = {}", out.size(), n),
                            core::AtFile(s.formation.csv));
    }
    for (std::size_t j = 1; j < out.size(); ++j) {
      for (std::size_t i = 0; i < j; ++i) {
        const double d = std::hypot(out[i].x - out[j].x, out[i].y - out[j].y);
        if (HasBodies(s) && d < pitch * (1 - 1e-12)) {
          return core::BadInput(fmt::format("slots {} and {} (data rows {} and {}) are {:.3g} m "
                                            "apart: the bodies need {:.3g} m",
                                            i, j, i + 1, j + 1, d, pitch),
                                core::AtFile(s.formation.csv));
        }
      }
    }
  } else if (s.formation.shape == Formation::kGrid) {
    if (s.formation.spacing < pitch) {
      return s.Fail("formation.spacing", fmt::format("slots {} m apart: the bodies need {:.3g} m",
                                                     s.formation.spacing, pitch));
    }
    const int w = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) {
      out.push_back({(i % w - (w - 1) / 2.0) * s.formation.spacing,
                     (i / w - (w - 1) / 2.0) * s.formation.spacing});
    }
  }
  return out;
}

// Formation offsets. Robots that start at the slots (layout slots) keep their own; otherwise
// formation.assignment hands the slots out: given (robot i, slot i), optimal (least summed
// squared distance from each robot to its slot around the centroid: straight paths to the slots
// then never cross) or bearing (the k-th robot by initial bearing around the centroid gets the
// k-th slot by bearing).
core::Result<std::vector<core::Point2>> Offsets(const SceneConfig& s,
                                                const std::vector<core::Point2>& initial) {
  const int n = s.robots_count();
  auto slots = FormationSlots(s);
  if (!slots.ok() || slots->empty() || s.robots.layout == Layout::kSlots ||
      s.formation.assignment == Assignment::kGiven) {
    return slots;
  }
  const std::vector<core::Point2>& out = *slots;
  core::Point2 c;
  for (const auto& p : initial) c.x += p.x / n, c.y += p.y / n;
  std::vector<core::Point2> assigned(n);
  if (s.formation.assignment == Assignment::kOptimal) {
    std::vector<std::vector<double>> cost(n, std::vector<double>(n));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double dx = c.x + out[j].x - initial[i].x, dy = c.y + out[j].y - initial[i].y;
        cost[i][j] = dx * dx + dy * dy;
      }
    }
    const std::vector<int> slot = core::MinCostAssignment(cost);
    for (int i = 0; i < n; ++i) assigned[i] = out[slot[i]];
    return assigned;
  }
  auto by_bearing = [](const std::vector<core::Point2>& pts, core::Point2 centre) {
    std::vector<int> order(pts.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return std::atan2(pts[a].y - centre.y, pts[a].x - centre.x) <
             std::atan2(pts[b].y - centre.y, pts[b].x - centre.x);
    });
    return order;
  };
  const std::vector<int> robots = by_bearing(initial, c), slots_order = by_bearing(out, {0, 0});
  for (int k = 0; k < n; ++k) assigned[robots[k]] = out[slots_order[k]];
  return assigned;
}

// The scene seed's draws: the headings, the initial layout and the formation offsets.
core::Status DrawLayout(Experiment& e) {
  const SceneConfig& s = e.scene;
  e.yaw.clear();
  core::RandomStream heading(s.seed(), {kHeadingStream});
  for (int i = 0; i < s.robots_count(); ++i) e.yaw.push_back(heading.Uniform(-M_PI, M_PI));
  auto initial = InitialLayout(s, e.yaw);
  if (!initial.ok()) return initial.error();
  e.initial = std::move(*initial);
  auto offsets = Offsets(s, e.initial);
  if (!offsets.ok()) return offsets.error();
  e.offsets = std::move(*offsets);
  return core::Ok{};
}

// Stage kModel: every check, and the parts that need no table.
core::Status CompileModel(Experiment& e) {
  const SceneConfig& s = e.scene;
  auto model = CompileScenario(s.scenario, [&](const char* section, const core::Error& err) {
    // A library error names its own field ("sigma"), or a file it read (file:line).
    return err.AtField() ? s.Fail(fmt::format("{}.{}", section, err.where), err.message) : err;
  });
  if (!model.ok()) return model.error();
  e.model = std::move(*model);
  if (s.scenario.link == LinkModel::kMeasured) {  // no slot plan: its keys would go unused
    for (const std::string& key : KeysChangedFromDefaults(s)) {
      const bool table_key = key == "scheduler.table_runs" || key == "scheduler.table_method" ||
                             key == "scheduler.normalisation";
      if ((key.rfind("scheduler.", 0) == 0 && !table_key) || key == "network.reliability_rule") {
        return s.Fail(key,
                      "network.link: measured has no slot plan (the scheduler does not apply): "
                      "drop it, or use network.link: slots");
      }
    }
  }
  if (s.loss.model == LossModel::kGilbertElliott && s.scenario.PerPacketDelays()) {
    return s.Fail("network.loss_model",
                  "gilbert_elliott shapes the slot plan's losses; per-packet delays (network.link: "
                  "measured, network.trace) bring their own");
  }
  if (s.loss.model == LossModel::kBernoulli && s.loss.mean_burst != LossConfig{}.mean_burst) {
    return s.Fail("network.loss_burst", "is read only by network.loss_model: gilbert_elliott");
  }
  const core::TimeNs h = e.model.grid.slot_ns(), dt = s.physics_dt_ns, tau = s.period_ns();
  if (h % dt != 0 && dt % h != 0) {
    return s.Fail("simulation.physics_dt",
                  fmt::format("must divide the {} slot or be a multiple of it, got {}",
                              core::FormatDuration(h), core::FormatDuration(dt)));
  }
  if (dt > tau || tau % dt != 0)
    return s.Fail("simulation.physics_dt", "must divide the control period");
  return DrawLayout(e);
}

// Stage kPlan: the table, the problem with per-robot links, the plan.
core::Status CompilePlan(Experiment& e, const control::ProgressFn& progress) {
  const SceneConfig& s = e.scene;
  e.table = control::ComputeQocTable(e.model.table, progress);
  if (s.scenario.PerPacketDelays()) {  // no slot plan: the grid only draws the pattern
    e.problem.grid = e.model.grid;
    e.problem.scheme = s.scenario.scheme;
    e.plan.robots.assign(s.robots_count(), {});
    e.plan.solver = "none (per-packet delays)";
    e.link_success.assign(s.robots_count(), 1.0);
    return core::Ok{};
  }
  auto problem = MakeSlotProblem(s.scenario, e.model, e.table);
  if (!problem.ok()) return problem.error();
  e.problem = std::move(*problem);
  e.link_success.assign(s.robots_count(), 1.0);
  if (!s.robots.sinr_db.empty()) {  // per-robot links: own MCS, PRBs and link success
    std::vector<double> sinr = s.robots.sinr_db;
    if (sinr.size() == 1) sinr.assign(s.robots_count(), sinr[0]);
    auto fleet = network::DimensionFleet(s.scenario.cell, sinr);
    if (!fleet.ok()) return fleet.error();
    for (int i = 0; i < s.robots_count(); ++i) {
      e.problem.robots[i] = {fleet->robots[i].prb_ul, fleet->robots[i].prb_dl};
      e.link_success[i] = fleet->robots[i].q_ul;
    }
  }
  auto plan = scheduler::Solve(e.problem, s.solve);
  if (!plan.ok()) return plan.error();
  if (!scheduler::HasPlan(plan->status)) {
    return core::RuntimeFailure(
        fmt::format("no slot plan: {} ({})", ToString(plan->status), plan->reason),
        core::AtKey("scheduler"));
  }
  e.plan = std::move(*plan);
  return core::Ok{};
}

// A link direction with long-run loss `loss` in bursts of `mean_burst` packets; the two ends
// (never, always lost) have no bursts to shape.
core::Result<network::GilbertElliottConfig> BurstyChannel(double loss, double mean_burst) {
  if (loss <= 0.0) return network::GilbertElliottConfig{0.0, 1.0, 0.0, 1.0};
  if (loss >= 1.0) return network::GilbertElliottConfig{1.0, 0.0, 0.0, 1.0};
  return network::GilbertElliottConfig::FromLossAndBurst(loss, mean_burst);
}

// Stage kLoop: every robot's loop from its planned delays, link and backhaul deadline.
core::Status CompileLoop(Experiment& e) {
  const SceneConfig& s = e.scene;
  const ScenarioConfig& sc = s.scenario;
  const int n = s.robots_count();
  ClosedLoopSetup& su = e.loop;
  su.consensus = TableConfigFor(sc).consensus;  // N, tau, T, gain, topology, on_loss
  su.consensus.sample_offset_ns = e.problem.grid.SlotStart(e.plan.s0);
  su.initial = e.initial;
  su.yaw = e.yaw;
  su.offsets = e.offsets;
  const RobotsConfig& rc = s.robots;
  su.agv = rc.agv;
  su.safety = rc.safety;
  su.dt_ns = s.physics_dt_ns;
  su.model = rc.model;
  su.auc_max = e.table.auc_max;
  if (sc.PerPacketDelays()) {
    su.consensus.sample_offset_ns = 0;
    su.loops.assign(n, control::LoopParams::SingleP(0, 1.0));  // the timed loops decide
    su.backhaul_ok.assign(n, 1.0);
    if (sc.trace.empty()) {
      su.measured = e.model.table.measured;
    } else {
      const control::ConsensusConfig& c = su.consensus;
      const std::int64_t periods = (c.horizon_ns + c.period_ns - 1) / c.period_ns;
      auto fates = ReadTrace(sc.trace, n, periods, c.period_ns, 0);
      if (!fates.ok()) return fates.error();
      su.replay = std::make_shared<const std::vector<control::PacketFate>>(std::move(*fates));
    }
    return core::Ok{};
  }
  for (int i = 0; i < n; ++i) {
    const scheduler::RobotPlan& r = e.plan.robots[i];
    const core::TimeNs deadline =
        sc.rule == scheduler::ReliabilityRule::kAlloc ? r.d_alloc_ns : r.d_e2e_ns;
    const double f = e.model.backhaul->Cdf(core::ToSeconds(deadline));
    const double q_ul = sc.table.q_ul * e.link_success[i], q_dl = sc.table.q_dl * e.link_success[i];
    su.loops.push_back(control::LoopParams::Decomposed(r.d_e2e_ns, q_ul, f, q_dl));
    su.backhaul_ok.push_back(f);
    if (s.loss.model == LossModel::kGilbertElliott) {
      for (auto [q, channels] :
           {std::pair{q_ul, &su.uplink_channels}, std::pair{q_dl, &su.downlink_channels}}) {
        auto channel = BurstyChannel(1.0 - q, s.loss.mean_burst);
        if (!channel.ok()) return s.Fail("network.loss_burst", channel.error().message);
        channels->push_back(*channel);
      }
    }
  }
  return core::Ok{};
}

}  // namespace

core::Result<Experiment> CompileExperiment(const SceneConfig& scene, Stage stage,
                                           const control::ProgressFn& table_progress) {
  Experiment e;
  e.scene = scene;
  QOCSIM_TRY(CompileModel(e));
  QOCSIM_TRY(CompileTo(e, stage, table_progress));
  return e;
}

core::Status CompileTo(Experiment& e, Stage stage, const control::ProgressFn& table_progress) {
  if (e.stage < Stage::kPlan && stage >= Stage::kPlan) {
    QOCSIM_TRY(CompilePlan(e, table_progress));
    e.stage = Stage::kPlan;
  }
  if (e.stage < Stage::kLoop && stage >= Stage::kLoop) {
    QOCSIM_TRY(CompileLoop(e));
    e.stage = Stage::kLoop;
  }
  return core::Ok{};
}

core::Result<Experiment> WithLayoutOf(const Experiment& e, std::uint64_t seed) {
  Experiment out = e;
  out.scene.scenario.table.seed = seed;
  QOCSIM_TRY(DrawLayout(out));
  if (out.stage >= Stage::kLoop) {
    out.loop = {};  // built again from the new layout
    QOCSIM_TRY(CompileLoop(out));
  }
  return out;
}

core::Result<ClosedLoopResult> RunExperiment(const Experiment& e, RobotModel model,
                                             std::uint64_t seed, core::TimeNs frame_interval_ns,
                                             bool perfect_network,
                                             std::function<void()> before_period) {
  ClosedLoopSetup su = perfect_network ? WithPerfectNetwork(e.loop) : e.loop;
  su.before_period = std::move(before_period);
  su.model = model;
  su.frame_interval_ns = frame_interval_ns;
  core::RandomLanes rng(seed, {kRunStream});
  su.channel_seed = core::RandomStream(seed, {kChannelStream}).NextU64();
  return RunClosedLoop(su, rng);
}

core::Result<SceneRun> RunSceneWithTwin(const Experiment& e, bool twin,
                                        core::TimeNs frame_interval_ns,
                                        const std::function<void()>& before_period,
                                        const std::function<void()>& before_twin) {
  const RobotModel model = e.scene.robots.model;
  auto result = RunExperiment(e, model, e.scene.seed(), frame_interval_ns, false, before_period);
  if (!result.ok()) return result.error();
  SceneRun run{std::move(*result), std::nullopt};
  if (twin) {
    if (before_twin) before_twin();
    auto perfect = RunExperiment(e, model, e.scene.seed(), 0, true, before_period);
    if (!perfect.ok()) return perfect.error();
    run.perfect_twin = std::move(*perfect);
  }
  return run;
}

core::Result<control::QocTableModel> SceneTableModel(const SceneConfig& scene) {
  auto compiled = CompileExperiment(scene, Stage::kModel);
  if (!compiled.ok()) return compiled.error();
  return std::move(compiled->model.table);  // compiled from TableConfigFor: D_back within tau
}

}  // namespace qocsim::sim
