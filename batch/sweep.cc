#include "batch/sweep.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <boost/uuid/name_generator_sha1.hpp>
#include <boost/uuid/uuid_io.hpp>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "control/monte_carlo.h"
#include "control/qoc_table_io.h"
#include "core/columns.h"
#include "core/input_file.h"
#include "core/json.h"
#include "core/resources.h"
#include "scheduler/plan_io.h"
#include "sim/experiment.h"
#include "sim/resources.h"
#include "sim/run_io.h"
#include "sim/scene.h"

namespace qocsim::batch {
namespace {

using core::AtFile;
using core::AtKey;
using core::BadInput;
using nlohmann::ordered_json;

constexpr const char* kSeedKey = "simulation.seed";

std::string At(const std::string& path, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.is_null() ? path : fmt::format("{}:{}", path, m.line + 1);
}

const std::set<std::string>& SceneKeySet() {
  static const std::set<std::string> keys = [] {
    std::set<std::string> k;
    std::istringstream lines(sim::SceneKeys());
    for (std::string line; std::getline(lines, line);) k.insert(line.substr(0, line.find('\t')));
    return k;
  }();
  return keys;
}

// One parser pass over a spec: each error names the key and its line.
class SpecParser {
 public:
  SpecParser(const std::string& path) : path_(path) {}

  core::Status Parse(const YAML::Node& root, SweepSpec& s) {
    if (!root.IsMap())
      return BadInput("a sweep spec is a mapping (base, axes, ...)", AtFile(path_));
    static const std::set<std::string> known = {
        "base",    "set",     "compute",   "axes",       "seeds",
        "metrics", "outputs", "reference", "max_points", "max_core_hours"};
    for (const auto& kv : root) {
      const std::string key = kv.first.Scalar();
      if (!known.count(key)) {
        return BadInput(fmt::format("{}: unknown key (known: base, set, compute, axes, seeds, "
                                    "metrics, outputs, reference, max_points, max_core_hours)",
                                    key),
                        AtFile(At(path_, kv.first)));
      }
    }
    const YAML::Node base = root["base"];
    if (!base)
      return BadInput("base: missing: the scene file every point starts from", AtFile(path_));
    if (!base.IsScalar() || base.Scalar().empty()) {
      return BadInput("base: must be a scene file name", AtFile(At(path_, base)));
    }
    s.base = base.Scalar();
    if (const YAML::Node c = root["compute"]) {
      if (c.IsScalar() && c.Scalar() == "run") {
        s.compute = SweepCompute::kRun;
      } else if (c.IsScalar() && c.Scalar() == "table") {
        s.compute = SweepCompute::kTable;
      } else if (c.IsScalar() && c.Scalar() == "plan") {
        s.compute = SweepCompute::kPlan;
      } else {
        return BadInput(
            "compute: must be run (a closed loop per seed), table (the scene's QoC table) or plan "
            "(its slot plan)",
            AtFile(At(path_, c)));
      }
    }
    std::set<std::string> used;
    if (const YAML::Node set = root["set"]) {
      if (!set.IsMap())
        return BadInput("set: must be a mapping of scene keys to values", AtFile(At(path_, set)));
      for (const auto& kv : set) {
        const std::string key = kv.first.Scalar();
        QOCSIM_TRY(CheckKey(key, "set." + key, kv.first, used));
        if (!kv.second.IsScalar()) {
          return BadInput(fmt::format("set.{}: must be a single value", key),
                          AtFile(At(path_, kv.second)));
        }
        s.set.emplace_back(key, kv.second.Scalar());
      }
    }
    const YAML::Node axes = root["axes"];
    if (!axes)
      return BadInput("axes: missing: give at least one axis (key and values)", AtFile(path_));
    if (!axes.IsSequence() || axes.size() == 0) {
      return BadInput("axes: must be a non-empty list of axes", AtFile(At(path_, axes)));
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      SweepAxis axis;
      QOCSIM_TRY(ParseAxis(axes[a], fmt::format("axes[{}]", a), used, axis));
      s.axes.push_back(std::move(axis));
    }
    if (const YAML::Node seeds = root["seeds"]) {
      if (s.compute != SweepCompute::kRun) {
        return BadInput(
            "seeds: a table or a plan is one item per point (a table's runs are "
            "scheduler.table_runs); sweep simulation.seed as an axis instead",
            AtFile(At(path_, seeds)));
      }
      if (used.count(kSeedKey)) {
        return BadInput("seeds: simulation.seed is already an axis or set",
                        AtFile(At(path_, seeds)));
      }
      QOCSIM_TRY(ParseSeeds(seeds, s.seeds));
    }
    s.metrics = {"fleet_auc", "qoc_mean",      "settling_time_mean_s", "uplink_lost",
                 "late",      "downlink_lost", "contact_episodes"};
    if (const YAML::Node m = root["metrics"]) {
      if (!m.IsSequence() || m.size() == 0) {
        return BadInput("metrics: must be a non-empty list of fleet metric names",
                        AtFile(At(path_, m)));
      }
      s.metrics.clear();
      for (const auto& name : m) {
        const auto& names = SweepMetricNames();
        if (!name.IsScalar() ||
            std::find(names.begin(), names.end(), name.Scalar()) == names.end()) {
          return BadInput(
              fmt::format("metrics: '{}' is not a fleet metric (one of: {})",
                          name.IsScalar() ? name.Scalar() : "?", fmt::join(names, ", ")),
              AtFile(At(path_, name)));
        }
        s.metrics.push_back(name.Scalar());
      }
    }
    if (const YAML::Node o = root["outputs"]) {
      if (!o.IsSequence()) return BadInput("outputs: must be a list", AtFile(At(path_, o)));
      for (const auto& name : o) {
        const std::string v = name.IsScalar() ? name.Scalar() : "?";
        if (v == "curves" && s.compute == SweepCompute::kRun) {
          s.curves = true;
        } else if (v != "metrics" && v != "table" && v != "plan") {
          return BadInput(
              fmt::format("outputs: '{}' is not an output (metrics and curves for compute run; a "
                          "table or a plan is always written)",
                          v),
              AtFile(At(path_, name)));
        }
      }
    }
    if (const YAML::Node r = root["reference"]) {
      if (!r.IsScalar() || (r.Scalar() != "true" && r.Scalar() != "false")) {
        return BadInput("reference: must be true or false", AtFile(At(path_, r)));
      }
      s.reference = r.Scalar() == "true";
      if (s.reference && s.compute != SweepCompute::kRun) {
        return BadInput("reference: a perfect-network twin is a closed-loop run's (compute: run)",
                        AtFile(At(path_, r)));
      }
    }
    if (const YAML::Node mp = root["max_points"]) {
      std::size_t v = 0;
      if (!mp.IsScalar() || !ParseCount(mp.Scalar(), v) || v == 0) {
        return BadInput("max_points: must be a whole number >= 1", AtFile(At(path_, mp)));
      }
      s.max_points = v;
    }
    if (const YAML::Node mh = root["max_core_hours"]) {
      auto v = mh.IsScalar() ? core::fields::ParseReal(mh.Scalar()) : core::Result<double>(0.0);
      if (!v.ok() || !(*v > 0) || !std::isfinite(*v)) {
        return BadInput("max_core_hours: must be a number of hours > 0", AtFile(At(path_, mh)));
      }
      s.max_core_hours = *v;
    }
    return core::Ok{};
  }

