#pragma once
// A scene run end to end: layout, formation, cell dimensioning (per-robot SINR when given),
// QoC table, slot plan, then the closed loop with the scene's robot model.
#include <string>

#include "scheduler/slot_problem.h"
#include "sim/closed_loop.h"
#include "sim/scenario.h"
#include "sim/scene.h"

namespace qocsim::sim {

struct SceneRun {
  SceneConfig scene;
  Scenario scenario;  // table, problem
  scheduler::SlotPlan plan;
  ClosedLoopSetup setup;
};

// Everything up to the closed loop (no physics): the plan and the loop set-up.
core::Result<SceneRun> PrepareScene(const SceneConfig& scene);
// The closed loop of a prepared scene with `model` (the scene's unless overridden) and `seed`.
core::Result<ClosedLoopResult> RunPrepared(const SceneRun& prepared, RobotModel model,
                                           std::uint64_t seed);

}  // namespace qocsim::sim
