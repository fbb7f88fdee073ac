#pragma once
// A scene compiled once into its immutable model (Config -> Model): the checked cell, slot grid,
// backhaul law and compiled QoC table, the initial layout, the slot plan and the closed-loop
// set-up. Each command stops at the stage it needs; nothing is built twice. Errors found while
// compiling name the scene key that has to change, with its file:line.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "control/qoc_table.h"
#include "scheduler/slot_problem.h"
#include "sim/closed_loop.h"
#include "sim/scenario.h"
#include "sim/scene.h"

namespace qocsim::sim {

enum class Stage {
  kModel,  // every check: cell, grid, physics step, backhaul law, controller, layout
  kPlan,   // + the QoC table computed and the slot plan solved
  kLoop,   // + the closed-loop set-up of every robot
};

struct Experiment {
  SceneConfig scene;
  Stage stage = Stage::kModel;        // compiled up to here
  ScenarioModel model;                // cell, grid, backhaul law, compiled table
  std::vector<core::Point2> initial;  // controlled points at t = 0
  std::vector<double> yaw;            // headings at t = 0
  std::vector<core::Point2> offsets;  // formation slots, assigned by bearing (empty: rendezvous)
  control::QocTable table;
  scheduler::SlotProblem problem;
  scheduler::SlotPlan plan;
  std::vector<double> link_success;  // per robot, from its SINR (1 without), on top of q_ul, q_dl
  ClosedLoopSetup loop;
};

core::Result<Experiment> CompileExperiment(const SceneConfig& scene, Stage stage = Stage::kLoop,
                                           const control::ProgressFn& table_progress = {});
// Compiles an experiment further, from its stage on (a command checks everything, prepares its
// outputs, then does the work).
core::Status CompileTo(Experiment& experiment, Stage stage,
                       const control::ProgressFn& table_progress = {});

// The QoC table of a scene alone (`qocsim table --scene`), compiled: its scenario's table, D_back
// confined to [0, tau] as every table's.
core::Result<control::QocTableModel> SceneTableModel(const SceneConfig& scene);

// The same compiled experiment (its table and slot plan) with the headings, initial layout and
// formation offsets that `seed` draws: the ablation's and validity map's seed k varies the
// layout as well as the packets.
core::Result<Experiment> WithLayoutOf(const Experiment& experiment, std::uint64_t seed);

// The closed loop of a compiled experiment with `model` and `seed` (the loop draws from (seed,
// RUN)); `frame_interval_ns` > 0 records frames. `before_period` as in ClosedLoopSetup.
core::Result<ClosedLoopResult> RunExperiment(const Experiment& experiment, RobotModel model,
                                             std::uint64_t seed, core::TimeNs frame_interval_ns = 0,
                                             bool perfect_network = false,
                                             std::function<void()> before_period = {});

// A scene's run as `qocsim run`, Python's run and a sweep item make it: its closed loop with the
// scene's model and seed and, when `twin`, the same physics and seed with a perfect network (no
// delay, no loss), whose fleet AUC gives Q_net. Frames are recorded for the first only.
struct SceneRun {
  ClosedLoopResult result;
  std::optional<ClosedLoopResult> perfect_twin;
  const ClosedLoopResult* twin() const { return perfect_twin ? &*perfect_twin : nullptr; }
};
core::Result<SceneRun> RunSceneWithTwin(const Experiment& experiment, bool twin,
                                        core::TimeNs frame_interval_ns = 0,
                                        const std::function<void()>& before_period = {},
                                        const std::function<void()>& before_twin = {});

}  // namespace qocsim::sim