 private:
  static bool ParseCount(const std::string& text, std::size_t& v) {
    const auto* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    return r.ec == std::errc() && r.ptr == end;
  }

  core::Status CheckKey(const std::string& key, const std::string& field, const YAML::Node& node,
                        std::set<std::string>& used) {
    if (!SceneKeySet().count(key)) {
      return BadInput(
          fmt::format("{}: '{}' is not a scene key (docs/scenes.md lists them)", field, key),
          AtFile(At(path_, node)));
    }
    if (!used.insert(key).second) {
      return BadInput(fmt::format("{}: '{}' is given twice (in set or another axis)", field, key),
                      AtFile(At(path_, node)));
    }
    return core::Ok{};
  }

  core::Status ParseValues(const YAML::Node& node, const std::string& field,
                           std::vector<std::string>& values, std::vector<std::string>& where) {
    if (const YAML::Node list = node["values"]) {
      if (node["range"]) {
        return BadInput(fmt::format("{}: give values or range, not both", field),
                        AtFile(At(path_, list)));
      }
      if (!list.IsSequence() || list.size() == 0) {
        return BadInput(fmt::format("{}.values: must be a non-empty list", field),
                        AtFile(At(path_, list)));
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        if (!list[i].IsScalar()) {
          return BadInput(fmt::format("{}.values[{}]: must be a single value", field, i),
                          AtFile(At(path_, list[i])));
        }
        values.push_back(list[i].Scalar());
        where.push_back(At(path_, list[i]));
      }
      return core::Ok{};
    }
    const YAML::Node range = node["range"];
    if (!range)
      return BadInput(fmt::format("{}: needs values (a list) or range", field),
                      AtFile(At(path_, node)));
    if (!range.IsMap()) {
      return BadInput(fmt::format("{}.range: must be {{from, to, step[, unit]}}", field),
                      AtFile(At(path_, range)));
    }
    double v[3];
    const char* names[3] = {"from", "to", "step"};
    for (int k = 0; k < 3; ++k) {
      const YAML::Node n = range[names[k]];
      if (!n || !n.IsScalar()) {
        return BadInput(fmt::format("{}.range.{}: missing", field, names[k]),
                        AtFile(At(path_, range)));
      }
      const std::string& t = n.Scalar();
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v[k]);
      if (r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v[k])) {
        return BadInput(fmt::format("{}.range.{}: '{}' is not a number", field, names[k], t),
                        AtFile(At(path_, n)));
      }
    }
    for (const auto& kv : range) {
      const std::string k = kv.first.Scalar();
      if (k != "from" && k != "to" && k != "step" && k != "unit") {
        return BadInput(fmt::format("{}.range: unknown key '{}' (from, to, step, unit)", field, k),
                        AtFile(At(path_, kv.first)));
      }
    }
    const std::string unit = range["unit"] ? range["unit"].Scalar() : "";
    if (!(v[2] > 0)) {
      return BadInput(fmt::format("{}.range.step: must be > 0", field),
                      AtFile(At(path_, range["step"])));
    }
    if (v[1] < v[0]) {
      return BadInput(fmt::format("{}.range: to ({}) is below from ({})", field, v[1], v[0]),
                      AtFile(At(path_, range["to"])));
    }
    const double count = std::floor((v[1] - v[0]) / v[2] * (1 + 1e-12) + 1e-9) + 1;
    if (count > 1e7) {
      return BadInput(fmt::format("{}.range: {:.3g} values", field, count),
                      AtFile(At(path_, range)));
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
      values.push_back(fmt::format("{:.12g}{}", v[0] + static_cast<double>(i) * v[2], unit));
      where.push_back(At(path_, range));
    }
    return core::Ok{};
  }

