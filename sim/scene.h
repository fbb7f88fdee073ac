#pragma once
// Scene files (YAML): a whole experiment in one place. Documented in docs/scenes.md. Loading is
// the single place a scene is validated: an unknown key or a bad value is an error naming the
// field with file:line.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "control/consensus.h"
#include "core/enum_names.h"
#include "core/input_file.h"
#include "core/result.h"
#include "network/delay_law.h"
#include "network/dimensioning.h"
#include "scheduler/solvers.h"
#include "sim/closed_loop.h"
#include "sim/scenario.h"

namespace qocsim::sim {

enum class Layout { kUniform, kGrid, kCsv, kSlots };
inline constexpr core::EnumName<Layout> kLayoutNames[] = {{Layout::kUniform, "uniform"},
                                                          {Layout::kGrid, "grid"},
                                                          {Layout::kCsv, "csv"},
                                                          {Layout::kSlots, "slots"}};
enum class Formation { kNone, kCircle, kGrid, kCsv };
inline constexpr core::EnumName<Formation> kFormationNames[] = {{Formation::kNone, "none"},
                                                                {Formation::kCircle, "circle"},
                                                                {Formation::kGrid, "grid"},
                                                                {Formation::kCsv, "csv"}};
// How robots get their formation slots: by bearing around the centroid, by the assignment of
// least summed squared distance (straight paths to the slots then never cross), or robot i to
// slot i (csv slots, e.g. a crossing).
enum class Assignment { kBearing, kOptimal, kGiven };
inline constexpr core::EnumName<Assignment> kAssignmentNames[] = {{Assignment::kBearing, "bearing"},
                                                                  {Assignment::kOptimal, "optimal"},
                                                                  {Assignment::kGiven, "given"}};

// The fleet: its size is the scenario's (scenario.cell.robots), everything else is here.
struct RobotsConfig {
  Layout layout = Layout::kUniform;
  double square = 20.0;  // uniform: side of the square [m]
  double spacing = 2.0;  // grid layout spacing [m]
  std::string csv;       // csv layout: x,y per line [m]
  double jitter = 0.02;  // slots layout: each robot up to this far from its slot, per axis [m]
  RobotModel model = RobotModel::kIdeal;
  agv::AgvParams agv;           // limits, look-ahead, body, friction, contacts
  agv::SafetyParams safety;     // the on-board safety layer (physics models)
  double clearance = 0.2;       // physical models: least gap between two bodies at t = 0 [m]
  std::vector<double> sinr_db;  // one value for all, or one per robot; empty: use network.mcs
};

// How the radio loses packets in the closed loop (docs/model.md §4c): independently at q_ul,
// q_dl (the QoC table's assumption), or in bursts with the same long-run rates.
enum class LossModel { kBernoulli, kGilbertElliott };
inline constexpr core::EnumName<LossModel> kLossModelNames[] = {
    {LossModel::kBernoulli, "bernoulli"}, {LossModel::kGilbertElliott, "gilbert_elliott"}};
struct LossConfig {
  LossModel model = LossModel::kBernoulli;
  double mean_burst = 4.0;  // gilbert_elliott: mean length of a loss burst [periods]
};

struct FormationConfig {
  Formation shape = Formation::kNone;
  double radius = 0.0;   // circle radius [m]; 0: sized for the robots to fit
  double spacing = 1.5;  // grid spacing [m]
  std::string csv;       // csv slots: x,y per line around the origin [m]
  Assignment assignment = Assignment::kOptimal;
};

// A whole experiment. Each quantity has one home: N is scenario.cell.robots, tau
// scenario.cell.grid.period_ns, T scenario.table.consensus.horizon_ns (the closed loop's and the
// table's), the seed scenario.table.seed.
struct SceneConfig {
  SceneConfig() { scenario.table.runs = 300; }  // a scene's plan needs a smaller table

  std::string source;  // the file it was read from
  // Where each key was given ("file:line" or "--set key"), for errors found after reading.
  std::map<std::string, core::Where> locations;
  RobotsConfig robots;
  FormationConfig formation;
  LossConfig loss;          // the closed loop's radio losses
  ScenarioConfig scenario;  // cell, controller, links, backhaul, rule, scheme, split, table
  scheduler::SolveOptions solve;
  core::TimeNs physics_dt_ns = core::kNsPerMs;  // a divisor or multiple of the slot
  bool per_robot_curves = false;

  int robots_count() const { return scenario.cell.robots; }
  core::TimeNs period_ns() const { return scenario.cell.grid.period_ns; }
  core::TimeNs horizon_ns() const { return scenario.table.consensus.horizon_ns; }
  std::uint64_t seed() const { return scenario.table.seed; }
  // The location of `field` (a dotted key): its own, its section's, or the file.
  core::Where Where(const std::string& field) const;
  // An error at `field`: "field: problem", located.
  core::Error Fail(const std::string& field, const std::string& problem) const;
};

// Reads a scene; `overrides` are "dotted.key=value" pairs applied on top (--set).
// A scene file's size cap, checked before parsing: yaml-cpp holds ~90x a file's size, so a 1 MiB
// scene (an SINR list for 10^5 robots) costs ~100 MB, a 15 MiB one 1.3 GB before any check.
inline constexpr std::uintmax_t kMaxSceneBytes = core::kMiB;

core::Result<SceneConfig> LoadScene(const std::string& path,
                                    const std::vector<std::string>& overrides = {});
// The scene with every value resolved, as YAML that LoadScene reads back to the same config.
std::string SceneToYaml(const SceneConfig& scene);
// Every scene key with its default and meaning, one per line: key<TAB>default<TAB>meaning.
std::string SceneKeys();
// The JSON Schema (draft 2020-12) of the scene format, from the same field list: for editors
// (yaml-language-server) and CI; `qocsim validate` remains the full check.
std::string SceneSchema();
// The keys whose value differs from the default, in field order.
std::vector<std::string> KeysChangedFromDefaults(const SceneConfig& scene);

}  // namespace qocsim::sim
