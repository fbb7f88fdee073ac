#include "sim/scene.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <type_traits>

#include "core/fields.h"
#include "core/input_file.h"
#include "core/units.h"

namespace qocsim::sim {
namespace {

using core::AtFile;
using core::AtFlag;
using core::BadInput;
using core::Status;
namespace f = core::fields;

// Scheme numbers 1..4.
f::Kind<scheduler::Scheme> SchemeKind() {
  return {[](const std::string& v) -> core::Result<scheduler::Scheme> {
            auto n = f::ParseWhole(v);
            if (!n.ok()) return n.error();
            if (*n < 1 || *n > 4) return BadInput(fmt::format("must be 1..4, got {}", v));
            return scheduler::ParseScheme(static_cast<int>(*n));
          },
          [](const scheduler::Scheme& v) { return std::to_string(static_cast<int>(v)); }, false, "",
          "{\"type\": \"integer\", \"minimum\": 1, \"maximum\": 4}"};
}

// robots.safety: the on-board safety layer (agv/safety.h; docs/model.md §9b).
template <typename A>
void SafetyFields(A& a, agv::SafetyParams& p) {
  a.Field("mode", p.mode, f::Choice(agv::kSafetyModeNames, "safety mode"),
          "off | fields (laser-scanner protective and warning fields) | barrier (a safety filter "
          "on the controlled point); physics models only");
  a.Field("sensor_range", p.sensor_range, f::Real(0.1, 1e3),
          "neighbours sensed within this distance of the body centre [m]");
  a.Field("scan_period", p.scan_period, f::Real(1e-4, 10), "sensing period [s]");
  a.Field("reaction_time", p.reaction_time, f::Real(0.0, 10),
          "fields: from a scan to the drive's reaction [s]");
  a.Field("margin", p.margin, f::Real(0.0, 10),
          "protective field beyond the stopping distance; the barrier's extra gap [m]");
  a.Field("warning_extra", p.warning_extra, f::Real(0.0, 100),
          "fields: warning field beyond the protective one [m]");
  a.Field("slow_speed", p.slow_speed, f::Real(1e-3, 100),
          "fields: speed in a warning field and at restart [m/s]");
  a.Field("dwell", p.dwell, f::Real(0.0, 100),
          "fields: protective field clear this long before a restart [s]");
  a.Field("barrier_gain", p.barrier_gain, f::Real(1e-3, 1e3),
          "barrier: gain of the barrier condition [1/s]");
  a.Field("deadlock_time", p.deadlock_time, f::Real(0.01, 1e3),
          "held this long while commanded to move: deadlocked [s]");
  a.Field("detour_angle", p.detour_angle, f::Real(0.0, 3.0),
          "deadlock resolution: clockwise turn of the command [rad]");
  a.Field("detour_time", p.detour_time, f::Real(0.0, 1e3), "deadlock resolution: its duration [s]");
}

// The scene's field list: its sections, each made of the library's own field lists plus the
// keys that only a scene has. Every archive (the YAML reader, the YAML writer, the key lister)
// visits it; defaults are the config structs' own.
template <typename A>
void SceneFields(A& a, SceneConfig& s) {
  a.Section("robots", [&] {
    RobotsConfig& r = s.robots;
    network::FleetSizeField(a, s.scenario.cell.robots, "count");
    a.Field("layout", r.layout, f::Choice(kLayoutNames, "layout"),
            "uniform (in a square), grid (spacing apart), csv (file csv, lines x,y) or slots "
            "(at the formation's slots, jitter off)");
    a.Field("square", r.square, f::Real(1e-3, control::kMaxSquareSide),
            "uniform layout: side of the square [m]");
    a.Field("spacing", r.spacing, f::Real(1e-3, 1e300), "grid layout: spacing [m]");
    a.Field("csv", r.csv, f::Path(), "csv layout: file of x,y lines [m], relative to the scene");
    a.Field("jitter", r.jitter, f::Real(0.0, 1e3),
            "slots layout: largest offset from the slot per axis [m] (uniform)");
    a.Field("model", r.model, f::Choice(kModelNames, "robot model"),
            "ideal | limited | rigid | wheeled | tyre");
    a.Field("v_max", r.agv.v_max, f::Real(1e-6, 1e300), "speed limit [m/s]");
    a.Field("a_max", r.agv.a_max, f::Real(1e-6, 1e300), "acceleration limit [m/s^2]");
    a.Field("omega_max", r.agv.omega_max, f::Real(1e-6, 1e300), "yaw-rate limit [rad/s]");
    a.Field("lateral_accel", r.agv.lateral_accel, f::Real(0.0, 1e300),
            "lateral acceleration limit |v omega| of the shaped command [m/s^2]; 0: a_max");
    a.Field("rest_speed", r.agv.rest_speed, f::Real(0.0, 1e300),
            "commands slower than this bring the robot to rest [m/s]");
    a.Field("lookahead", r.agv.lookahead, f::Real(1e-3, 1e300),
            "controlled point ahead of the axle [m]");
    a.Field("length", r.agv.length, f::Real(0.05, 10), "body length [m]");
    a.Field("width", r.agv.width, f::Real(0.05, 10), "body width [m]");
    a.Field("height", r.agv.height, f::Real(0.05, 10), "body height [m]");
    a.Field("mass", r.agv.mass, f::Real(0.1, 1e300), "body mass [kg]");
    a.Field("friction", r.agv.friction, f::Real(0.0, 5.0), "tyre-floor friction coefficient");
    a.Field("collisions", r.agv.collisions, f::Bool(), "robot-robot contacts (physics models)");
    a.Field("clearance", r.clearance, f::Real(0.0, 10.0),
            "physical models: least gap between two bodies at t = 0 and at formation slots [m]");
    a.List("sinr_db", r.sinr_db, f::Real(-1e300, 1e300),
           "SINR [dB], one value or one per robot: per-robot MCS, PRBs and q");
    a.Section("safety", [&] { SafetyFields(a, r.safety); });
  });
  a.Section("formation", [&] {
    FormationConfig& c = s.formation;
    a.Field("shape", c.shape, f::Choice(kFormationNames, "formation"),
            "none (rendezvous) | circle | grid | csv (file csv)");
    a.Field("radius", c.radius, f::Real(0.0, 1e300), "circle radius [m] (0: sized to fit)");
    a.Field("spacing", c.spacing, f::Real(1e-3, 1e300), "grid spacing [m]");
    a.Field("csv", c.csv, f::Path(),
            "csv shape: file of x,y slot lines around the consensus point [m], relative to the "
            "scene");
    a.Field("assignment", c.assignment, f::Choice(kAssignmentNames, "assignment"),
            "robots to slots: optimal (least summed squared distance: straight paths do not "
            "cross) | bearing (k-th by bearing around the centroid) | given (robot i to slot i)");
  });
  ScenarioConfig& sc = s.scenario;
  a.Section("controller", [&] { control::ControllerFields(a, sc.table.consensus); });
  a.Section("network", [&] {
    network::CellFields(a, sc.cell);
    control::LinkReliabilityFields(a, sc.table.q_ul, sc.table.q_dl);
    a.Field("loss_model", s.loss.model, f::Choice(kLossModelNames, "loss model"),
            "the closed loop's radio losses: bernoulli (independent, as the QoC table assumes) | "
            "gilbert_elliott (bursts, the same long-run q_ul, q_dl)");
    a.Field("loss_burst", s.loss.mean_burst, f::Real(1.0, 1e9),
            "gilbert_elliott: mean length of a loss burst [periods]");
    a.Field("reliability_rule", sc.rule, f::Choice(scheduler::kRuleNames, "reliability rule"),
            "the backhaul deadline: alloc (d_alloc) | e2e (d_e2e)");
    a.Section("backhaul", [&] { network::Fields(a, sc.table.backhaul); });
    a.Field("link", sc.link, f::Choice(kLinkModelNames, "link model"),
            "slots (TDD grid and slot plan) | measured (UL, DL delays drawn per packet, no plan)");
    a.Section("uplink", [&] { network::Fields(a, sc.table.uplink); });
    a.Section("downlink", [&] { network::Fields(a, sc.table.downlink); });
    a.Field("trace", sc.trace, f::Path(),
            "replay this packet trace (qocsim run --trace) instead of drawing the packets");
  });
  a.Section("scheduler", [&] {
    a.Field("scheme", sc.scheme, SchemeKind(),
            "1 max QoC, 2 min delay, 3 max delay, 4 min delay with Q > 0");
    scheduler::Fields(a, s.solve);
    a.Field("table_runs", sc.table.runs, f::Int(2, 1'000'000'000),
            "Monte-Carlo runs per QoC-table point behind the plan");
    control::TableMethodFields(a, sc.table);
    SplitField(a, sc.split);
  });
  a.Section("simulation", [&] {
    control::HorizonField(a, sc.table.consensus.horizon_ns);
    a.Field("physics_dt", s.physics_dt_ns, f::Duration(),
            "physics step: divides or is a multiple of the slot, divides the period");
    a.Field("solver_iterations", s.robots.agv.solver_iterations, f::Int(1, 10'000),
            "Bullet's constraint-solver iterations per physics step (the wheeled model converges "
            "slowly: docs/model.md §9)");
    control::SeedField(a, sc.table.seed);
  });
  a.Section("outputs", [&] {
    a.Field("per_robot_curves", s.per_robot_curves, f::Bool(), "per-robot columns in curves.csv");
  });
}

// Reads the fields from the YAML tree, naming the key and its file:line in every error.
class YamlReader {
 public:
  YamlReader(const YAML::Node& root, std::string file, std::set<std::string> overridden)
      : file_(std::move(file)), overridden_(std::move(overridden)) {
    stack_.push_back({root, ""});
  }

  template <typename F>
  void Section(const char* key, F&& visit) {
    top().known.push_back(key);
    if (!status_.ok()) return;
    const std::string field = Join(key);
    YAML::Node node = top().node[key];
    if (node && !node.IsMap()) return Fail(node, field, "must be a mapping of keys to values");
    if (!node) node = YAML::Node(YAML::NodeType::Map);
    stack_.push_back({node, field});
    visit();
    CheckUnknownKeys();
    stack_.pop_back();
  }

  template <typename T>
  void Field(const char* key, T& into, const f::Kind<T>& kind, const char*) {
    top().known.push_back(key);
    if (!status_.ok()) return;
    const YAML::Node node = top().node[key];
    if (!node) return;
    const std::string field = Join(key);
    if (!node.IsScalar()) return Fail(node, field, "must be a single value");
    auto value = kind.parse(node.Scalar());
    if (!value.ok()) return Fail(node, field, value.error().message);
    into = *value;
    if constexpr (std::is_same_v<T, std::string>) {
      // A file named in the scene is relative to the scene; one given with --set, to the
      // working directory, as any command-line path.
      if (kind.path && !into.empty() && !std::filesystem::path(into).is_absolute()) {
        into = overridden_.count(field)
                   ? std::filesystem::absolute(into).string()
                   : (std::filesystem::path(file_).parent_path() / into).string();
      }
    }
  }

  // One value, or a sequence of them.
  template <typename T>
  void List(const char* key, std::vector<T>& into, const f::Kind<T>& kind, const char*) {
    top().known.push_back(key);
    if (!status_.ok()) return;
    const YAML::Node node = top().node[key];
    if (!node) return;
    const std::string field = Join(key);
    std::vector<YAML::Node> items;
    if (node.IsSequence()) {
      for (const auto& n : node) items.push_back(n);
    } else {
      items.push_back(node);
    }
    into.clear();
    for (const YAML::Node& n : items) {
      if (!n.IsScalar()) return Fail(n, field, "must be a value or a list of values");
      auto v = kind.parse(n.Scalar());
      if (!v.ok()) return Fail(n, field, v.error().message);
      into.push_back(*v);
    }
  }

  // The root's keys, once every section was visited.
  Status Finish() {
    if (status_.ok()) CheckUnknownKeys();
    return status_;
  }

  // Every key given (and every section), with its location.
  std::map<std::string, core::Where> TakeLocations() {
    for (const std::string& field : overridden_) marks_[field] = core::AtFlag("--set " + field);
    return std::move(marks_);
  }

 private:
  struct Level {
    YAML::Node node;
    std::string prefix;
    std::vector<std::string> known;
  };
  Level& top() { return stack_.back(); }
  std::string Join(const char* key) const {
    return stack_.back().prefix.empty() ? key : stack_.back().prefix + "." + key;
  }
  core::Where Mark(const YAML::Node& node, const std::string& field) const {
    if (overridden_.count(field)) return core::AtFlag("--set " + field);
    const YAML::Mark m = node.Mark();
    return core::AtFile(m.is_null() ? file_ : fmt::format("{}:{}", file_, m.line + 1));
  }
  // The first error wins: what is checked after it (unknown keys) must not replace it.
  void Fail(const YAML::Node& node, const std::string& field, const std::string& problem) {
    if (!status_.ok()) return;
    status_ = BadInput(fmt::format("{}: {}", field, problem), Mark(node, field));
  }
  void CheckUnknownKeys() {
    if (!status_.ok()) return;
    const Level& level = top();
    std::map<std::string, YAML::Node> seen;  // yaml-cpp keeps both of a repeated key
    for (const auto& kv : level.node) {
      if (!kv.first.IsScalar()) {
        return Fail(kv.first, level.prefix.empty() ? "scene" : level.prefix,
                    "keys must be plain names");
      }
      const std::string key = kv.first.Scalar();
      const std::string field = level.prefix.empty() ? key : level.prefix + "." + key;
      if (const auto [first, fresh] = seen.emplace(key, kv.first); !fresh) {
        return Fail(kv.first, field,
                    fmt::format("given twice (first at {})", Mark(first->second, field).text));
      }
      bool ok = false;
      std::string list;
      for (const std::string& k : level.known) {
        ok |= key == k;
        list += (list.empty() ? "" : ", ") + k;
      }
      if (!ok) return Fail(kv.first, field, fmt::format("unknown key (known here: {})", list));
      marks_[field] = Mark(kv.second, field);
    }
    if (!level.prefix.empty()) marks_.emplace(level.prefix, Mark(level.node, level.prefix));
  }

  std::string file_;
  std::set<std::string> overridden_;
  std::vector<Level> stack_;
  std::map<std::string, core::Where> marks_;  // field -> file:line (or --set field)
  Status status_ = core::Ok{};
};

// Writes the fields as YAML that YamlReader reads back to the same config.
class YamlWriter {
 public:
  template <typename F>
  void Section(const char* key, F&& visit) {
    out_ += fmt::format("{}{}:\n", Indent(), key);
    ++depth_;
    visit();
    --depth_;
  }
  template <typename T>
  void Field(const char* key, T& v, const f::Kind<T>& kind, const char*) {
    if constexpr (std::is_same_v<T, std::string>) {
      if (kind.path && v.empty()) return;  // no file
    }
    out_ += fmt::format("{}{}: {}\n", Indent(), key, kind.format(v));
  }
  template <typename T>
  void List(const char* key, std::vector<T>& v, const f::Kind<T>& kind, const char*) {
    if (v.empty()) return;
    std::string list;
    for (std::size_t i = 0; i < v.size(); ++i) list += (i ? ", " : "") + kind.format(v[i]);
    out_ += fmt::format("{}{}: [{}]\n", Indent(), key, list);
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string Indent() const { return std::string(2 * depth_, ' '); }
  std::string out_;
  int depth_ = 0;
};

// Lists every key with its default and meaning: key<TAB>default<TAB>meaning.
class KeyLister {
 public:
  template <typename F>
  void Section(const char* key, F&& visit) {
    prefix_ += std::string(key) + ".";
    visit();
    prefix_.resize(prefix_.size() - std::string(key).size() - 1);
  }
  template <typename T>
  void Field(const char* key, T& v, const f::Kind<T>& kind, const char* help) {
    const std::string text = kind.format(v);
    out_ += fmt::format("{}{}\t{}\t{}\n", prefix_, key, text.empty() ? "none" : text, help);
  }
  template <typename T>
  void List(const char* key, std::vector<T>& v, const f::Kind<T>& kind, const char* help) {
    std::string list;
    for (std::size_t i = 0; i < v.size(); ++i) list += (i ? "," : "") + kind.format(v[i]);
    out_ += fmt::format("{}{}\t{}\t{}\n", prefix_, key, list.empty() ? "none" : list, help);
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string prefix_;
  std::string out_;
};

// Applies "a.b.c=value" to the tree, creating maps on the way.
Status ApplyOverride(YAML::Node& root, const std::string& assignment,
                     std::set<std::string>& overridden) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    return BadInput(fmt::format("'{}' is not key=value", assignment), AtFlag("--set"));
  }
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  for (const std::string& part : parts) {
    if (part.empty())
      return BadInput(fmt::format("'{}' has an empty key", path), AtFlag("--set " + path));
  }
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (next && !next.IsMap()) {
      return BadInput(fmt::format("'{}' is not a section", parts[i]), AtFlag("--set " + path));
    }
    if (!next) chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
    chain.push_back(chain.back()[parts[i]]);
  }
  try {
    chain.back()[parts.back()] = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    return BadInput(fmt::format("cannot read '{}': {}", value, e.what()), AtFlag("--set " + path));
  }
  overridden.insert(path);
  return core::Ok{};
}

// The checks between keys that need no model (the models check the rest when compiled).
Status CheckScene(const SceneConfig& s) {
  const RobotsConfig& rc = s.robots;
  const int n = s.robots_count();
  if (!rc.sinr_db.empty() && rc.sinr_db.size() != 1 && static_cast<int>(rc.sinr_db.size()) != n) {
    return s.Fail("robots.sinr_db", fmt::format("give one value or one per robot ({}), got {}", n,
                                                rc.sinr_db.size()));
  }
  if (rc.layout == Layout::kCsv && rc.csv.empty()) {
    return s.Fail("robots.csv", "layout csv needs a file");
  }
  if (rc.layout != Layout::kCsv && !rc.csv.empty()) {  // it would be silently unused
    return s.Fail("robots.csv", "is read only by layout csv: set robots.layout: csv, or drop it");
  }
  if (s.formation.shape == Formation::kCsv && s.formation.csv.empty()) {
    return s.Fail("formation.csv", "shape csv needs a file");
  }
  if (s.formation.shape != Formation::kCsv && !s.formation.csv.empty()) {
    return s.Fail("formation.csv",
                  "is read only by shape csv: set formation.shape: csv, or drop it");
  }
  if (s.formation.assignment == Assignment::kGiven && s.formation.shape != Formation::kCsv) {
    return s.Fail("formation.assignment", "given needs slots of your own (formation.shape: csv)");
  }
  if (rc.model == RobotModel::kIdeal && rc.safety.mode != agv::SafetyMode::kOff) {
    return s.Fail("robots.safety.mode",
                  "the ideal model has no body to keep safe: use a physics model (robots.model)");
  }
  if (rc.layout == Layout::kSlots && s.formation.shape == Formation::kNone) {
    return s.Fail("robots.layout", "layout slots needs a formation (formation.shape)");
  }
  if (s.horizon_ns() <= 0) return s.Fail("simulation.horizon", "must be > 0");
  if (s.physics_dt_ns <= 0) return s.Fail("simulation.physics_dt", "must be > 0");
  return core::Ok{};
}

}  // namespace

core::Result<SceneConfig> LoadScene(const std::string& path,
                                    const std::vector<std::string>& overrides) {
  auto text = core::ReadYamlFile(path, kMaxSceneBytes, "scene file");
  if (!text.ok()) return text.error();
  YAML::Node root;
  try {
    root = YAML::Load(*text);
  } catch (const YAML::ParserException& e) {
    return BadInput(fmt::format("not valid YAML: {}", e.msg),
                    AtFile(fmt::format("{}:{}", path, e.mark.line + 1)));
  } catch (const YAML::Exception& e) {
    return BadInput(fmt::format("cannot read: {}", e.what()), AtFile(path));
  }
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) return BadInput("a scene is a mapping of sections", AtFile(path));
  std::set<std::string> overridden;
  for (const std::string& o : overrides) QOCSIM_TRY(ApplyOverride(root, o, overridden));
  SceneConfig scene;
  scene.source = path;
  YamlReader reader(root, path, overridden);
  SceneFields(reader, scene);
  QOCSIM_TRY(reader.Finish());
  scene.locations = reader.TakeLocations();
  QOCSIM_TRY(CheckScene(scene));
  return scene;
}

std::string SceneToYaml(const SceneConfig& scene) {
  SceneConfig copy = scene;
  YamlWriter writer;
  SceneFields(writer, copy);
  return fmt::format("# Resolved by qocsim {} from {}\n{}", QOCSIM_VERSION, scene.source,
                     writer.Take());
}

core::Where SceneConfig::Where(const std::string& field) const {
  for (std::string f = field;; f = f.substr(0, f.rfind('.'))) {  // the key, or its section
    if (const auto it = locations.find(f); it != locations.end()) return it->second;
    if (f.find('.') == std::string::npos) return core::AtFile(source);
  }
}

core::Error SceneConfig::Fail(const std::string& field, const std::string& problem) const {
  return BadInput(fmt::format("{}: {}", field, problem), Where(field));
}

// The JSON Schema of the scene format, from the field list: a section is an object that takes
// only its own keys; a field its kind's schema, its meaning and its default; a list one value or
// an array of them.
class SchemaWriter {
 public:
  SchemaWriter() { stack_.push_back(Object()); }
  template <typename F>
  void Section(const char* key, F&& visit) {
    stack_.push_back(Object());
    visit();
    nlohmann::ordered_json section = std::move(stack_.back());
    stack_.pop_back();
    stack_.back()["properties"][key] = std::move(section);
  }
  template <typename T>
  void Field(const char* key, T& v, const f::Kind<T>& kind, const char* help) {
    nlohmann::ordered_json p = nlohmann::ordered_json::parse(kind.schema);
    p["description"] = help;
    if (const std::string d = kind.format(v); !d.empty()) {
      const std::string type = p.value("type", "");  // the default in the value's own type
      if (type == "integer" || type == "number") {
        p["default"] = nlohmann::ordered_json::parse(d);
      } else if (type == "boolean") {
        p["default"] = d == "true";
      } else {
        p["default"] = d;
      }
    }
    stack_.back()["properties"][key] = std::move(p);
  }
  template <typename T>
  void List(const char* key, std::vector<T>&, const f::Kind<T>& kind, const char* help) {
    const nlohmann::ordered_json item = nlohmann::ordered_json::parse(kind.schema);
    stack_.back()["properties"][key] = {
        {"description", help},
        {"anyOf", nlohmann::ordered_json::array({item, {{"type", "array"}, {"items", item}}})}};
  }
  nlohmann::ordered_json Take() { return std::move(stack_.front()); }