  core::Status ParseAxis(const YAML::Node& node, const std::string& field,
                         std::set<std::string>& used, SweepAxis& axis) {
    axis.where = At(path_, node);
    if (!node.IsMap()) {
      return BadInput(
          fmt::format("{}: an axis is {{key, values}}, {{key, range}} or {{zip: [...]}}", field),
          AtFile(axis.where));
    }
    std::vector<std::pair<YAML::Node, std::string>> parts;  // (node, its field name)
    if (const YAML::Node zip = node["zip"]) {
      if (node.size() != 1) {
        return BadInput(fmt::format("{}: a zip axis holds only zip", field), AtFile(axis.where));
      }
      if (!zip.IsSequence() || zip.size() < 2) {
        return BadInput(fmt::format("{}.zip: must list at least two axes", field),
                        AtFile(At(path_, zip)));
      }
      for (std::size_t z = 0; z < zip.size(); ++z) {
        parts.emplace_back(zip[z], fmt::format("{}.zip[{}]", field, z));
      }
    } else {
      parts.emplace_back(node, field);
    }
    std::vector<std::vector<std::string>> columns, wheres;
    for (const auto& [part, name] : parts) {
      if (!part.IsMap()) {
        return BadInput(fmt::format("{}: must be {{key, values}} or {{key, range}}", name),
                        AtFile(At(path_, part)));
      }
      for (const auto& kv : part) {
        const std::string k = kv.first.Scalar();
        if (k != "key" && k != "values" && k != "range") {
          return BadInput(fmt::format("{}: unknown key '{}' (key, values, range, zip)", name, k),
                          AtFile(At(path_, kv.first)));
        }
      }
      const YAML::Node key = part["key"];
      if (!key || !key.IsScalar()) {
        return BadInput(fmt::format("{}.key: missing: the scene key to vary", name),
                        AtFile(At(path_, part)));
      }
      QOCSIM_TRY(CheckKey(key.Scalar(), name + ".key", key, used));
      axis.keys.push_back(key.Scalar());
      columns.emplace_back();
      wheres.emplace_back();
      QOCSIM_TRY(ParseValues(part, name, columns.back(), wheres.back()));
      if (columns.back().size() != columns.front().size()) {
        return BadInput(fmt::format("{}: {} values, but the zip's first axis has {}: zipped axes "
                                    "advance together",
                                    name, columns.back().size(), columns.front().size()),
                        AtFile(At(path_, part)));
      }
    }
    for (std::size_t i = 0; i < columns.front().size(); ++i) {
      std::vector<std::string> row;
      std::string where = wheres.front()[i];
      for (const auto& c : columns) row.push_back(c[i]);
      axis.values.push_back(std::move(row));
      axis.value_where.push_back(where);
    }
    return core::Ok{};
  }

  core::Status ParseSeeds(const YAML::Node& node, std::vector<std::uint64_t>& seeds) {
    auto whole = [&](const YAML::Node& n, const std::string& field) -> core::Result<std::uint64_t> {
      std::uint64_t v = 0;
      const std::string t = n.IsScalar() ? n.Scalar() : "";
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) {
        return BadInput(fmt::format("{}: '{}' is not a whole number >= 0", field, t),
                        AtFile(At(path_, n)));
      }
      return v;
    };
    if (node.IsSequence()) {
      if (node.size() == 0) return BadInput("seeds: must not be empty", AtFile(At(path_, node)));
      std::set<std::uint64_t> seen;
      for (std::size_t i = 0; i < node.size(); ++i) {
        auto v = whole(node[i], fmt::format("seeds[{}]", i));
        if (!v.ok()) return v.error();
        if (!seen.insert(*v).second) {
          return BadInput(fmt::format("seeds[{}]: {} is given twice", i, *v),
                          AtFile(At(path_, node[i])));
        }
        seeds.push_back(*v);
      }
      return core::Ok{};
    }
    if (!node.IsMap() || !node["from"] || !node["count"] || node.size() != 2) {
      return BadInput("seeds: must be a list of seeds or {from, count}", AtFile(At(path_, node)));
    }
    auto from = whole(node["from"], "seeds.from");
    if (!from.ok()) return from.error();
    auto count = whole(node["count"], "seeds.count");
    if (!count.ok()) return count.error();
    if (*count < 1 || *count > 10'000'000) {
      return BadInput("seeds.count: must be 1..10000000", AtFile(At(path_, node["count"])));
    }
    if (*from > UINT64_MAX - *count) {
      return BadInput("seeds: from + count wraps around", AtFile(At(path_, node["from"])));
    }
    for (std::uint64_t k = 0; k < *count; ++k) seeds.push_back(*from + k);
    return core::Ok{};
  }

  std::string path_;
};

