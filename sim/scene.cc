#include "sim/scene.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/units.h"

namespace qocsim::sim {
namespace {

using core::BadInput;
using core::Status;

// Reads typed fields from the YAML tree, naming the field and its file:line in every error.
class Reader {
 public:
  Reader(std::string file, std::set<std::string> overridden)
      : file_(std::move(file)), overridden_(std::move(overridden)) {}

  std::string Where(const YAML::Node& node, const std::string& field) const {
    if (overridden_.count(field)) return "--set " + field;
    const YAML::Mark m = node.Mark();
    return m.is_null() ? file_ : fmt::format("{}:{}", file_, m.line + 1);
  }

  core::Error Fail(const YAML::Node& node, const std::string& field,
                   const std::string& problem) const {
    return BadInput(fmt::format("{}: {}", field, problem), Where(node, field));
  }

  // The map at `key` (absent: an empty node), checked to be a map with only known keys.
  core::Result<YAML::Node> Section(const YAML::Node& parent, const std::string& prefix,
                                   const std::string& key,
                                   std::initializer_list<const char*> known) const {
    const std::string field = prefix.empty() ? key : prefix + "." + key;
    YAML::Node node = parent[key];
    if (!node) return YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap()) return Fail(node, field, "must be a mapping of keys to values");
    QOCSIM_TRY(CheckKeys(node, field, known));
    return node;
  }

  Status CheckKeys(const YAML::Node& map, const std::string& prefix,
                   std::initializer_list<const char*> known) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      bool ok = false;
      std::string list;
      for (const char* k : known) {
        ok |= key == k;
        list += (list.empty() ? "" : ", ") + std::string(k);
      }
      if (!ok) {
        const std::string field = prefix.empty() ? key : prefix + "." + key;
        return Fail(kv.first, field, fmt::format("unknown key (known here: {})", list));
      }
    }
    return core::Ok{};
  }

  template <typename T, typename Parse>
  Status Field(const YAML::Node& map, const std::string& prefix, const char* key, T& into,
               Parse parse) const {
    const YAML::Node node = map[key];
    if (!node) return core::Ok{};
    const std::string field = prefix + "." + key;
    if (!node.IsScalar()) return Fail(node, field, "must be a single value");
    auto value = parse(node.Scalar());
    if (!value.ok()) return Fail(node, field, value.error().message);
    into = *value;
    return core::Ok{};
  }

  Status Int(const YAML::Node& map, const std::string& prefix, const char* key, int& into,
             int min) const {
    QOCSIM_TRY(Field(map, prefix, key, into, [](const std::string& s) -> core::Result<int> {
      std::size_t used = 0;
      try {
        const long v = std::stol(s, &used);
        if (used == s.size()) return static_cast<int>(v);
      } catch (...) {
      }
      return BadInput(fmt::format("expected a whole number, got '{}'", s));
    }));
    if (map[key] && into < min) {
      return Fail(map[key], prefix + "." + key, fmt::format("must be >= {}, got {}", min, into));
    }
    return core::Ok{};
  }

  Status Double(const YAML::Node& map, const std::string& prefix, const char* key, double& into,
                double min, double max = 1e300) const {
    QOCSIM_TRY(Field(map, prefix, key, into, [](const std::string& s) -> core::Result<double> {
      std::size_t used = 0;
      try {
        const double v = std::stod(s, &used);
        if (used == s.size() && std::isfinite(v)) return v;
      } catch (...) {
      }
      return BadInput(fmt::format("expected a number, got '{}'", s));
    }));
    if (map[key] && !(into >= min && into <= max)) {
      return Fail(map[key], prefix + "." + key,
                  fmt::format("must be in [{}, {}], got {}", min, max, into));
    }
    return core::Ok{};
  }

  Status Bool(const YAML::Node& map, const std::string& prefix, const char* key, bool& into) const {
    return Field(map, prefix, key, into, [](const std::string& s) -> core::Result<bool> {
      if (s == "true") return true;
      if (s == "false") return false;
      return BadInput(fmt::format("expected true or false, got '{}'", s));
    });
  }

  Status String(const YAML::Node& map, const std::string& prefix, const char* key,
                std::string& into) const {
    return Field(map, prefix, key, into,
                 [](const std::string& s) -> core::Result<std::string> { return s; });
  }

  Status Duration(const YAML::Node& map, const std::string& prefix, const char* key,
                  core::TimeNs& into) const {
    return Field(map, prefix, key, into,
                 [](const std::string& s) { return core::ParseDuration(s); });
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::set<std::string> overridden_;
};

