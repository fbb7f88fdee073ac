#include "sim/run.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "control/monte_carlo.h"
#include "network/link_loss.h"
#include "scheduler/solvers.h"

namespace qocsim::sim {
namespace {

constexpr std::uint64_t kHeadingStream = 0x48454144ULL;     // "HEAD"
constexpr std::uint64_t kRunStream = 0x52554EULL;           // "RUN"

core::Result<std::vector<core::Point2>> InitialLayout(const SceneConfig& s) {
  const RobotsConfig& r = s.robots;
  std::vector<core::Point2> pts;
  if (r.layout == Layout::kUniform) {
    core::RandomStream rng = control::LayoutStream(s.simulation.seed, 0);
    return control::UniformSquareLayout(r.count, r.square, rng);
  }
  if (r.layout == Layout::kGrid) {
    const int w = static_cast<int>(std::ceil(std::sqrt(r.count)));
    for (int i = 0; i < r.count; ++i) {
      pts.push_back({(i % w - (w - 1) / 2.0) * r.spacing, (i / w - (w - 1) / 2.0) * r.spacing});
    }
    return pts;
  }
  std::ifstream in(r.csv);
  if (!in) return core::BadInput("cannot open layout file", r.csv);
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.empty() || line[0] == '#' || line[0] == 'x') continue;
    std::istringstream row(line);
    core::Point2 p;
    char comma = 0;
    if (!(row >> p.x >> comma >> p.y) || comma != ',' || !std::isfinite(p.x) ||
        !std::isfinite(p.y)) {
      return core::BadInput("expected 'x,y' in metres", fmt::format("{}:{}", r.csv, line_no));
    }
    pts.push_back(p);
  }
  if (static_cast<int>(pts.size()) != r.count) {
    return core::BadInput(
        fmt::format("has {} positions for robots.count = {}", pts.size(), r.count), r.csv);
  }
  return pts;
}

// Formation slots, handed out by bearing around the centroid so robots do not cross the
// formation to reach their slot: the k-th robot by initial bearing gets the k-th slot by bearing.
std::vector<core::Point2> Offsets(const SceneConfig& s, const std::vector<core::Point2>& initial) {
  const int n = s.robots.count;
  std::vector<core::Point2> out;
  if (s.formation.shape == Formation::kCircle) {
    // Default radius: neighbours on the circle one body length plus a margin apart.
    const double pitch = std::hypot(s.robots.length, s.robots.width) + 0.3;
    const double radius = s.formation.radius > 0 ? s.formation.radius : pitch * n / (2 * M_PI);
    for (int i = 0; i < n; ++i) {
      out.push_back({radius * std::cos(2 * M_PI * i / n), radius * std::sin(2 * M_PI * i / n)});
    }
  } else if (s.formation.shape == Formation::kGrid) {
    const int w = static_cast<int>(std::ceil(std::sqrt(n)));
    for (int i = 0; i < n; ++i) {
      out.push_back({(i % w - (w - 1) / 2.0) * s.formation.spacing,
                     (i / w - (w - 1) / 2.0) * s.formation.spacing});
    }
  }
  if (out.empty()) return out;
  core::Point2 c;
  for (const auto& p : initial) c.x += p.x / n, c.y += p.y / n;
  auto by_bearing = [](const std::vector<core::Point2>& pts, core::Point2 centre) {
    std::vector<int> order(pts.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return std::atan2(pts[a].y - centre.y, pts[a].x - centre.x) <
             std::atan2(pts[b].y - centre.y, pts[b].x - centre.x);
    });
    return order;
  };
  const std::vector<int> robots = by_bearing(initial, c), slots = by_bearing(out, {0, 0});
  std::vector<core::Point2> assigned(n);
  for (int k = 0; k < n; ++k) assigned[robots[k]] = out[slots[k]];
  return assigned;
}

}  // namespace