// One sweep.csv row of compute run: a point, its axis values, and each metric's mean and CI
// over the point's runs.
struct PointRow {
  std::size_t point = 0;
  std::vector<std::string> values;  // the axes' keys' values, in spec order
  std::size_t runs = 0, diverged = 0;
  std::vector<control::Estimate> metrics;  // spec.metrics' order
};

// The leading columns of every sweep.csv: the point's index and its axis values.
core::Columns<PointRow> PointColumns(const SweepSpec& spec) {
  core::Columns<PointRow> c = {{"point", "", core::CellKind::kInteger, "the point's index",
                                [](const PointRow& r) { return core::Integer(r.point); }}};
  const auto keys = spec.AxisKeys();
  for (std::size_t k = 0; k < keys.size(); ++k) {
    c.push_back({keys[k], "", core::CellKind::kText, "the point's value of this scene key",
                 [k](const PointRow& r) { return core::Cell(r.values[k]); }});
  }
  return c;
}

// compute run: the point, its runs, and each asked metric's mean and 95% CI (empty where some
// run has no value: a diverged AUC, a robot never settled).
core::Columns<PointRow> RunPointColumns(const SweepSpec& spec) {
  core::Columns<PointRow> c = PointColumns(spec);
  c.push_back({"runs", "", core::CellKind::kInteger, "runs (seeds) at the point",
               [](const PointRow& r) { return core::Integer(r.runs); }});
  c.push_back({"diverged_runs", "", core::CellKind::kInteger, "runs that diverged",
               [](const PointRow& r) { return core::Integer(r.diverged); }});
  const auto& fleet = sim::FleetMetricColumns();
  for (std::size_t m = 0; m < spec.metrics.size(); ++m) {
    const auto it = std::find_if(fleet.begin(), fleet.end(),
                                 [&](const auto& f) { return f.name == spec.metrics[m]; });
    const std::string unit = it == fleet.end() ? "" : it->unit;
    c.push_back({spec.metrics[m] + "_mean", unit, core::CellKind::kNumber,
                 "mean over the point's runs",
                 [m](const PointRow& r) { return core::IfFinite(r.metrics[m].mean); }});
    c.push_back({spec.metrics[m] + "_ci95", unit, core::CellKind::kNumber,
                 "half-width of its 95% confidence interval",
                 [m](const PointRow& r) { return core::IfFinite(r.metrics[m].ci95); }});
  }
  return c;
}

// curves.csv of a point: the fleet's mean disagreement curve and each seed's.
struct CurveSample {
  double t_s = 0.0;
  std::vector<double> per_run;  // [run]; NaN past a run's end
};

core::Columns<CurveSample> CurveColumns(const std::vector<std::uint64_t>& seeds) {
  core::Columns<CurveSample> c = {
      {"time_s", "s", core::CellKind::kNumber, "sample time",
       [](const CurveSample& r) { return core::Cell(r.t_s); }},
      {"mean_m", "m", core::CellKind::kNumber, "mean over the runs of the fleet's disagreement",
       [](const CurveSample& r) {
         double sum = 0;
         for (double v : r.per_run) sum += v;
         return core::Cell(sum / static_cast<double>(r.per_run.size()));
       }}};
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    c.push_back({fmt::format("seed{}_m", seeds[k]), "m", core::CellKind::kNumber,
                 "this seed's disagreement",
                 [k](const CurveSample& r) { return core::Cell(r.per_run[k]); }});
  }
  return c;
}

// A scene error about an override names the spec's line of the value instead.
core::Error AtValue(core::Error e, const std::string& where, const std::string& what) {
  // An override's own error (at its --set) or an unlocated one is the value's; any other names
  // its place in the scene.
  if (e.kind == core::WhereKind::kFlag || e.where.empty()) {
    e.message = fmt::format("{}: {}", what, e.message);
  } else {
    e.message = fmt::format("{} (with {}): {}", e.where, what, e.message);
  }
  e.MoveTo(core::AtFile(where));
  return e;
}

}  // namespace

const std::vector<std::string>& SweepMetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& c : sim::FleetMetricColumns()) out.emplace_back(c.name);
    return out;
  }();
  return names;
}

std::size_t SweepSpec::points() const {
  std::size_t n = 1;
  for (const auto& a : axes) n *= a.values.size();
  return n;
}

std::vector<std::string> SweepSpec::AxisKeys() const {
  std::vector<std::string> keys;
  for (const auto& a : axes) keys.insert(keys.end(), a.keys.begin(), a.keys.end());
  return keys;
}