template <typename E>
core::Result<E> Choice(const std::string& s,
                       std::initializer_list<std::pair<const char*, E>> options) {
  std::string list;
  for (const auto& [name, value] : options) {
    if (s == name) return value;
    list += (list.empty() ? "" : ", ") + std::string(name);
  }
  return BadInput(fmt::format("'{}' is not one of: {}", s, list));
}

// Applies "a.b.c=value" to the tree, creating maps on the way.
Status ApplyOverride(YAML::Node& root, const std::string& assignment,
                     std::set<std::string>& overridden) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    return BadInput(fmt::format("'{}' is not key=value", assignment), "--set");
  }
  const std::string path = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (next && !next.IsMap()) {
      return BadInput(fmt::format("'{}' is not a section", parts[i]), "--set " + path);
    }
    if (!next) chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
    chain.push_back(chain.back()[parts[i]]);
  }
  try {
    chain.back()[parts.back()] = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    return BadInput(fmt::format("cannot read '{}': {}", value, e.what()), "--set " + path);
  }
  overridden.insert(path);
  return core::Ok{};
}

Status ReadScene(const Reader& r, const YAML::Node& root, SceneConfig& s) {
  if (!root.IsMap()) return BadInput("a scene is a mapping of sections", r.file());
  QOCSIM_TRY(r.CheckKeys(
      root, "",
      {"robots", "formation", "controller", "network", "scheduler", "simulation", "outputs"}));
  // robots
  auto robots = r.Section(
      root, "", "robots",
      {"count", "layout", "square", "spacing", "csv", "model", "v_max", "a_max", "omega_max",
       "lookahead", "length", "width", "height", "mass", "friction", "collisions", "sinr_db"});
  if (!robots.ok()) return robots.error();
  RobotsConfig& rc = s.robots;
  QOCSIM_TRY(r.Int(*robots, "robots", "count", rc.count, 2));
  QOCSIM_TRY(r.Field(*robots, "robots", "layout", rc.layout, [](const std::string& v) {
    return Choice<Layout>(
        v, {{"uniform", Layout::kUniform}, {"grid", Layout::kGrid}, {"csv", Layout::kCsv}});
  }));
  QOCSIM_TRY(r.Double(*robots, "robots", "square", rc.square, 1e-3));
  QOCSIM_TRY(r.Double(*robots, "robots", "spacing", rc.spacing, 1e-3));
  QOCSIM_TRY(r.String(*robots, "robots", "csv", rc.csv));
  QOCSIM_TRY(r.Field(*robots, "robots", "model", rc.model, [](const std::string& v) {
    return ParseRobotModel(v);
  }));
  QOCSIM_TRY(r.Double(*robots, "robots", "v_max", rc.v_max, 1e-6));
  QOCSIM_TRY(r.Double(*robots, "robots", "a_max", rc.a_max, 1e-6));
  QOCSIM_TRY(r.Double(*robots, "robots", "omega_max", rc.omega_max, 1e-6));
  QOCSIM_TRY(r.Double(*robots, "robots", "lookahead", rc.lookahead, 1e-3));
  QOCSIM_TRY(r.Double(*robots, "robots", "length", rc.length, 0.05, 10));
  QOCSIM_TRY(r.Double(*robots, "robots", "width", rc.width, 0.05, 10));
  QOCSIM_TRY(r.Double(*robots, "robots", "height", rc.height, 0.05, 10));
  QOCSIM_TRY(r.Double(*robots, "robots", "mass", rc.mass, 0.1));
  QOCSIM_TRY(r.Double(*robots, "robots", "friction", rc.friction, 0.0, 5.0));
  QOCSIM_TRY(r.Bool(*robots, "robots", "collisions", rc.collisions));
  if (const YAML::Node sinr = (*robots)["sinr_db"]) {
    const auto read = [&](const YAML::Node& n) -> Status {
      try {
        rc.sinr_db.push_back(n.as<double>());
        return core::Ok{};
      } catch (const YAML::Exception&) {
        return r.Fail(n, "robots.sinr_db", fmt::format("expected a number, got '{}'", n.Scalar()));
      }
    };
    if (sinr.IsSequence()) {
      for (const auto& n : sinr) QOCSIM_TRY(read(n));
    } else {
      QOCSIM_TRY(read(sinr));
    }
    if (rc.sinr_db.size() != 1 && static_cast<int>(rc.sinr_db.size()) != rc.count) {
      return r.Fail(
          sinr, "robots.sinr_db",
          fmt::format("give one value or one per robot ({}), got {}", rc.count, rc.sinr_db.size()));
    }
  }
  if (rc.layout == Layout::kCsv && rc.csv.empty()) {
    return r.Fail(*robots, "robots.csv", "layout csv needs a file");
  }
  if (!rc.csv.empty() && !std::filesystem::path(rc.csv).is_absolute()) {
    rc.csv = (std::filesystem::path(r.file()).parent_path() / rc.csv).string();
  }
  // formation
  auto formation = r.Section(root, "", "formation", {"shape", "radius", "spacing"});
  if (!formation.ok()) return formation.error();
  QOCSIM_TRY(r.Field(*formation, "formation", "shape", s.formation.shape, [](const std::string& v) {
    return Choice<Formation>(
        v,
        {{"none", Formation::kNone}, {"circle", Formation::kCircle}, {"grid", Formation::kGrid}});
  }));
  QOCSIM_TRY(r.Double(*formation, "formation", "radius", s.formation.radius, 0.0));
  QOCSIM_TRY(r.Double(*formation, "formation", "spacing", s.formation.spacing, 1e-3));
  // controller
  auto controller = r.Section(root, "", "controller",
                              {"kappa", "topology", "radius", "on_loss", "timeout_periods"});
  if (!controller.ok()) return controller.error();
  control::ConsensusConfig& k = s.controller;
  QOCSIM_TRY(r.Double(*controller, "controller", "kappa", k.kappa, 1e-9));
  QOCSIM_TRY(r.Field(*controller, "controller", "topology", k.topology.kind,
                     [](const std::string& v) { return control::ParseTopology(v); }));
  QOCSIM_TRY(r.Double(*controller, "controller", "radius", k.topology.radius, 1e-6));
  QOCSIM_TRY(
      r.Field(*controller, "controller", "on_loss", k.on_loss.mode, [](const std::string& v) {
        using M = control::OnLossConfig::Mode;
        return Choice<M>(v, {{"hold", M::kHold}, {"zero", M::kZero}, {"timeout", M::kTimeout}});
      }));
  QOCSIM_TRY(r.Int(*controller, "controller", "timeout_periods", k.on_loss.timeout_periods, 0));
  // network
  auto network = r.Section(root, "", "network",
                           {"mu", "bandwidth", "period", "pattern", "mcs", "mcs_table", "payload",
                            "dimensioning", "q_ul", "q_dl", "reliability_rule", "backhaul"});
  if (!network.ok()) return network.error();
  network::DimensioningConfig& cell = s.cell;
  QOCSIM_TRY(r.Int(*network, "network", "mu", cell.grid.mu, 0));
  QOCSIM_TRY(r.Field(*network, "network", "bandwidth", cell.bandwidth_hz,
                     [](const std::string& v) { return core::ParseFrequency(v); }));
  QOCSIM_TRY(r.Duration(*network, "network", "period", cell.grid.period_ns));
  QOCSIM_TRY(r.String(*network, "network", "pattern", cell.grid.pattern));
  QOCSIM_TRY(r.Int(*network, "network", "mcs", cell.link.mcs, 0));
  QOCSIM_TRY(
      r.Field(*network, "network", "mcs_table", cell.link.mcs_table, [](const std::string& v) {
        return Choice<network::McsTable>(
            v, {{"1", network::McsTable::kQam64}, {"2", network::McsTable::kQam256}});
      }));
  QOCSIM_TRY(r.Field(*network, "network", "payload", cell.link.payload_bits,
                     [](const std::string& v) { return core::ParseDataSize(v); }));
  QOCSIM_TRY(r.Field(*network, "network", "dimensioning", cell.method,
                     [](const std::string& v) { return network::ParseDimensioningMethod(v); }));
  QOCSIM_TRY(r.Double(*network, "network", "q_ul", s.q_ul, 0.0, 1.0));
  QOCSIM_TRY(r.Double(*network, "network", "q_dl", s.q_dl, 0.0, 1.0));
  QOCSIM_TRY(r.Field(*network, "network", "reliability_rule", s.rule,
                     [](const std::string& v) { return scheduler::ParseReliabilityRule(v); }));
  auto backhaul =
      r.Section(*network, "network", "backhaul",
                {"law", "mean", "sigma", "bound", "shape", "scale", "shift", "histogram"});
  if (!backhaul.ok()) return backhaul.error();
  network::DelayLawConfig& b = s.backhaul;
  QOCSIM_TRY(r.Field(*backhaul, "network.backhaul", "law", b.kind,
                     [](const std::string& v) { return network::ParseDelayLawKind(v); }));
  QOCSIM_TRY(r.Duration(*backhaul, "network.backhaul", "mean", b.mean_ns));
  QOCSIM_TRY(r.Duration(*backhaul, "network.backhaul", "sigma", b.sigma_ns));
  QOCSIM_TRY(r.Field(*backhaul, "network.backhaul", "bound", b.bound,
                     [](const std::string& v) { return network::ParseBoundMode(v); }));
  QOCSIM_TRY(r.Double(*backhaul, "network.backhaul", "shape", b.shape, 1e-9));
  QOCSIM_TRY(r.Duration(*backhaul, "network.backhaul", "scale", b.scale_ns));
  QOCSIM_TRY(r.Duration(*backhaul, "network.backhaul", "shift", b.shift_ns));
  QOCSIM_TRY(r.String(*backhaul, "network.backhaul", "histogram", b.histogram_csv));
  if (!b.histogram_csv.empty() && !std::filesystem::path(b.histogram_csv).is_absolute()) {
    b.histogram_csv = (std::filesystem::path(r.file()).parent_path() / b.histogram_csv).string();
  }
  b.lo_ns = 0;
  b.hi_ns = cell.grid.period_ns;
  // scheduler
  auto sched =
      r.Section(root, "", "scheduler", {"scheme", "solver", "time_limit", "table_runs", "split"});
  if (!sched.ok()) return sched.error();
  int scheme = static_cast<int>(s.scheduler.scheme);
  QOCSIM_TRY(r.Int(*sched, "scheduler", "scheme", scheme, 1));
  if (scheme > 4)
    return r.Fail((*sched)["scheme"], "scheduler.scheme",
                  fmt::format("must be 1..4, got {}", scheme));
  s.scheduler.scheme = static_cast<scheduler::Scheme>(scheme);
  QOCSIM_TRY(r.Field(*sched, "scheduler", "solver", s.scheduler.solve.solver,
                     [](const std::string& v) { return scheduler::ParseSolverKind(v); }));
  core::TimeNs limit = static_cast<core::TimeNs>(s.scheduler.solve.time_limit_s * 1e9);
  QOCSIM_TRY(r.Duration(*sched, "scheduler", "time_limit", limit));
  s.scheduler.solve.time_limit_s = core::ToSeconds(limit);
  QOCSIM_TRY(r.Int(*sched, "scheduler", "table_runs", s.scheduler.table_runs, 2));
  QOCSIM_TRY(r.Bool(*sched, "scheduler", "split", s.scheduler.allow_split));
  // simulation
  auto simulation = r.Section(root, "", "simulation", {"horizon", "physics_dt", "seed"});
  if (!simulation.ok()) return simulation.error();
  QOCSIM_TRY(r.Duration(*simulation, "simulation", "horizon", s.simulation.horizon_ns));
  QOCSIM_TRY(r.Duration(*simulation, "simulation", "physics_dt", s.simulation.physics_dt_ns));
  QOCSIM_TRY(r.Field(*simulation, "simulation", "seed", s.simulation.seed,
                     [](const std::string& v) -> core::Result<std::uint64_t> {
                       try {
                         std::size_t used = 0;
                         const unsigned long long x = std::stoull(v, &used);
                         if (used == v.size()) return static_cast<std::uint64_t>(x);
                       } catch (...) {
                       }
                       return BadInput(fmt::format("expected a whole number >= 0, got '{}'", v));
                     }));
  auto outputs = r.Section(root, "", "outputs", {"per_robot_curves"});
  if (!outputs.ok()) return outputs.error();
  QOCSIM_TRY(r.Bool(*outputs, "outputs", "per_robot_curves", s.per_robot_curves));

  // Cross-field checks, each reported at the field that has to change.
  cell.robots = rc.count;
  const YAML::Node net = *network, sim = *simulation;
  auto grid = network::SlotGrid::Make(cell.grid);
  if (!grid.ok()) {
    const std::string key = grid.error().where;  // mu, period, pattern, special
    return r.Fail(net[key] ? net[key] : net, "network." + key, grid.error().message);
  }
  const core::TimeNs h = grid->slot_ns(), dt = s.simulation.physics_dt_ns;
  if (dt <= 0 || (h % dt != 0 && dt % h != 0)) {
    return r.Fail(sim["physics_dt"] ? sim["physics_dt"] : sim, "simulation.physics_dt",
                  fmt::format("must divide the {} slot or be a multiple of it, got {}",
                              core::FormatDuration(h), core::FormatDuration(dt)));
  }
  if (dt > cell.grid.period_ns || cell.grid.period_ns % dt != 0) {
    return r.Fail(sim["physics_dt"] ? sim["physics_dt"] : sim, "simulation.physics_dt",
                  "must divide the control period");
  }
  if (s.simulation.horizon_ns <= 0) {
    return r.Fail(sim["horizon"] ? sim["horizon"] : sim, "simulation.horizon", "must be > 0");
  }
  if (auto d = network::Dimension(cell); !d.ok()) {
    const std::string key = d.error().where;
    return r.Fail(net[key] ? net[key] : net, "network." + key, d.error().message);
  }
  if (auto law = network::MakeDelayLaw(b); !law.ok()) {
    std::string key = law.error().where;  // backhaul.sigma
    const std::string leaf = key.substr(key.find('.') + 1);
    return r.Fail((*backhaul)[leaf] ? (*backhaul)[leaf] : *backhaul, "network." + key,
                  law.error().message);
  }
  k.robots = rc.count;
  k.period_ns = cell.grid.period_ns;
  k.horizon_ns = s.simulation.horizon_ns;
  if (auto m = control::ConsensusModel::Make(k); !m.ok()) {
    const std::string key = m.error().where;
    return r.Fail(*controller, "controller." + key, m.error().message);
  }
  return core::Ok{};
}

}  // namespace

