#pragma once
// Scene files (YAML): a whole experiment in one place. Documented in docs/scenes.md. Loading is
// the single place a scene is validated: an unknown key or a bad value is an error naming the
// field with file:line.
#include <cstdint>
#include <string>
#include <vector>

#include "control/consensus.h"
#include "core/result.h"
#include "network/delay_law.h"
#include "network/dimensioning.h"
#include "scheduler/solvers.h"
#include "sim/closed_loop.h"

namespace qocsim::sim {

enum class Layout { kUniform, kGrid, kCsv };
enum class Formation { kNone, kCircle, kGrid };

struct RobotsConfig {
  int count = 80;
  Layout layout = Layout::kUniform;
  double square = 20.0;  // uniform: side of the square [m]
  double spacing = 2.0;  // grid layout spacing [m]
  std::string csv;       // csv layout: x,y per line [m]
  RobotModel model = RobotModel::kIdeal;
  double v_max = 1.5;      // [m/s]
  double a_max = 1.0;      // [m/s^2]
  double omega_max = 2.0;  // [rad/s]
  double lookahead = 0.3;  // look-ahead distance ahead of the axle [m]
  double length = 0.89, width = 0.58, height = 0.35, mass = 67.0;  // MiR100-like body
  double friction = 0.8;        // tyre-floor friction coefficient
  bool collisions = true;       // robot-robot contacts (physics models)
  std::vector<double> sinr_db;  // one value for all, or one per robot; empty: use network.mcs
};

struct FormationConfig {
  Formation shape = Formation::kNone;
  double radius = 0.0;   // circle radius [m]; 0: sized for the robots to fit
  double spacing = 1.5;  // grid spacing [m]
};

struct SimulationConfig {
  core::TimeNs horizon_ns = 2 * core::kNsPerS;
  core::TimeNs physics_dt_ns = core::kNsPerMs;  // a divisor or multiple of the slot
  std::uint64_t seed = 1;
};

struct SchedulerConfig {
  scheduler::Scheme scheme = scheduler::Scheme::kMaxQoc;
  scheduler::SolveOptions solve;
  int table_runs = 300;  // Monte-Carlo runs per QoC-table point behind the plan
  bool allow_split = true;
};

struct SceneConfig {
  std::string source;  // the file it was read from
  RobotsConfig robots;
  FormationConfig formation;
  control::ConsensusConfig
      controller;                    // kappa, topology, on_loss (robots/period/horizon filled in)
  network::DimensioningConfig cell;  // bandwidth, mu, period, pattern, MCS, payload, method
  double q_ul = 0.99, q_dl = 0.99;
  scheduler::ReliabilityRule rule = scheduler::ReliabilityRule::kAlloc;
  network::DelayLawConfig backhaul;
  SchedulerConfig scheduler;
  SimulationConfig simulation;
  bool per_robot_curves = false;
};

// Reads a scene; `overrides` are "dotted.key=value" pairs applied on top (--set).
core::Result<SceneConfig> LoadScene(const std::string& path,
                                    const std::vector<std::string>& overrides = {});
// The scene with every value resolved, as YAML that LoadScene reads back to the same config.
std::string SceneToYaml(const SceneConfig& scene);
// Every scene key with its default and meaning, one per line: key<TAB>default<TAB>meaning.
std::string SceneKeys();

}  // namespace qocsim::sim