std::vector<std::string> SweepSpec::PointValues(std::size_t p) const {
  std::vector<std::size_t> index(axes.size());
  for (std::size_t a = axes.size(); a-- > 0;) {
    index[a] = p % axes[a].values.size();
    p /= axes[a].values.size();
  }
  std::vector<std::string> values;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const auto& row = axes[a].values[index[a]];
    values.insert(values.end(), row.begin(), row.end());
  }
  return values;
}

std::vector<std::string> SweepSpec::ItemOverrides(std::size_t item) const {
  std::vector<std::string> o;
  for (const auto& [k, v] : set) o.push_back(k + "=" + v);
  const std::size_t p = item / runs();
  const auto keys = AxisKeys();
  const auto values = PointValues(p);
  for (std::size_t k = 0; k < keys.size(); ++k) o.push_back(keys[k] + "=" + values[k]);
  if (!seeds.empty()) o.push_back(fmt::format("{}={}", kSeedKey, seeds[item % runs()]));
  return o;
}

core::Result<SweepSpec> ParseSweepSpec(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return BadInput(fmt::format("not valid YAML: {}", e.msg),
                    AtFile(fmt::format("{}:{}", path, e.mark.line + 1)));
  } catch (const YAML::Exception& e) {
    return BadInput(fmt::format("cannot read: {}", e.what()), AtFile(path));
  }
  SweepSpec spec;
  spec.source = path;
  spec.text = text;
  try {
    QOCSIM_TRY(SpecParser(path).Parse(root, spec));
  } catch (const YAML::Exception& e) {
    return BadInput(fmt::format("malformed spec: {}", e.msg), AtFile(path));
  }
  return spec;
}

core::Result<SweepSpec> LoadSweepSpec(const std::string& path) {
  auto text = core::ReadYamlFile(path, core::kMiB, "sweep spec");
  if (!text.ok()) return text.error();
  auto spec = ParseSweepSpec(*text, path);
  if (!spec.ok()) return spec.error();
  const std::filesystem::path base(spec->base);
  spec->base = std::filesystem::absolute(
                   base.is_absolute() ? base : std::filesystem::path(path).parent_path() / base)
                   .lexically_normal()
                   .string();
  auto base_text = core::ReadYamlFile(spec->base, sim::kMaxSceneBytes, "base scene");
  if (!base_text.ok()) {
    return BadInput(fmt::format("base: {}: {}", spec->base, base_text.error().message),
                    AtFile(path));
  }
  spec->base_text = *base_text;
  std::vector<std::string> fixed;
  for (const auto& [k, v] : spec->set) fixed.push_back(k + "=" + v);
  auto check = [&](std::vector<std::string> overrides, const std::string& where,
                   const std::string& what) -> core::Status {
    auto scene = sim::LoadScene(spec->base, overrides);
    if (!scene.ok()) return AtValue(scene.error(), where, what);
    auto compiled = sim::CompileExperiment(*scene, sim::Stage::kModel);
    if (!compiled.ok()) return AtValue(compiled.error(), where, what);
    if (spec->compute == SweepCompute::kPlan && scene->scenario.PerPacketDelays()) {
      return BadInput(fmt::format("compute: plan, but {} has a measured or replayed link (no slot "
                                  "plan): use compute run or table",
                                  what),
                      AtFile(where));
    }
    return core::Ok{};
  };
  QOCSIM_TRY(check(fixed, path, "base with set"));
  for (std::size_t a = 0; a < spec->axes.size(); ++a) {
    const SweepAxis& axis = spec->axes[a];
    for (std::size_t i = 0; i < axis.values.size(); ++i) {
      std::vector<std::string> o = fixed;
      for (std::size_t k = 0; k < axis.keys.size(); ++k)
        o.push_back(axis.keys[k] + "=" + axis.values[i][k]);
      QOCSIM_TRY(check(o, axis.value_where[i],
                       fmt::format("axes[{}] value {}", a, fmt::join(axis.values[i], ", "))));
    }
  }
  return spec;
}

std::string SweepId(const SweepSpec& spec) {
  const boost::uuids::name_generator_sha1 digest(boost::uuids::ns::url());
  const std::string identity =
      fmt::format("qocsim {}\n{}\n{}\n{}", QOCSIM_VERSION, spec.base, spec.text, spec.base_text);
  return boost::uuids::to_string(digest(identity));
}

core::Result<std::vector<double>> PointCosts(const SweepSpec& spec) {
  std::vector<double> costs;
  costs.reserve(spec.points());
  for (std::size_t p = 0; p < spec.points(); ++p) {
    auto scene = sim::LoadScene(spec.base, spec.ItemOverrides(p * spec.runs()));
    if (!scene.ok()) return scene.error();
    if (spec.compute == SweepCompute::kRun) {
      costs.push_back(sim::EstimateClosedLoops(*scene, spec.reference ? 2 : 1, 0).seconds +
                      sim::EstimateCompile(*scene).seconds);
    } else if (spec.compute == SweepCompute::kTable) {
      auto model = sim::SceneTableModel(*scene);
      if (!model.ok()) return model.error();
      costs.push_back(sim::EstimateTable(model->config, model->points.size()).seconds);
    } else {  // a plan: its table, then a solve of about the same cost or less
      costs.push_back(sim::EstimateCompile(*scene).seconds);
    }
  }
  return costs;
}