core::Result<SceneRun> PrepareScene(const SceneConfig& scene) {
  SceneRun run;
  run.scene = scene;
  auto initial = InitialLayout(scene);
  if (!initial.ok()) return initial.error();
  ScenarioConfig sc;
  sc.cell = scene.cell;
  sc.table.runs = scene.scheduler.table_runs;
  sc.table.seed = scene.simulation.seed;
  sc.table.consensus = scene.controller;
  sc.table.q_ul = scene.q_ul;
  sc.table.q_dl = scene.q_dl;
  sc.table.backhaul = scene.backhaul;
  sc.rule = scene.rule;
  sc.scheme = scene.scheduler.scheme;
  sc.allow_split = scene.scheduler.allow_split;
  auto built = BuildScenario(sc);
  if (!built.ok()) return built.error();
  run.scenario = std::move(*built);
  const int n = scene.robots.count;
  // Per-robot links from SINR: own MCS, PRBs and link success.
  std::vector<double> q_link(n, 1.0);
  if (!scene.robots.sinr_db.empty()) {
    std::vector<double> sinr = scene.robots.sinr_db;
    if (sinr.size() == 1) sinr.assign(n, sinr[0]);
    auto fleet = network::DimensionFleet(scene.cell, sinr);
    if (!fleet.ok()) return fleet.error();
    for (int i = 0; i < n; ++i) {
      run.scenario.problem.robots[i] = {fleet->robots[i].prb_ul, fleet->robots[i].prb_dl};
      q_link[i] = fleet->robots[i].q_ul;
    }
  }
  auto plan = scheduler::Solve(run.scenario.problem, scene.scheduler.solve);
  if (!plan.ok()) return plan.error();
  if (!scheduler::HasPlan(plan->status)) {
    return core::RuntimeFailure(
        fmt::format("no slot plan: {} ({})", ToString(plan->status), plan->reason),
                                "scheduler");
  }
  run.plan = std::move(*plan);
  auto law = network::MakeDelayLaw(scene.backhaul);
  if (!law.ok()) return law.error();
  ClosedLoopSetup& su = run.setup;
  su.consensus = scene.controller;
  su.consensus.robots = n;
  su.consensus.period_ns = scene.cell.grid.period_ns;
  su.consensus.horizon_ns = scene.simulation.horizon_ns;
  su.consensus.sample_offset_ns = run.scenario.problem.grid.SlotStart(run.plan.s0);
  su.initial = *initial;
  core::RandomStream heading(scene.simulation.seed, {kHeadingStream});
  for (int i = 0; i < n; ++i) su.yaw.push_back(heading.Uniform(-M_PI, M_PI));
  su.offsets = Offsets(scene, *initial);
  for (int i = 0; i < n; ++i) {
    const scheduler::RobotPlan& r = run.plan.robots[i];
    const core::TimeNs deadline =
        scene.rule == scheduler::ReliabilityRule::kAlloc ? r.d_alloc_ns : r.d_e2e_ns;
    const double f = law.value()->Cdf(core::ToSeconds(deadline));
    const double q_ul = scene.q_ul * q_link[i], q_dl = scene.q_dl * q_link[i];
    su.loops.push_back(control::LoopParams::Decomposed(r.d_e2e_ns, q_ul, f, q_dl));
    su.backhaul_ok.push_back(f);
  }
  const RobotsConfig& rc = scene.robots;
  su.agv = {rc.v_max, rc.a_max,  rc.omega_max, rc.lookahead, rc.length,
            rc.width, rc.height, rc.mass,      rc.friction,  rc.collisions};
  su.dt_ns = scene.simulation.physics_dt_ns;
  su.model = scene.robots.model;
  su.auc_max = run.scenario.table.auc_max;
  return run;
}

core::Result<ClosedLoopResult> RunPrepared(const SceneRun& prepared, RobotModel model,
                                           std::uint64_t seed) {
  ClosedLoopSetup su = prepared.setup;
  su.model = model;
  core::RandomLanes rng(seed, {kRunStream});
  return RunClosedLoop(su, rng);
}

}  // namespace qocsim::sim
