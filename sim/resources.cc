#include "sim/resources.h"

#include <fmt/format.h>

#include <algorithm>

#include "control/moments.h"
#include "network/slot_grid.h"

namespace qocsim::sim {
namespace {

// Costs per unit of work, measured on the reference machine (docs/performance.md), rounded up.
constexpr double kLoopSecondsPerRobotPeriod = 250e-9;  // ideal robots, the period's stages
double BodySecondsPerStep(RobotModel m) {              // one body, one physics step
  switch (m) {
    case RobotModel::kIdeal:
    case RobotModel::kLimited:
      return 0;
    case RobotModel::kRigid:
      return 1.5e-6;
    case RobotModel::kTyre:
      return 1.5e-6;
    case RobotModel::kWheeled:
      return 7e-6;
  }
  return 7e-6;
}
constexpr double kTableSecondsPerRobotPeriod = 4e-9;  // Monte-Carlo, 8 lanes
constexpr double kExactSecondsPerPeriod = 2e-7;       // the reduced recursion, per point
// The dense recursion (fixed graphs other than complete), per point and period: N^3 products
// of the moment blocks; measured 1.1e-3 s at N = 100 and 7.4e-3 s at N = 200 (ring).
constexpr double kDenseSecondsPerCubedRobotPeriod = 1.4e-9;
// A ring's table points (one loop, i.i.d. starts) take the circulant form instead: per robot and
// period, times (K / 5)^2 for K entries per robot (5, W + 5 under a timeout); measured 0.23 us
// at N = 400, 0.31 us at N = 1500 (K = 5), 1.95 us at N = 400 under timeout 8 (K = 13).
constexpr double kCirculantSecondsPerRobotPeriod = 4e-7;
// A run's curves, held until its statistics are taken: the first run 24 B per robot and period
// (disagreement, commands, packet flags), each further held run 10 B (measured: paper_d2 at
// 320 s and 640 s, with and without its twin).
constexpr double kFirstRunBytesPerRobotPeriod = 24, kHeldRunBytesPerRobotPeriod = 10;
// ... and a further held run's per-robot metrics, whatever its length (measured: ablation of 4
// robots over 21 periods, 2.6 kB a run; of 80 over 201, 195 kB).
constexpr double kHeldRunBytesPerRobot = 500;
// A recorded frame per robot: the pose, point and flags, and its trajectory.csv and
// recording.json text (measured: 30 and 60 fps against 1 fps, 379 B).
constexpr double kFrameBytesPerRobot = 400;
constexpr double kRenderSecondsPerPixel = 250e-9;     // OSMesa, software
constexpr double kStabilitySecondsPerRadius = 25e-6;  // one mean-square radius, decomposed
// One slot plan of 80 robots (CBC, scheme 1; measured 5-20 ms).
constexpr double kPlanSolveSeconds = 20e-3;

double Periods(core::TimeNs horizon_ns, core::TimeNs period_ns) {
  return static_cast<double>(horizon_ns) /
             static_cast<double>(std::max<core::TimeNs>(1, period_ns)) +
         1;
}

}  // namespace

std::size_t GridPoints(core::TimeNs period_ns, int mu) {
  const double slots = static_cast<double>(period_ns) /
                       static_cast<double>(network::SlotLengthNs(std::clamp(mu, 0, 6)));
  return static_cast<std::size_t>(std::clamp(slots * (slots + 1) / 2, 1.0, 1e9));
}

double SampledRunSeconds(int robots, double periods, double runs) {
  return runs * robots * periods * kTableSecondsPerRobotPeriod;
}

core::WorkEstimate EstimateClosedLoops(const SceneConfig& scene, RobotModel model, std::size_t runs,
                                       core::TimeNs frame_interval_ns, std::size_t held) {
  const double n = scene.robots_count(), horizon = static_cast<double>(scene.horizon_ns());
  const double periods = Periods(scene.horizon_ns(), scene.period_ns());
  const double steps =
      horizon / static_cast<double>(std::max<core::TimeNs>(1, scene.physics_dt_ns));
  const double frames =
      frame_interval_ns > 0 ? horizon / static_cast<double>(frame_interval_ns) + 1 : 0;
  core::WorkEstimate e;
  const double per_run =
      n * periods * kLoopSecondsPerRobotPeriod + n * steps * BodySecondsPerStep(model);
  e.seconds = static_cast<double>(runs) * per_run;
  const double extra = static_cast<double>(std::max<std::size_t>(held, 1) - 1);
  e.bytes = n * periods * (kFirstRunBytesPerRobotPeriod + extra * kHeldRunBytesPerRobotPeriod) +
            extra * n * kHeldRunBytesPerRobot + n * frames * kFrameBytesPerRobot;
  e.what = fmt::format("{} robots x {:.3g} periods x {} run(s){}", scene.robots_count(), periods,
                       runs, frames > 0 ? fmt::format(" and {:.3g} frames", frames) : "");
  e.field = "simulation.horizon";
  return e;
}

core::WorkEstimate EstimateClosedLoops(const SceneConfig& scene, std::size_t runs,
                                       core::TimeNs frame_interval_ns) {
  return EstimateClosedLoops(scene, scene.robots.model, runs, frame_interval_ns, runs);
}

core::WorkEstimate EstimateRun(const SceneConfig& scene, std::size_t runs,
                               core::TimeNs frame_interval_ns) {
  core::WorkEstimate e =
      core::Combine(EstimateCompile(scene), EstimateClosedLoops(scene, runs, frame_interval_ns));
  e.field = "simulation.horizon";
  return e;
}

core::WorkEstimate EstimateCompile(const SceneConfig& scene) {
  const bool measured = scene.scenario.PerPacketDelays();
  core::WorkEstimate e =
      EstimateTable(TableConfigFor(scene.scenario),  // the cell's N and tau, the rule's curves
                    measured ? 1 : GridPoints(scene.period_ns(), scene.scenario.cell.grid.mu));
  if (!measured) e.seconds += kPlanSolveSeconds;
  return e;
}

core::WorkEstimate EstimateTable(const control::QocTableConfig& c, std::size_t points) {
  const double n = c.consensus.robots, p = static_cast<double>(points);
  const double periods = Periods(c.consensus.horizon_ns, c.consensus.period_ns);
  core::WorkEstimate e;
  const auto method = control::ResolveTableMethod(c);
  const bool sampled = !(method.ok() && *method == control::TableMethod::kExact);
  const bool exact = !sampled || (method.ok() && *method == control::TableMethod::kBoth);
  const bool ring = c.consensus.topology.kind == control::TopologyKind::kRing;
  const bool dense = !ring && c.consensus.topology.kind != control::TopologyKind::kComplete;
  const double components = control::ExactStateEntries(c.consensus);
  const double exact_per_period =
      dense  ? std::max(kExactSecondsPerPeriod, kDenseSecondsPerCubedRobotPeriod * n * n * n)
      : ring ? std::max(kExactSecondsPerPeriod, kCirculantSecondsPerRobotPeriod * n *
                                                    (components / 5.0) * (components / 5.0))
             : kExactSecondsPerPeriod;
  e.seconds = (sampled ? p * c.runs * n * periods * kTableSecondsPerRobotPeriod : 0) +
              (exact ? p * periods * exact_per_period : 0);
  // Per sampled run: AUC, energy, flags; per point: its row; the dense moments: a few 2N x 2N.
  e.bytes =
      (sampled ? p * c.runs * 3 * 8 : 0) + p * 1024 + (exact && dense ? 8 * 4 * n * n * 8 : 0);
  e.what = sampled ? fmt::format("{} points x {} runs x {} robots x {:.3g} periods", points, c.runs,
                                 c.consensus.robots, periods)
                   : fmt::format("{} exact points x {:.3g} periods{}", points, periods,
                                 dense  ? fmt::format(" x {} robots cubed (dense graph)", n)
                                 : ring ? fmt::format(" x {} robots (ring)", n)
                                        : "");
  e.field = sampled ? "--runs" : (dense || ring) ? "--robots" : "the table's points";
  return e;
}

core::WorkEstimate EstimateRender(std::size_t frames, int robots, int width, int height) {
  core::WorkEstimate e;
  const double f = static_cast<double>(frames);
  e.seconds = f * width * height * kRenderSecondsPerPixel;
  e.bytes = f * robots * kFrameBytesPerRobot + 8.0 * width * height;
  e.what = fmt::format("{} frames of {}x{}", frames, width, height);
  e.field = "--fps or --size";
  return e;
}

core::WorkEstimate EstimateStability(const control::StabilityConfig& c) {
  const double delays = static_cast<double>(c.period_ns) /
                            static_cast<double>(network::SlotLengthNs(std::clamp(c.mu, 0, 6))) +
                        1;
  core::WorkEstimate e;
  e.seconds = static_cast<double>(c.gains.size()) * delays * 52 * kStabilitySecondsPerRadius;
  e.bytes = static_cast<double>(c.gains.size()) * delays * 64;
  e.what = fmt::format("{} gains x {:.3g} delays", c.gains.size(), delays);
  e.field = "--gains, --period or --mu";
  return e;
}

}  // namespace qocsim::sim