ItemRange ShardItems(const std::vector<double>& point_costs, std::size_t runs, std::size_t k,
                     std::size_t n) {
  const std::size_t items = point_costs.size() * runs;
  double total = 0;
  for (double c : point_costs) total += std::max(c, 1e-9) * static_cast<double>(runs);
  // An item belongs to the shard its cost's midpoint falls in: contiguous, deterministic.
  auto shard_of = [&](double before, double cost) {
    const double mid = (before + cost / 2) / total * static_cast<double>(n);
    return std::min(n - 1, static_cast<std::size_t>(mid));
  };
  ItemRange range{items, items};  // the first item of shard >= k, the first of shard > k
  double before = 0;
  for (std::size_t i = 0; i < items; ++i) {
    const double cost = std::max(point_costs[i / runs], 1e-9);
    const std::size_t s = shard_of(before, cost);
    if (s >= k && range.first == items) range.first = i;
    if (s > k) {
      range.last = i;
      break;
    }
    before += cost;
  }
  return range;
}

namespace {
// A run item's experiment and closed loop(s), kept together: the results point into neither,
// but a record and the benchmark read both.
struct ItemRun {
  sim::Experiment experiment;
  sim::SceneRun runs;
};

core::Result<ItemRun> RunItem(const SweepSpec& spec, const sim::SceneConfig& scene) {
  auto experiment = sim::CompileExperiment(scene, sim::Stage::kLoop);
  if (!experiment.ok()) return experiment.error();
  auto runs = sim::RunSceneWithTwin(*experiment, spec.reference);
  if (!runs.ok()) return runs.error();
  return ItemRun{std::move(*experiment), std::move(*runs)};
}
}  // namespace

core::Result<std::string> RunSweepItem(const SweepSpec& spec, std::size_t item) {
  const std::size_t p = item / spec.runs();
  auto scene = sim::LoadScene(spec.base, spec.ItemOverrides(item));
  if (!scene.ok()) return scene.error();
  scene->scenario.table.threads = 1;  // the items are the parallel work
  ordered_json record = {{"item", item}, {"point", p}};
  if (spec.compute == SweepCompute::kTable) {
    auto model = sim::SceneTableModel(*scene);
    if (!model.ok()) return model.error();
    const control::QocTable table = control::ComputeQocTable(*model);
    record["table_csv"] = control::TableToCsv(table);
    return record.dump();
  }
  if (spec.compute == SweepCompute::kPlan) {
    if (scene->scenario.PerPacketDelays()) {
      return BadInput("a measured or replayed link has no slot plan: use compute run or table",
                      AtKey("compute"));
    }
    auto experiment = sim::CompileExperiment(*scene, sim::Stage::kPlan);
    if (!experiment.ok()) return experiment.error();
    scheduler::SlotPlan plan = experiment->plan;
    plan.solve_ms = 0;  // the one part that changes from one identical solve to the next
    record["plan"] = core::JsonObject(PlanSummaryColumns(), {experiment->problem.scheme, &plan});
    record["plan_json"] = scheduler::PlanToJson(experiment->problem, plan);
    return record.dump();
  }
  auto run = RunItem(spec, *scene);
  if (!run.ok()) return run.error();
  const sim::ClosedLoopResult& result = run->runs.result;
  record["seed"] = scene->seed();
  record["fleet"] = sim::FleetMetrics(run->experiment, result, run->runs.twin());
  record["plan"] = {{"objective", run->experiment.plan.objective},
                    {"status", scheduler::ToString(run->experiment.plan.status)}};
  if (spec.curves) {
    const sim::DisagreementCurve c = sim::DisagreementCurves(result);
    record["curve"] = {{"t", c.t}, {"mean", c.mean}};
  }
  return record.dump();
}

core::Result<SweepRunValues> RunSweepValues(const SweepSpec& spec, std::size_t item) {
  if (spec.compute != SweepCompute::kRun) return BadInput("needs compute: run", AtKey("compute"));
  auto scene = sim::LoadScene(spec.base, spec.ItemOverrides(item));
  if (!scene.ok()) return scene.error();
  scene->scenario.table.threads = 1;
  auto run = RunItem(spec, *scene);
  if (!run.ok()) return run.error();
  SweepRunValues v;
  const sim::FleetRow row = sim::MakeFleetRow(run->runs.result, run->runs.twin());
  for (const auto& c : sim::FleetMetricColumns()) v.fleet.push_back(c.value(row));
  v.plan_objective = run->experiment.plan.objective;
  return v;
}

