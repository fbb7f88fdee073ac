#pragma once
// What the commands' work costs, estimated from their parameters before any of it is done
// (core/resources.h). Every command that can be asked for unbounded work has its estimate here:
// closed loops (run, compare, ablation, validity), QoC tables (complete graph: the reduced
// recursion or Monte-Carlo; other graphs: the dense recursion, N^3 per period), the paper's
// evaluation, the stability map and a sweep's items; the studies' own (ablation, validity,
// paper) beside each study, from these. The costs per unit are measured on the
// reference machine (docs/performance.md, "Resource estimates"); a test runs the shipped scenes
// and commands at a few sizes and checks the measured peak RSS against these.
#include <cstddef>

#include "control/qoc_table.h"
#include "control/stability.h"
#include "core/resources.h"
#include "sim/scene.h"

namespace qocsim::sim {

// `runs` closed loops of the scene with `model` (a run and its perfect-network twin: 2), the
// first recording frames every `frame_interval_ns` (0: none); `held` runs keep their curves
// until the end (a study's statistics), the rest are dropped as they finish.
core::WorkEstimate EstimateClosedLoops(const SceneConfig& scene, RobotModel model, std::size_t runs,
                                       core::TimeNs frame_interval_ns, std::size_t held = 0);
// The same with the scene's own model, every run held (run, compare).
core::WorkEstimate EstimateClosedLoops(const SceneConfig& scene, std::size_t runs,
                                       core::TimeNs frame_interval_ns);
// qocsim run (and a panel of compare, Python's run): the scene compiled (EstimateCompile), then
// `runs` closed loops with its model, every run held.
core::WorkEstimate EstimateRun(const SceneConfig& scene, std::size_t runs,
                               core::TimeNs frame_interval_ns);
// Compiling the scene's experiment: the QoC table behind its plan (a point per slot pair) and
// the plan's solve (none for a measured link).
core::WorkEstimate EstimateCompile(const SceneConfig& scene);
// A QoC table of `points` points.
core::WorkEstimate EstimateTable(const control::QocTableConfig& config, std::size_t points);
// Drawing `frames` frames of `robots` AGVs at width x height.
core::WorkEstimate EstimateRender(std::size_t frames, int robots, int width, int height);
// `runs` Monte-Carlo kernel runs (the plan evaluation's, 8 lanes) of `robots` over `periods`.
double SampledRunSeconds(int robots, double periods, double runs);
// Points of the grid curve behind a plan: one per (d_e2e, d_alloc) pair, at most slots^2 / 2.
std::size_t GridPoints(core::TimeNs period_ns, int mu);
// qocsim stability: a bisection per (gain, delay).
core::WorkEstimate EstimateStability(const control::StabilityConfig& config);

}  // namespace qocsim::sim