core::Result<SceneConfig> LoadScene(const std::string& path,
                                    const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return BadInput("no such scene file", path);
  if (std::filesystem::file_size(path, ec) > 16 * 1024 * 1024)
    return BadInput("scene file over 16 MiB", path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    return BadInput(fmt::format("not valid YAML: {}", e.msg),
                    fmt::format("{}:{}", path, e.mark.line + 1));
  } catch (const YAML::Exception& e) {
    return BadInput(fmt::format("cannot read: {}", e.what()), path);
  }
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  std::set<std::string> overridden;
  for (const std::string& o : overrides) QOCSIM_TRY(ApplyOverride(root, o, overridden));
  SceneConfig scene;
  scene.source = path;
  const Reader reader(path, overridden);
  QOCSIM_TRY(ReadScene(reader, root, scene));
  return scene;
}

std::string SceneToYaml(const SceneConfig& s) {
  using core::FormatDuration;
  const RobotsConfig& r = s.robots;
  const char* layouts[] = {"uniform", "grid", "csv"};
  const char* formations[] = {"none", "circle", "grid"};
  const char* on_loss[] = {"hold", "zero", "timeout"};
  std::string sinr;
  for (std::size_t i = 0; i < r.sinr_db.size(); ++i)
    sinr += fmt::format("{}{}", i ? ", " : "", r.sinr_db[i]);
  std::string y = fmt::format(
      "# Resolved by qocsim {} from {}\n"
      "robots:\n  count: {}\n  layout: {}\n  square: {}\n  spacing: {}\n{}  model: {}\n  v_max: "
      "{}\n"
      "  a_max: {}\n  omega_max: {}\n  lookahead: {}\n  length: {}\n  width: {}\n  height: {}\n"
      "  mass: {}\n  friction: {}\n  collisions: {}\n{}"
      "formation:\n  shape: {}\n  radius: {}\n  spacing: {}\n"
      "controller:\n  kappa: {}\n  topology: {}\n  radius: {}\n  on_loss: {}\n  timeout_periods: "
      "{}\n",
      QOCSIM_VERSION, s.source, r.count, layouts[static_cast<int>(r.layout)], r.square, r.spacing,
      r.csv.empty() ? "" : fmt::format("  csv: {}\n", r.csv), ToString(r.model), r.v_max, r.a_max,
      r.omega_max, r.lookahead, r.length, r.width, r.height, r.mass, r.friction,
      r.collisions ? "true" : "false", sinr.empty() ? "" : fmt::format("  sinr_db: [{}]\n", sinr),
      formations[static_cast<int>(s.formation.shape)], s.formation.radius, s.formation.spacing,
      s.controller.kappa, control::ToString(s.controller.topology.kind),
      s.controller.topology.radius, on_loss[static_cast<int>(s.controller.on_loss.mode)],
      s.controller.on_loss.timeout_periods);
  const network::DelayLawConfig& b = s.backhaul;
  y += fmt::format(
      "network:\n  mu: {}\n  bandwidth: {}MHz\n  period: {}\n  pattern: {}\n  mcs: {}\n  "
      "mcs_table: {}\n"
      "  payload: {}bit\n  dimensioning: {}\n  q_ul: {}\n  q_dl: {}\n  reliability_rule: {}\n"
      "  backhaul:\n    law: {}\n    mean: {}\n    sigma: {}\n    bound: {}\n    shape: {}\n"
      "    scale: {}\n    shift: {}\n{}",
      s.cell.grid.mu, s.cell.bandwidth_hz / 1e6, FormatDuration(s.cell.grid.period_ns),
      s.cell.grid.pattern, s.cell.link.mcs, static_cast<int>(s.cell.link.mcs_table),
      s.cell.link.payload_bits, network::ToString(s.cell.method), s.q_ul, s.q_dl,
      scheduler::ToString(s.rule), network::ToString(b.kind), FormatDuration(b.mean_ns),
      FormatDuration(b.sigma_ns), network::ToString(b.bound), b.shape, FormatDuration(b.scale_ns),
      FormatDuration(b.shift_ns),
      b.histogram_csv.empty() ? "" : fmt::format("    histogram: {}\n", b.histogram_csv));
  y += fmt::format(
      "scheduler:\n  scheme: {}\n  solver: {}\n  time_limit: {}\n  table_runs: {}\n  split: {}\n"
      "simulation:\n  horizon: {}\n  physics_dt: {}\n  seed: {}\n"
      "outputs:\n  per_robot_curves: {}\n",
      static_cast<int>(s.scheduler.scheme), scheduler::ToString(s.scheduler.solve.solver),
      FormatDuration(static_cast<core::TimeNs>(std::llround(s.scheduler.solve.time_limit_s * 1e9))),
      s.scheduler.table_runs, s.scheduler.allow_split ? "true" : "false",
      FormatDuration(s.simulation.horizon_ns), FormatDuration(s.simulation.physics_dt_ns),
      s.simulation.seed, s.per_robot_curves ? "true" : "false");
  return y;
}

}  // namespace qocsim::sim