const core::Columns<PlanSummary>& PlanSummaryColumns() {
  using core::Cell, core::CellKind;
  using P = PlanSummary;
  auto mean = [](const P& p, auto of) {
    double sum = 0;
    for (const auto& r : p.plan->robots) sum += of(r);
    return Cell(sum / std::max<double>(1, static_cast<double>(p.plan->robots.size())));
  };
  static const core::Columns<PlanSummary> columns = {
      {"scheme", "", CellKind::kInteger, "the scheduling scheme (1-4)",
       [](const P& p) { return core::Integer(static_cast<int>(p.scheme)); }},
      {"objective", "", CellKind::kNumber, "the plan's total QoC",
       [](const P& p) { return Cell(p.plan->objective); }},
      {"status", "", CellKind::kText, "the plan's status",
       [](const P& p) { return Cell(std::string(scheduler::ToString(p.plan->status))); }},
      {"solver", "", CellKind::kText, "the solver that planned it",
       [](const P& p) { return Cell(p.plan->solver); }},
      {"gap", "", CellKind::kNumber, "the solver's relative optimality gap",
       [](const P& p) { return Cell(p.plan->gap); }},
      {"s0", "", CellKind::kInteger, "the plan's s0",
       [](const P& p) { return core::Integer(p.plan->s0); }},
      {"su", "", CellKind::kInteger, "the plan's su",
       [](const P& p) { return core::Integer(p.plan->su); }},
      {"q_mean", "", CellKind::kNumber, "mean planned q over robots",
       [mean](const P& p) { return mean(p, [](const scheduler::RobotPlan& r) { return r.q; }); }},
      {"d_e2e_mean_ms", "ms", CellKind::kNumber, "mean planned d_e2e over robots",
       [mean](const P& p) {
         return mean(p, [](const scheduler::RobotPlan& r) { return core::ToMs(r.d_e2e_ns); });
       }},
  };
  return columns;
}

core::Result<std::size_t> RecordItem(std::string_view record) {
  constexpr std::string_view prefix = "{\"item\":";
  std::size_t item = 0;
  if (record.substr(0, prefix.size()) == prefix) {
    const char* from = record.data() + prefix.size();
    const auto r = std::from_chars(from, record.data() + record.size(), item);
    if (r.ec == std::errc() && r.ptr != from && *r.ptr == ',') return item;
  }
  return BadInput("not a sweep record (it does not begin {\"item\":N,)");
}

// A point's curves.csv from its runs' records (each with its mean disagreement curve).
std::string PointCurves(const std::vector<ordered_json>& items) {
  std::vector<std::uint64_t> seeds;
  for (const auto& j : items) seeds.push_back(j["seed"].get<std::uint64_t>());
  const ordered_json& t = items[0]["curve"]["t"];
  std::vector<CurveSample> samples(t.size());
  for (std::size_t s = 0; s < t.size(); ++s) {
    samples[s].t_s = t[s].get<double>();
    for (const auto& j : items) {
      const auto& mean = j["curve"]["mean"];
      samples[s].per_run.push_back(s < mean.size() && mean[s].is_number() ? mean[s].get<double>()
                                                                          : std::nan(""));
    }
  }
  return core::Csv(CurveColumns(seeds), samples);
}