 private:
  static nlohmann::ordered_json Object() {
    return {{"type", "object"},
            {"additionalProperties", false},
            {"properties", nlohmann::ordered_json::object()}};
  }
  std::vector<nlohmann::ordered_json> stack_;
};

std::string SceneSchema() {
  SceneConfig defaults;
  SchemaWriter writer;
  SceneFields(writer, defaults);
  nlohmann::ordered_json schema = {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"$id", "https://qocsim.invalid/scene.schema.json"},
      {"title", fmt::format("qocsim {} scene", QOCSIM_VERSION)},
      {"description", "A qocsim scene file (docs/scenes.md); qocsim validate checks the rest"}};
  schema.update(writer.Take());
  return schema.dump(2) + "\n";
}

std::string SceneKeys() {
  SceneConfig defaults;
  KeyLister lister;
  SceneFields(lister, defaults);
  return lister.Take();
}

std::vector<std::string> KeysChangedFromDefaults(const SceneConfig& scene) {
  SceneConfig copy = scene;
  KeyLister lister;
  SceneFields(lister, copy);
  std::istringstream given(lister.Take()), defaults(SceneKeys());
  std::vector<std::string> changed;
  for (std::string a, b; std::getline(given, a) && std::getline(defaults, b);) {
    const std::string key = a.substr(0, a.find('\t'));
    if (a != b) changed.push_back(key);
  }
  return changed;
}

}  // namespace qocsim::sim
