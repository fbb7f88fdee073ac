#include "sim/resources.h"

#include <fmt/format.h>

namespace qocsim::sim {
namespace {

// Costs per unit of work, measured on the reference machine (docs/performance.md), rounded up.
constexpr double kLoopSecondsPerRobotPeriod = 250e-9;  // ideal robots, the period's stages
double BodySecondsPerStep(RobotModel m) {  // one body, one physics step
  switch (m) {
    case RobotModel::kIdeal:
    case RobotModel::kLimited: return 0;
    case RobotModel::kRigid: return 1.5e-6;
    case RobotModel::kTyre: return 1.5e-6;
    case RobotModel::kWheeled: return 7e-6;
  }
  return 7e-6;
}
constexpr double kTableSecondsPerRobotPeriod = 4e-9;  // Monte-Carlo, 8 lanes
constexpr double kExactSecondsPerPeriod = 2e-7;  // the reduced recursion, per point
constexpr double kCurveBytesPerRobotPeriod = 8;       // |delta_i| per sample
// A frame held per robot (point, yaw, loss flag) and its trajectory.csv and recording text.
constexpr double kFrameBytesPerRobot = 25 + 80;
constexpr double kRenderSecondsPerPixel = 250e-9;  // OSMesa, software

}  // namespace

core::WorkEstimate EstimateClosedLoops(const SceneConfig& scene, std::size_t runs,
                                       core::TimeNs frame_interval_ns) {
  const double n = scene.robots_count(), horizon = static_cast<double>(scene.horizon_ns());
  const double periods = horizon / static_cast<double>(scene.period_ns()) + 1;
  const double steps = horizon / static_cast<double>(scene.physics_dt_ns);
  const double frames =
      frame_interval_ns > 0 ? horizon / static_cast<double>(frame_interval_ns) + 1 : 0;
  core::WorkEstimate e;
  const double per_run = n * periods * kLoopSecondsPerRobotPeriod +
                         n * steps * BodySecondsPerStep(scene.robots.model);
  e.seconds = static_cast<double>(runs) * per_run;
  // The curves of every run are held until the run's statistics are taken; one run's frames.
  e.bytes = 2 * n * periods * kCurveBytesPerRobotPeriod + n * frames * kFrameBytesPerRobot;
  e.what = fmt::format("{} robots x {:.3g} periods x {} run(s){}", scene.robots_count(), periods,
                       runs, frames > 0 ? fmt::format(" and {:.3g} frames", frames) : "");
  e.field = "simulation.horizon";
  return e;
}

core::WorkEstimate EstimateTable(const control::QocTableConfig& c, std::size_t points) {
  const double n = c.consensus.robots, p = static_cast<double>(points);
  const double periods =
      static_cast<double>(c.consensus.horizon_ns) / static_cast<double>(c.consensus.period_ns) + 1;
  core::WorkEstimate e;
  const auto method = control::ResolveTableMethod(c);
  const bool sampled = !(method.ok() && *method == control::TableMethod::kExact);
  const bool exact = !sampled || (method.ok() && *method == control::TableMethod::kBoth);
  e.seconds = (sampled ? p * c.runs * n * periods * kTableSecondsPerRobotPeriod : 0) +
              (exact ? p * periods * kExactSecondsPerPeriod : 0);
  // Per sampled run: AUC, energy, flags; per point: its row.
  e.bytes = (sampled ? p * c.runs * 3 * 8 : 0) + p * 1024;
  e.what = sampled ? fmt::format("{} points x {} runs x {} robots x {:.3g} periods", points,
                                 c.runs, c.consensus.robots, periods)
                   : fmt::format("{} exact points x {:.3g} periods", points, periods);
  e.field = sampled ? "--runs" : "the table's points";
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

}  // namespace qocsim::sim