core::Result<SweepSummary> WriteSweepResults(
    const SweepSpec& spec, const std::function<core::Result<std::string>(std::size_t)>& record,
    const OutputWriter& write) {
  const bool run = spec.compute == SweepCompute::kRun;
  const auto keys = spec.AxisKeys();
  const std::size_t points = spec.points(), runs = spec.runs();
  const int width = static_cast<int>(std::to_string(std::max<std::size_t>(points, 1) - 1).size());
  const core::Columns<PointRow> leading = PointColumns(spec), run_columns = RunPointColumns(spec);
  std::string csv;
  if (run) {
    csv = core::CsvHeader(run_columns);
  } else if (spec.compute == SweepCompute::kPlan) {
    csv = core::CsvHeader(leading) + "," + core::CsvHeader(PlanSummaryColumns());
  } else {
    csv = core::CsvHeader(leading) + "," + control::TableCsvHeader();
  }
  csv += "\n";
  SweepSummary summary;
  for (std::size_t p = 0; p < points; ++p) {
    QOCSIM_TRY(write("sweep.csv", csv, p > 0));  // the header, then each point's rows
    csv.clear();
    PointRow row{p, spec.PointValues(p)};
    const std::string prefix = core::CsvLine(leading, row);
    const std::string dir = fmt::format("points/{:0{}}/", p, width);
    ordered_json point = {{"point", p}, {"values", ordered_json::object()}};
    for (std::size_t k = 0; k < keys.size(); ++k) point["values"][keys[k]] = row.values[k];
    std::vector<ordered_json> items;
    for (std::size_t r = 0; r < runs; ++r) {
      const std::size_t i = p * runs + r;
      auto text = record(i);
      if (!text.ok()) return text.error();
      ordered_json j = ordered_json::parse(*text, nullptr, false);
      if (j.is_discarded() || !j.is_object() || j.value("item", SIZE_MAX) != i ||
          j.value("point", SIZE_MAX) != p) {
        return core::RuntimeFailure(fmt::format("the record of item {} is damaged", i));
      }
      items.push_back(std::move(j));
    }
    if (spec.compute == SweepCompute::kPlan) {
      const ordered_json& plan = items[0]["plan"];
      QOCSIM_TRY(write(dir + "plan.json", items[0].value("plan_json", ""), false));
      csv += prefix;
      // The record's plan object holds PlanSummaryColumns' cells, in their order.
      for (const auto& [k, v] : plan.items()) {
        csv += "," + (v.is_string() ? core::CsvText(v.get<std::string>()) : v.dump());
      }
      csv += "\n";
      continue;
    }
    if (!run) {
      const std::string table = items[0].value("table_csv", "");
      QOCSIM_TRY(write(dir + "table.csv", table, false));
      std::istringstream lines(table);
      std::string line;
      std::getline(lines, line);  // the header
      while (std::getline(lines, line)) csv += prefix + "," + line + "\n";
      continue;
    }
    ordered_json per_run = ordered_json::array();
    for (const auto& j : items) {
      row.diverged += j["fleet"].value("diverged", false) ? 1 : 0;
      per_run.push_back({{"seed", j["seed"]}, {"fleet", j["fleet"]}, {"plan", j["plan"]}});
    }
    row.runs = runs;
    point["runs"] = runs;
    point["diverged_runs"] = row.diverged;
    point["fleet"] = ordered_json::object();
    std::map<std::string, control::Estimate> estimates;
    for (const auto& m : SweepMetricNames()) {
      std::vector<double> samples;
      for (const auto& j : items) {
        if (j["fleet"][m].is_number()) samples.push_back(j["fleet"][m].get<double>());
      }
      // A metric some run lacks (a diverged AUC, a robot never settled) has no mean.
      const control::Estimate e =
          samples.size() == runs ? control::EstimateMean(samples) : control::Estimate{};
      estimates[m] = e;
      point["fleet"][m] = {{"mean", core::JsonNumber(e.mean)},
                           {"ci95", core::JsonNumber(e.ci95)},
                           {"runs", samples.size()}};
    }
    summary.mean.emplace_back();
    summary.ci95.emplace_back();
    for (const auto& m : spec.metrics) {
      const control::Estimate& e = estimates[m];
      row.metrics.push_back(e);
      summary.mean.back().push_back(std::isfinite(e.mean) ? e.mean : std::nan(""));
      summary.ci95.back().push_back(std::isfinite(e.ci95) ? e.ci95 : std::nan(""));
    }
    csv += core::CsvLine(run_columns, row) + "\n";
    point["per_run"] = std::move(per_run);
    QOCSIM_TRY(write(dir + "metrics.json", point.dump(2) + "\n", false));
    if (spec.curves) QOCSIM_TRY(write(dir + "curves.csv", PointCurves(items), false));
  }
  ordered_json axes = ordered_json::array();
  for (const auto& a : spec.axes) axes.push_back({{"keys", a.keys}, {"values", a.values}});
  ordered_json set = ordered_json::object();
  for (const auto& [k, v] : spec.set) set[k] = v;
  const ordered_json about = {
      {"format", 1},
      {"qocsim_version", QOCSIM_VERSION},
      {"sweep_id", SweepId(spec)},
      {"spec", "spec.yaml"},
      {"base", spec.base},
      {"compute", run                                    ? "run"
                  : spec.compute == SweepCompute::kTable ? "table"
                                                         : "plan"},
      {"set", set},
      {"axes", axes},
      {"points", points},
      {"runs_per_point", runs},
      {"seeds", spec.seeds},
      {"metrics", spec.metrics},
      {"outputs", run ? (spec.curves ? ordered_json{"metrics", "curves"} : ordered_json{"metrics"})
                      : ordered_json{spec.compute == SweepCompute::kTable ? "table" : "plan"}},
      {"reference", spec.reference},
      {"reproduce", "qocsim sweep spec.yaml --out DIR (see provenance.json for the commands run)"}};
  QOCSIM_TRY(write("sweep.csv", csv, points > 0));
  QOCSIM_TRY(write("sweep.json", about.dump(2) + "\n", false));
  QOCSIM_TRY(write("spec.yaml", spec.text, false));
  return summary;
}

core::Result<std::vector<double>> CheckSweepBudget(const SweepSpec& spec, bool yes,
                                                   const std::string& yes_name) {
  if (spec.points() > spec.max_points && !yes) {
    return core::BadInput(
        fmt::format("the spec makes {} points ({} work items), above max_points {}: pass {}, or "
                    "raise max_points in the spec",
                    spec.points(), spec.items(), spec.max_points, yes_name),
        core::AtFile(spec.source));
  }
  auto costs = PointCosts(spec);
  if (!costs.ok()) return costs.error();
  double core_seconds = 0;
  for (double c : *costs) core_seconds += c * static_cast<double>(spec.runs());
  if (core_seconds > spec.max_core_hours * 3600 && !yes) {
    return core::BadInput(
        fmt::format("the spec's {} work items are estimated at {} on one core, above "
                    "max_core_hours {}: pass {}, or raise max_core_hours in the spec",
                    spec.items(), core::FormatSeconds(core_seconds), spec.max_core_hours, yes_name),
        core::AtFile(spec.source));
  }
  return costs;
}

}  // namespace qocsim::batch
