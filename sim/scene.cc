#include "sim/scene.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "core/units.h"

namespace qocsim::sim {
namespace {

using core::BadInput;
using core::Status;

template <typename T>
using Parse = std::function<core::Result<T>(const std::string&)>;
template <typename T>
using Format = std::function<std::string(const T&)>;

std::string FormatReal(double v) { return fmt::format("{}", v); }

core::Result<double> ParseReal(const std::string& s) {
  std::size_t used = 0;
  try {
    const double v = std::stod(s, &used);
    if (used == s.size() && std::isfinite(v)) return v;
  } catch (...) {
  }
  return BadInput(fmt::format("expected a number, got '{}'", s));
}

core::Result<long long> ParseWhole(const std::string& s) {
  std::size_t used = 0;
  try {
    const long long v = std::stoll(s, &used);
    if (used == s.size()) return v;
  } catch (...) {
  }
  return BadInput(fmt::format("expected a whole number, got '{}'", s));
}

core::Result<bool> ParseBool(const std::string& s) {
  if (s == "true") return true;
  if (s == "false") return false;
  return BadInput(fmt::format("expected true or false, got '{}'", s));
}

template <typename E>
Parse<E> Names(std::initializer_list<std::pair<const char*, E>> options) {
  std::vector<std::pair<std::string, E>> list(options.begin(), options.end());
  return [list](const std::string& s) -> core::Result<E> {
    std::string names;
    for (const auto& [name, value] : list) {
      if (s == name) return value;
      names += (names.empty() ? "" : ", ") + name;
    }
    return BadInput(fmt::format("'{}' is not one of: {}", s, names));
  };
}

template <typename E>
Format<E> NameOf(std::initializer_list<std::pair<const char*, E>> options) {
  std::vector<std::pair<std::string, E>> list(options.begin(), options.end());
  return [list](const E& v) {
    for (const auto& [name, value] : list) {
      if (v == value) return name;
    }
    return std::string("unknown");
  };
}

// The scene's field list: every key once, with its range and meaning. Each archive (the YAML
// reader, the YAML writer, the key lister) visits it; defaults are the config structs' own.
template <typename A>
void SceneFields(A& a, SceneConfig& s) {
  const auto layouts = {std::pair{"uniform", Layout::kUniform}, std::pair{"grid", Layout::kGrid},
                        std::pair{"csv", Layout::kCsv}};
  const auto shapes = {std::pair{"none", Formation::kNone}, std::pair{"circle", Formation::kCircle},
                       std::pair{"grid", Formation::kGrid}};
  using Mode = control::OnLossConfig::Mode;
  const auto modes = {std::pair{"hold", Mode::kHold}, std::pair{"zero", Mode::kZero},
                      std::pair{"timeout", Mode::kTimeout}};
  a.Section("robots", [&] {
    RobotsConfig& r = s.robots;
    a.Int("count", r.count, 2, 1'000'000, "N, the fleet size");
    a.Value("layout", r.layout, Names<Layout>(layouts), NameOf<Layout>(layouts),
            "uniform (in a square), grid (spacing apart) or csv (file csv, lines x,y)");
    a.Real("square", r.square, 1e-3, 1e300, "m", "uniform layout: side of the square");
    a.Real("spacing", r.spacing, 1e-3, 1e300, "m", "grid layout: spacing");
    a.Path("csv", r.csv, "csv layout: file of x,y lines [m], relative to the scene");
    a.Value("model", r.model, Parse<RobotModel>(ParseRobotModel),
            Format<RobotModel>([](const RobotModel& m) { return std::string(ToString(m)); }),
            "ideal | limited | rigid | wheeled");
    a.Real("v_max", r.v_max, 1e-6, 1e300, "m/s", "speed limit");
    a.Real("a_max", r.a_max, 1e-6, 1e300, "m/s^2", "acceleration limit");
    a.Real("omega_max", r.omega_max, 1e-6, 1e300, "rad/s", "yaw-rate limit");
    a.Real("lookahead", r.lookahead, 1e-3, 1e300, "m", "controlled point ahead of the axle");
    a.Real("length", r.length, 0.05, 10, "m", "body length");
    a.Real("width", r.width, 0.05, 10, "m", "body width");
    a.Real("height", r.height, 0.05, 10, "m", "body height");
    a.Real("mass", r.mass, 0.1, 1e300, "kg", "body mass");
    a.Real("friction", r.friction, 0.0, 5.0, "", "tyre-floor friction coefficient");
    a.Bool("collisions", r.collisions, "robot-robot contacts (physics models)");
    a.Reals("sinr_db", r.sinr_db, "dB", "one value or one per robot: per-robot MCS, PRBs and q");
  });
  a.Section("formation", [&] {
    FormationConfig& f = s.formation;
    a.Value("shape", f.shape, Names<Formation>(shapes), NameOf<Formation>(shapes),
            "none (rendezvous) | circle | grid");
    a.Real("radius", f.radius, 0.0, 1e300, "m", "circle radius (0: sized to fit the bodies)");
    a.Real("spacing", f.spacing, 1e-3, 1e300, "m", "grid spacing");
  });
  a.Section("controller", [&] {
    control::ConsensusConfig& k = s.controller;
    a.Real("kappa", k.kappa, 1e-9, 1e300, "1/s", "consensus gain");
    a.Value("topology", k.topology.kind, Parse<control::TopologyKind>(control::ParseTopology),
            Format<control::TopologyKind>(
                [](const control::TopologyKind& t) { return std::string(control::ToString(t)); }),
            "complete | ring | grid | random_geometric");
    a.Real("radius", k.topology.radius, 1e-6, 1e300, "m", "random_geometric link radius");
    a.Value("on_loss", k.on_loss.mode, Names<Mode>(modes), NameOf<Mode>(modes),
            "hold | zero | timeout");
    a.Int("timeout_periods", k.on_loss.timeout_periods, 0, 1'000'000,
          "timeout: missed periods a command is held");
  });
  a.Section("network", [&] {
    network::DimensioningConfig& cell = s.cell;
    a.Int("mu", cell.grid.mu, 0, 1'000'000, "NR numerology: slot = 1 ms / 2^mu");
    a.Value("bandwidth", cell.bandwidth_hz, Parse<double>(core::ParseFrequency),
            Format<double>([](const double& hz) { return fmt::format("{}MHz", hz / 1e6); }),
            "channel bandwidth, e.g. 50MHz");
    a.Duration("period", cell.grid.period_ns, "control period tau, whole slots");
    a.Text("pattern", cell.grid.pattern, "TDD pattern over U/D/S, repeated from each period");
    a.Int("mcs", cell.link.mcs, 0, 1'000'000, "MCS index (TS 38.214)");
    a.Value("mcs_table", cell.link.mcs_table,
            Parse<network::McsTable>([](const std::string& v) -> core::Result<network::McsTable> {
              auto n = ParseWhole(v);
              if (!n.ok()) return n.error();
              if (*n < 1 || *n > 2) return BadInput(fmt::format("'{}' is not one of: 1, 2", v));
              return network::ParseMcsTable(static_cast<int>(*n));
            }),
            Format<network::McsTable>(
                [](const network::McsTable& t) { return std::to_string(static_cast<int>(t)); }),
            "1: 64QAM (Table 5.1.3.1-1), 2: 256QAM (Table 5.1.3.1-2)");
    a.Value("payload", cell.link.payload_bits, Parse<double>(core::ParseDataSize),
            Format<double>([](const double& bits) { return fmt::format("{}bit", bits); }),
            "per robot, per period and direction, e.g. 640B");
    a.Value("dimensioning", cell.method,
            Parse<network::DimensioningMethod>(network::ParseDimensioningMethod),
            Format<network::DimensioningMethod>([](const network::DimensioningMethod& m) {
              return std::string(network::ToString(m));
            }),
            "rate (TS 38.306, the paper's) | tbs (one transport block per slot)");
    a.Real("q_ul", s.q_ul, 0.0, 1.0, "", "uplink success probability");
    a.Real("q_dl", s.q_dl, 0.0, 1.0, "", "downlink success probability");
    a.Value("reliability_rule", s.rule,
            Parse<scheduler::ReliabilityRule>(scheduler::ParseReliabilityRule),
            Format<scheduler::ReliabilityRule>([](const scheduler::ReliabilityRule& r) {
              return std::string(scheduler::ToString(r));
            }),
            "alloc (deadline d_alloc) | e2e (deadline d_e2e)");
    a.Section("backhaul", [&] {
      network::DelayLawConfig& b = s.backhaul;
      a.Value("law", b.kind, Parse<network::DelayLawKind>(network::ParseDelayLawKind),
              Format<network::DelayLawKind>([](const network::DelayLawKind& k) {
                return std::string(network::ToString(k));
              }),
              "gaussian | constant | exponential | shifted_gamma | empirical");
      a.Duration("mean", b.mean_ns, "gaussian / exponential mean, constant value");
      a.Duration("sigma", b.sigma_ns, "gaussian standard deviation");
      a.Value("bound", b.bound, Parse<network::BoundMode>(network::ParseBoundMode),
              Format<network::BoundMode>(
                  [](const network::BoundMode& m) { return std::string(network::ToString(m)); }),
              "gaussian kept in [0, period]: truncate | clip");
      a.Real("shape", b.shape, 1e-9, 1e300, "", "shifted_gamma shape");
      a.Duration("scale", b.scale_ns, "shifted_gamma scale");
      a.Duration("shift", b.shift_ns, "exponential / shifted_gamma shift");
      a.Path("histogram", b.histogram_csv, "empirical: CSV lower_ms,upper_ms,weight");
    });
  });
  a.Section("scheduler", [&] {
    SchedulerConfig& c = s.scheduler;
    a.Value("scheme", c.scheme,
            Parse<scheduler::Scheme>([](const std::string& v) -> core::Result<scheduler::Scheme> {
              auto n = ParseWhole(v);
              if (!n.ok()) return n.error();
              if (*n < 1 || *n > 4) return BadInput(fmt::format("must be 1..4, got {}", v));
              return scheduler::ParseScheme(static_cast<int>(*n));
            }),
            Format<scheduler::Scheme>(
                [](const scheduler::Scheme& v) { return std::to_string(static_cast<int>(v)); }),
            "1 max QoC, 2 min delay, 3 max delay, 4 min delay with Q > 0");
    a.Value("solver", c.solve.solver, Parse<scheduler::SolverKind>(scheduler::ParseSolverKind),
            Format<scheduler::SolverKind>(
                [](const scheduler::SolverKind& k) { return std::string(scheduler::ToString(k)); }),
            "auto | greedy | class | milp");
    a.Value("time_limit", c.solve.time_limit_s,
            Parse<double>([](const std::string& v) -> core::Result<double> {
              auto d = core::ParseDuration(v);
              if (!d.ok()) return d.error();
              return core::ToSeconds(*d);
            }),
            Format<double>([](const double& sec) {
              return core::FormatDuration(static_cast<core::TimeNs>(std::llround(sec * 1e9)));
            }),
            "wall-clock limit per CBC solve");
    a.Int("table_runs", c.table_runs, 2, 1'000'000'000, "Monte-Carlo runs per QoC-table point");
    a.Bool("split", c.allow_split, "a robot may spread its PRBs over several slots");
  });
  a.Section("simulation", [&] {
    SimulationConfig& c = s.simulation;
    a.Duration("horizon", c.horizon_ns, "T");
    a.Duration("physics_dt", c.physics_dt_ns, "physics step: divides or is a multiple of the slot");
    a.Value("seed", c.seed,
            Parse<std::uint64_t>([](const std::string& v) -> core::Result<std::uint64_t> {
              try {
                std::size_t used = 0;
                const unsigned long long x = std::stoull(v, &used);
                if (used == v.size() && v[0] != '-') return static_cast<std::uint64_t>(x);
              } catch (...) {
              }
              return BadInput(fmt::format("expected a whole number >= 0, got '{}'", v));
            }),
            Format<std::uint64_t>([](const std::uint64_t& v) { return std::to_string(v); }),
            "layouts, headings, table and packet trace derive from it");
  });
  a.Section("outputs", [&] {
    a.Bool("per_robot_curves", s.per_robot_curves, "per-robot columns in curves.csv");
  });
}

// The archive behind Int/Real/Duration/...: turns each kind into a Value with a parser and a
// formatter, so the reader and writer handle one shape of field.
template <typename Derived>
class Archive {
 public:
  void Int(const char* key, int& v, int min, int max, const char* help) {
    self().Value(
        key, v,
        Parse<int>([min, max](const std::string& s) -> core::Result<int> {
          auto n = ParseWhole(s);
          if (!n.ok()) return n.error();
          if (*n < min || *n > max) return BadInput(fmt::format("must be in [{}, {}], got {}", min, max, s));
          return static_cast<int>(*n);
        }),
        Format<int>([](const int& x) { return std::to_string(x); }), help);
  }
  void Real(const char* key, double& v, double min, double max, const char* unit,
            const char* help) {
    (void)unit;
    self().Value(key, v,
                 Parse<double>([min, max](const std::string& s) -> core::Result<double> {
                   auto x = ParseReal(s);
                   if (!x.ok()) return x.error();
                   if (!(*x >= min && *x <= max)) {
                     return BadInput(fmt::format("must be in [{}, {}], got {}", min, max, *x));
                   }
                   return *x;
                 }),
                 Format<double>(FormatReal), help);
  }
  void Duration(const char* key, core::TimeNs& v, const char* help) {
    self().Value(key, v, Parse<core::TimeNs>([](const std::string& s) {
                   return core::ParseDuration(s);
                 }),
                 Format<core::TimeNs>([](const core::TimeNs& t) { return core::FormatDuration(t); }),
                 help);
  }
  void Bool(const char* key, bool& v, const char* help) {
    self().Value(key, v, Parse<bool>(ParseBool),
                 Format<bool>([](const bool& b) { return std::string(b ? "true" : "false"); }),
                 help);
  }
  void Text(const char* key, std::string& v, const char* help) {
    self().Value(key, v,
                 Parse<std::string>([](const std::string& s) -> core::Result<std::string> {
                   return s;
                 }),
                 Format<std::string>([](const std::string& s) { return s; }), help);
  }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

// Reads the fields from the YAML tree, naming the key and its file:line in every error.
class YamlReader : public Archive<YamlReader> {
 public:
  YamlReader(const YAML::Node& root, std::string file, std::set<std::string> overridden)
      : file_(std::move(file)), overridden_(std::move(overridden)) {
    stack_.push_back({root, ""});
  }

  template <typename F>
  void Section(const char* key, F&& visit) {
    if (!status_.ok()) return;
    const std::string field = Join(key);
    YAML::Node node = top().node[key];
    if (node && !node.IsMap()) return Fail(node, field, "must be a mapping of keys to values");
    if (!node) node = YAML::Node(YAML::NodeType::Map);
    stack_.push_back({node, field});
    visit();
    CheckUnknownKeys();
    stack_.pop_back();
    top().known.push_back(key);
  }

  template <typename T>
  void Value(const char* key, T& into, const Parse<T>& parse, const Format<T>&, const char*) {
    top().known.push_back(key);
    if (!status_.ok()) return;
    const YAML::Node node = top().node[key];
    if (!node) return;
    const std::string field = Join(key);
    if (!node.IsScalar()) return Fail(node, field, "must be a single value");
    auto value = parse(node.Scalar());
    if (!value.ok()) return Fail(node, field, value.error().message);
    into = *value;
  }

  void Path(const char* key, std::string& into, const char* help) {
    Text(key, into, help);
    if (!into.empty() && !std::filesystem::path(into).is_absolute()) {
      into = (std::filesystem::path(file_).parent_path() / into).string();
    }
  }

  void Reals(const char* key, std::vector<double>& into, const char*, const char*) {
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
      auto v = n.IsScalar() ? ParseReal(n.Scalar()) : ParseReal("");
      if (!v.ok()) return Fail(n, field, fmt::format("expected a number, got '{}'", n.Scalar()));
      into.push_back(*v);
    }
  }

  // The root's keys, once every section was visited.
  Status Finish() {
    if (status_.ok()) CheckUnknownKeys();
    return status_;
  }

  // The location of `field` for a cross-field check: its line, or the section's.
  std::string Where(const std::string& field) const {
    if (overridden_.count(field)) return "--set " + field;
    for (std::string f = field;; f = f.substr(0, f.rfind('.'))) {  // the key, or its section
      if (const auto it = marks_.find(f); it != marks_.end()) return it->second;
      if (f.find('.') == std::string::npos) return file_;
    }
  }
  core::Error FailAt(const std::string& field, const std::string& problem) const {
    return BadInput(fmt::format("{}: {}", field, problem), Where(field));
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
  std::string Mark(const YAML::Node& node, const std::string& field) const {
    if (overridden_.count(field)) return "--set " + field;
    const YAML::Mark m = node.Mark();
    return m.is_null() ? file_ : fmt::format("{}:{}", file_, m.line + 1);
  }
  void Fail(const YAML::Node& node, const std::string& field, const std::string& problem) {
    status_ = BadInput(fmt::format("{}: {}", field, problem), Mark(node, field));
  }
  void CheckUnknownKeys() {
    const Level& level = top();
    for (const auto& kv : level.node) {
      if (!kv.first.IsScalar()) {
        return Fail(kv.first, level.prefix.empty() ? "scene" : level.prefix,
                    "keys must be plain names");
      }
      const std::string key = kv.first.Scalar();
      const std::string field = level.prefix.empty() ? key : level.prefix + "." + key;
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
  std::map<std::string, std::string> marks_;  // field -> file:line (or --set field)
  Status status_ = core::Ok{};
};

// Writes the fields as YAML that YamlReader reads back to the same config.
class YamlWriter : public Archive<YamlWriter> {
 public:
  template <typename F>
  void Section(const char* key, F&& visit) {
    out_ += fmt::format("{}{}:\n", Indent(), key);
    ++depth_;
    visit();
    --depth_;
  }
  template <typename T>
  void Value(const char* key, T& v, const Parse<T>&, const Format<T>& format, const char*) {
    out_ += fmt::format("{}{}: {}\n", Indent(), key, format(v));
  }
  void Path(const char* key, std::string& v, const char* help) {
    if (!v.empty()) Text(key, v, help);
  }
  void Reals(const char* key, std::vector<double>& v, const char*, const char*) {
    if (v.empty()) return;
    std::string list;
    for (std::size_t i = 0; i < v.size(); ++i) list += fmt::format("{}{}", i ? ", " : "", v[i]);
    out_ += fmt::format("{}{}: [{}]\n", Indent(), key, list);
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string Indent() const { return std::string(2 * depth_, ' '); }
  std::string out_;
  int depth_ = 0;
};

// Lists every key with its default and meaning (docs/scenes.md, `qocsim validate --keys`).
class KeyLister : public Archive<KeyLister> {
 public:
  template <typename F>
  void Section(const char* key, F&& visit) {
    prefix_.push_back(key);
    visit();
    prefix_.pop_back();
  }
  template <typename T>
  void Value(const char* key, T& v, const Parse<T>&, const Format<T>& format, const char* help) {
    Row(key, format(v), help);
  }
  void Path(const char* key, std::string& v, const char* help) { Row(key, v.empty() ? "none" : v, help); }
  void Reals(const char* key, std::vector<double>&, const char* unit, const char* help) {
    Row(key, "none", fmt::format("{} [{}]", help, unit));
  }
  std::string Take() { return std::move(out_); }

 private:
  void Row(const char* key, const std::string& value, const char* help) {
    Row(key, value, std::string(help));
  }
  void Row(const char* key, const std::string& value, const std::string& help) {
    std::string path;
    for (const auto& p : prefix_) path += p + ".";
    out_ += fmt::format("{}{}\t{}\t{}\n", path, key, value, help);
  }
  std::vector<std::string> prefix_;
  std::string out_;
};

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
  for (const std::string& part : parts) {
    if (part.empty()) return BadInput(fmt::format("'{}' has an empty key", path), "--set " + path);
  }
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

// Cross-field checks, each reported at the key that has to change. Library checks name their
// own field ("sigma", "pattern"); the scene knows the section that field sits in.
Status CheckScene(const YamlReader& r, SceneConfig& s) {
  RobotsConfig& rc = s.robots;
  network::DimensioningConfig& cell = s.cell;
  // A library error names its own field ("sigma"), or a file it read (file:line).
  auto in = [&](const char* section, const core::Error& e) {
    const bool is_field = !e.where.empty() && e.where.find_first_of("/:") == std::string::npos;
    return is_field ? r.FailAt(fmt::format("{}.{}", section, e.where), e.message) : e;
  };
  if (!rc.sinr_db.empty() && rc.sinr_db.size() != 1 &&
      static_cast<int>(rc.sinr_db.size()) != rc.count) {
    return r.FailAt("robots.sinr_db", fmt::format("give one value or one per robot ({}), got {}",
                                                  rc.count, rc.sinr_db.size()));
  }
  if (rc.layout == Layout::kCsv && rc.csv.empty()) {
    return r.FailAt("robots.csv", "layout csv needs a file");
  }
  cell.robots = rc.count;
  auto grid = network::SlotGrid::Make(cell.grid);
  if (!grid.ok()) return in("network", grid.error());
  const core::TimeNs h = grid->slot_ns(), dt = s.simulation.physics_dt_ns;
  if (dt <= 0 || (h % dt != 0 && dt % h != 0)) {
    return r.FailAt("simulation.physics_dt",
                    fmt::format("must divide the {} slot or be a multiple of it, got {}",
                                core::FormatDuration(h), core::FormatDuration(dt)));
  }
  if (dt > cell.grid.period_ns || cell.grid.period_ns % dt != 0) {
    return r.FailAt("simulation.physics_dt", "must divide the control period");
  }
  if (s.simulation.horizon_ns <= 0) return r.FailAt("simulation.horizon", "must be > 0");
  if (auto d = network::Dimension(cell); !d.ok()) return in("network", d.error());
  s.backhaul.lo_ns = 0;
  s.backhaul.hi_ns = cell.grid.period_ns;
  if (auto law = network::MakeDelayLaw(s.backhaul); !law.ok()) {
    return in("network.backhaul", law.error());
  }
  control::ConsensusConfig& k = s.controller;
  k.robots = rc.count;
  k.period_ns = cell.grid.period_ns;
  k.horizon_ns = s.simulation.horizon_ns;
  if (auto m = control::ConsensusModel::Make(k); !m.ok()) return in("controller", m.error());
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
  if (!root.IsMap()) return BadInput("a scene is a mapping of sections", path);
  std::set<std::string> overridden;
  for (const std::string& o : overrides) QOCSIM_TRY(ApplyOverride(root, o, overridden));
  SceneConfig scene;
  scene.source = path;
  YamlReader reader(root, path, overridden);
  SceneFields(reader, scene);
  QOCSIM_TRY(reader.Finish());
  QOCSIM_TRY(CheckScene(reader, scene));
  return scene;
}

std::string SceneToYaml(const SceneConfig& scene) {
  SceneConfig copy = scene;
  YamlWriter writer;
  SceneFields(writer, copy);
  return fmt::format("# Resolved by qocsim {} from {}\n{}", QOCSIM_VERSION, scene.source,
                     writer.Take());
}

std::string SceneKeys() {
  SceneConfig defaults;
  KeyLister lister;
  SceneFields(lister, defaults);
  return lister.Take();
}

}  // namespace qocsim::sim
