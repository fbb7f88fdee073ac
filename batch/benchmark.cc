#include "batch/benchmark.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "batch/sweep.h"
#include "control/monte_carlo.h"
#include "core/input_file.h"
#include "core/json.h"
#include "core/parallel.h"
#include "core/resources.h"
#include "sim/experiment.h"
#include "sim/run_io.h"
#include "sim/scene.h"

namespace qocsim::batch {
namespace {

using core::AtFile;
using core::AtFlag;
using core::BadInput;
using nlohmann::ordered_json;

constexpr const char* kPlanObjective = "plan_objective";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string At(const std::string& path, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.is_null() ? path : fmt::format("{}:{}", path, m.line + 1);
}

core::Status ParseBenchmark(const YAML::Node& node, const std::string& path, Benchmark& b) {
  if (!node.IsMap())
    return BadInput("a benchmark is a mapping (name, scene, ...)", AtFile(At(path, node)));
  static const std::set<std::string> known = {"name",  "purpose", "scene",  "set",
                                              "seeds", "suite",   "metrics"};
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      return BadInput(fmt::format("{}: unknown key (known: name, purpose, scene, set, seeds, "
                                  "suite, metrics)",
                                  key),
                      AtFile(At(path, kv.first)));
    }
  }
  b.where = At(path, node);
  auto scalar = [&](const char* key, std::string& out) -> core::Status {
    const YAML::Node v = node[key];
    if (!v || !v.IsScalar() || v.Scalar().empty()) {
      return BadInput(fmt::format("{}: missing or not a value", key), AtFile(b.where));
    }
    out = v.Scalar();
    return core::Ok{};
  };
  QOCSIM_TRY(scalar("name", b.name));
  if (!std::all_of(b.name.begin(), b.name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
      })) {
    return BadInput(fmt::format("name: '{}' must be lower-case letters, digits and _", b.name),
                    AtFile(At(path, node["name"])));
  }
  QOCSIM_TRY(scalar("purpose", b.purpose));
  std::string scene;
  QOCSIM_TRY(scalar("scene", scene));
  b.scene = std::filesystem::absolute(std::filesystem::path(path).parent_path() / scene)
                .lexically_normal()
                .string();
  if (const YAML::Node set = node["set"]) {
    if (!set.IsMap()) return BadInput("set: must map scene keys to values", AtFile(At(path, set)));
    for (const auto& kv : set) {
      if (!kv.second.IsScalar()) {
        return BadInput(fmt::format("set: {}: must be a value", kv.first.as<std::string>()),
                        AtFile(At(path, kv.second)));
      }
      b.set.emplace_back(kv.first.as<std::string>(), kv.second.Scalar());
    }
  }
  std::string seeds = "5";
  if (node["seeds"]) QOCSIM_TRY(scalar("seeds", seeds));
  auto n = core::fields::Int(2, 1000).parse(seeds);
  if (!n.ok()) return BadInput("seeds: " + n.error().message, AtFile(At(path, node["seeds"])));
  b.seeds = *n;
  std::string suite;
  QOCSIM_TRY(scalar("suite", suite));
  if (suite != "quick" && suite != "full") {
    return BadInput(fmt::format("suite: '{}' is not quick or full", suite),
                    AtFile(At(path, node["suite"])));
  }
  b.quick = suite == "quick";
  const YAML::Node metrics = node["metrics"];
  if (!metrics || !metrics.IsSequence() || metrics.size() == 0) {
    return BadInput("metrics: must be a non-empty list of fleet metrics", AtFile(b.where));
  }
  const auto& names = SweepMetricNames();
  for (const auto& m : metrics) {
    const std::string name = m.IsScalar() ? m.Scalar() : "?";
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      return BadInput(fmt::format("metrics: '{}' is not a fleet metric (one of: {})", name,
                                  fmt::join(names, ", ")),
                      AtFile(At(path, m)));
    }
    if (std::count(b.metrics.begin(), b.metrics.end(), name)) {
      return BadInput(fmt::format("metrics: '{}' is listed twice", name), AtFile(At(path, m)));
    }
    b.metrics.push_back(name);
  }
  return core::Ok{};
}

std::vector<std::string> Overrides(const Benchmark& b) {
  std::vector<std::string> out;
  for (const auto& [k, v] : b.set) out.push_back(k + "=" + v);
  return out;
}

// A metric's value; NaN where it has none (a diverged run's AUC) or is not finite.
double NumberOf(const core::Cell& c) {
  if (const auto* v = std::get_if<double>(&c)) return std::isfinite(*v) ? *v : kNaN;
  if (const auto* v = std::get_if<std::int64_t>(&c)) return static_cast<double>(*v);
  return kNaN;
}

double NumberOf(const ordered_json& v) {
  return v.is_number() ? v.get<double>() : kNaN;  // null: undefined (diverged)
}

ordered_json ToJson(const Measured& m) {
  return {{"mean", core::JsonNumber(m.mean)}, {"ci95", core::JsonNumber(m.ci95)}};
}

std::string Format(const Measured& m) {
  if (std::isnan(m.mean)) return "undefined";
  return m.ci95 > 0 ? fmt::format("{:.6g} ± {:.2g}", m.mean, m.ci95)
                    : fmt::format("{:.6g}", m.mean);
}

}  // namespace

core::Result<BenchmarkSuite> LoadBenchmarkSuite(const std::string& path) {
  auto text = core::ReadYamlFile(path, core::kMiB, "benchmark suite");
  if (!text.ok()) return text.error();
  YAML::Node root;
  try {
    root = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    return BadInput(e.msg, AtFile(fmt::format("{}:{}", path, e.mark.line + 1)));
  }
  if (!root.IsMap() || !root["benchmarks"] || !root["benchmarks"].IsSequence()) {
    return BadInput("benchmarks: missing: the suite is a list of benchmarks", AtFile(path));
  }
  for (const auto& kv : root) {
    if (kv.first.as<std::string>() != "benchmarks") {
      return BadInput(
          fmt::format("{}: unknown key (known: benchmarks)", kv.first.as<std::string>()),
          AtFile(At(path, kv.first)));
    }
  }
  BenchmarkSuite suite{path, {}};
  std::set<std::string> names;
  for (const auto& node : root["benchmarks"]) {
    Benchmark b;
    QOCSIM_TRY(ParseBenchmark(node, path, b));
    if (!names.insert(b.name).second) {
      return BadInput(fmt::format("name: '{}' is used twice", b.name),
                      AtFile(At(path, node["name"])));
    }
    // The scene with its overrides, compiled: a bad key or value is refused before any run.
    auto scene = sim::LoadScene(b.scene, Overrides(b));
    if (scene.ok()) {
      auto compiled = sim::CompileExperiment(*scene, sim::Stage::kModel);
      if (!compiled.ok()) scene = compiled.error();
    }
    if (!scene.ok()) {
      return BadInput(fmt::format("{}: {}", b.name, scene.error().What()), AtFile(b.where));
    }
    suite.benchmarks.push_back(std::move(b));
  }
  if (suite.benchmarks.empty()) return BadInput("benchmarks: the list is empty", AtFile(path));
  return suite;
}

core::Result<std::vector<const Benchmark*>> SelectBenchmarks(const BenchmarkSuite& suite,
                                                             const std::string& suite_name,
                                                             const std::string& only) {
  if (suite_name != "quick" && suite_name != "full") {
    return BadInput(fmt::format("'{}' is not a suite (quick or full)", suite_name),
                    AtFlag("--suite"));
  }
  std::vector<const Benchmark*> out;
  for (const Benchmark& b : suite.benchmarks) {
    if (!only.empty() ? b.name == only : (suite_name == "full" || b.quick)) out.push_back(&b);
  }
  if (!only.empty() && out.empty()) {
    std::vector<std::string> names;
    for (const Benchmark& b : suite.benchmarks) names.push_back(b.name);
    return BadInput(fmt::format("'{}' is not a benchmark of {} (one of: {})", only, suite.path,
                                fmt::join(names, ", ")),
                    AtFlag("--only"));
  }
  return out;
}

core::Result<BenchmarkResult> RunBenchmark(const Benchmark& b, unsigned threads,
                                           const std::function<void()>& progress) {
  auto scene = sim::LoadScene(b.scene, Overrides(b));
  if (!scene.ok()) return scene.error();
  SweepSpec spec;  // one point, the seeds: each item is `qocsim run --seed s --no-reference`
  spec.base = b.scene;
  spec.set = b.set;
  spec.metrics = b.metrics;
  for (int s = 1; s <= b.seeds; ++s) spec.seeds.push_back(static_cast<std::uint64_t>(s));
  const std::size_t items = spec.items();
  std::vector<core::Result<SweepRunValues>> runs(items, core::BadInput("not run"));
  std::vector<double> wall(items, 0.0);
  core::ResetPeakResident();  // this benchmark's peak, not the suite's so far
  core::ParallelFor(
      items, threads,
      [&](std::size_t i) {
        const auto start = std::chrono::steady_clock::now();
        runs[i] = RunSweepValues(spec, i);
        wall[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      },
      [&](std::size_t) {
        if (progress) progress();
      });
  BenchmarkResult r;
  r.name = b.name;
  r.seeds = b.seeds;
  r.robots = scene->robots_count();
  // Each asked metric's place in the fleet list (the suite's reader checked the names).
  const auto& fleet = sim::FleetMetricColumns();
  std::vector<std::size_t> column;
  for (const std::string& m : b.metrics) {
    column.push_back(static_cast<std::size_t>(
        std::find_if(fleet.begin(), fleet.end(), [&](const auto& c) { return c.name == m; }) -
        fleet.begin()));
  }
  std::map<std::string, std::vector<double>> samples;
  for (const auto& values : runs) {
    if (!values.ok()) return values.error();
    for (std::size_t k = 0; k < b.metrics.size(); ++k) {
      samples[b.metrics[k]].push_back(NumberOf(values->fleet.at(column[k])));
    }
    samples[kPlanObjective].push_back(values->plan_objective);
  }
  for (const auto& [name, values] : samples) {
    if (std::any_of(values.begin(), values.end(), [](double v) { return std::isnan(v); })) {
      r.metrics[name] = {kNaN, kNaN};
      continue;
    }
    const control::Estimate e = control::EstimateMean(values);
    r.metrics[name] = {e.mean, e.ci95};
  }
  double total_wall = 0;
  for (double w : wall) total_wall += w;
  const double horizon_s = core::ToSeconds(scene->horizon_ns());
  const double periods = std::floor(static_cast<double>(scene->horizon_ns()) /
                                    static_cast<double>(scene->scenario.cell.grid.period_ns));
  r.real_time_factor = horizon_s * static_cast<double>(items) / total_wall;
  r.us_per_robot_period =
      total_wall * 1e6 / (static_cast<double>(items) * r.robots * std::max(1.0, periods));
  r.peak_rss_mib = core::PeakResidentBytes() / static_cast<double>(core::kMiB);
  return r;
}

core::Result<BenchmarkReference> LoadBenchmarkReference(const std::string& path,
                                                        const BenchmarkSuite& suite) {
  auto text = core::ReadInputFile(path, 16 * core::kMiB, "benchmark reference");
  if (!text.ok()) return text.error();
  const ordered_json doc = ordered_json::parse(*text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return BadInput("is not a JSON object", AtFile(path));
  for (const char* key : {"machine", "qocsim_version", "benchmarks"}) {
    if (!doc.contains(key)) return BadInput(fmt::format("{}: missing", key), AtFile(path));
  }
  if (!doc["benchmarks"].is_object())
    return BadInput("benchmarks: must be an object", AtFile(path));
  BenchmarkReference ref;
  ref.machine = doc["machine"].is_string() ? doc["machine"].get<std::string>() : "";
  ref.qocsim_version =
      doc["qocsim_version"].is_string() ? doc["qocsim_version"].get<std::string>() : "";
  const ordered_json& all = doc["benchmarks"];
  for (const auto& item : all.items()) {
    const std::string& name = item.key();  // not a structured binding: a lambda captures it
    if (std::none_of(suite.benchmarks.begin(), suite.benchmarks.end(),
                     [&](const Benchmark& b) { return b.name == name; })) {
      return BadInput(fmt::format("benchmarks: '{}' is not a benchmark of {}", name, suite.path),
                      AtFile(path));
    }
  }
  for (const Benchmark& b : suite.benchmarks) {
    const std::string at = "benchmarks." + b.name;
    if (!all.contains(b.name)) {
      return BadInput(fmt::format("{}: missing (the suite has it; regenerate the reference)", at),
                      AtFile(path));
    }
    const ordered_json& e = all[b.name];
    if (!e.is_object() || !e.contains("seeds") || !e["seeds"].is_number_integer() ||
        !e.contains("metrics") || !e["metrics"].is_object() || !e.contains("performance") ||
        !e["performance"].is_object()) {
      return BadInput(fmt::format("{}: must have seeds, metrics and performance", at),
                      AtFile(path));
    }
    BenchmarkResult r;
    r.name = b.name;
    r.seeds = e["seeds"].get<int>();
    if (r.seeds != b.seeds) {
      return BadInput(
          fmt::format("{}.seeds: {} in the reference, {} in the suite", at, r.seeds, b.seeds),
          AtFile(path));
    }
    std::set<std::string> expected(b.metrics.begin(), b.metrics.end());
    expected.insert(kPlanObjective);
    for (const auto& [metric, value] : e["metrics"].items()) {
      if (!expected.count(metric)) {
        return BadInput(fmt::format("{}.metrics.{}: not a metric of the benchmark", at, metric),
                        AtFile(path));
      }
      const bool ok = value.is_object() && value.size() == 2 && value.contains("mean") &&
                      value.contains("ci95") &&
                      (value["mean"].is_number() || value["mean"].is_null()) &&
                      (value["ci95"].is_number() || value["ci95"].is_null());
      if (!ok) {
        return BadInput(
            fmt::format("{}.metrics.{}: must be {{\"mean\": x, \"ci95\": y}}", at, metric),
            AtFile(path));
      }
      r.metrics[metric] = {NumberOf(value["mean"]), NumberOf(value["ci95"])};
    }
    for (const std::string& m : expected) {
      if (!r.metrics.count(m)) {
        return BadInput(fmt::format("{}.metrics.{}: missing", at, m), AtFile(path));
      }
    }
    const ordered_json& p = e["performance"];
    r.real_time_factor = NumberOf(p.value("real_time_factor", ordered_json()));
    r.us_per_robot_period = NumberOf(p.value("us_per_robot_period", ordered_json()));
    r.peak_rss_mib = NumberOf(p.value("peak_rss_mib", ordered_json()));
    ref.results[b.name] = std::move(r);
  }
  return ref;
}

std::string BenchmarkReferenceJson(const std::vector<BenchmarkResult>& results,
                                   const std::string& machine) {
  ordered_json all = ordered_json::object();
  for (const BenchmarkResult& r : results) {
    ordered_json metrics = ordered_json::object();
    for (const auto& [name, m] : r.metrics) metrics[name] = ToJson(m);
    all[r.name] = {{"seeds", r.seeds},
                   {"robots", r.robots},
                   {"metrics", metrics},
                   {"performance",
                    {{"real_time_factor", core::JsonNumber(r.real_time_factor)},
                     {"us_per_robot_period", core::JsonNumber(r.us_per_robot_period)},
                     {"peak_rss_mib", core::JsonNumber(r.peak_rss_mib)}}}};
  }
  return ordered_json{{"qocsim_version", QOCSIM_VERSION}, {"machine", machine}, {"benchmarks", all}}
             .dump(2) +
         "\n";
}

double MetricVerdict::Deviation() const {
  const bool now_nan = std::isnan(now.mean), ref_nan = std::isnan(reference.mean);
  if (now_nan || ref_nan) return now_nan == ref_nan ? 0.0 : kInf;
  return std::abs(now.mean - reference.mean) / tolerance;
}

BenchmarkVerdict Compare(const BenchmarkResult& now, const BenchmarkResult& reference) {
  BenchmarkVerdict v;
  v.result = now;
  for (const auto& [name, ref] : reference.metrics) {
    MetricVerdict m;
    m.metric = name;
    m.reference = ref;
    const auto found = now.metrics.find(name);
    m.now = found == now.metrics.end() ? Measured{kNaN, kNaN} : found->second;
    if (!std::isnan(m.now.mean) && !std::isnan(ref.mean)) {
      m.tolerance = std::hypot(m.now.ci95, ref.ci95);
      if (m.tolerance == 0) m.tolerance = 1e-9 * std::max(1.0, std::abs(ref.mean));
    }
    m.regressed = m.Deviation() > 1.0;
    v.regressed = v.regressed || m.regressed;
    v.metrics.push_back(m);
  }
  v.rtf_ratio = now.real_time_factor / reference.real_time_factor;
  v.time_ratio = now.us_per_robot_period / reference.us_per_robot_period;
  return v;
}

std::string BenchmarkJson(const std::vector<BenchmarkVerdict>& verdicts,
                          const BenchmarkReference& reference, const std::string& machine) {
  ordered_json list = ordered_json::array();
  bool regressed = false;
  for (const BenchmarkVerdict& v : verdicts) {
    ordered_json metrics = ordered_json::array();
    for (const MetricVerdict& m : v.metrics) {
      metrics.push_back({{"metric", m.metric},
                         {"now", ToJson(m.now)},
                         {"reference", ToJson(m.reference)},
                         {"tolerance", core::JsonNumber(m.tolerance)},
                         {"deviation", core::JsonNumber(m.Deviation())},
                         {"verdict", m.regressed ? "regressed" : "ok"}});
    }
    regressed = regressed || v.regressed;
    list.push_back({{"benchmark", v.result.name},
                    {"verdict", v.regressed ? "regressed" : "ok"},
                    {"seeds", v.result.seeds},
                    {"robots", v.result.robots},
                    {"metrics", metrics},
                    {"performance",
                     {{"real_time_factor", core::JsonNumber(v.result.real_time_factor)},
                      {"us_per_robot_period", core::JsonNumber(v.result.us_per_robot_period)},
                      {"peak_rss_mib", core::JsonNumber(v.result.peak_rss_mib)},
                      {"real_time_factor_ratio", core::JsonNumber(v.rtf_ratio)},
                      {"time_ratio", core::JsonNumber(v.time_ratio)}}}});
  }
  return ordered_json{{"qocsim_version", QOCSIM_VERSION},
                      {"verdict", regressed ? "regressed" : "ok"},
                      {"machine", machine},
                      {"reference_machine", reference.machine},
                      {"reference_version", reference.qocsim_version},
                      {"benchmarks", list}}
             .dump(2) +
         "\n";
}

std::string BenchmarkMarkdown(const std::vector<BenchmarkVerdict>& verdicts,
                              const BenchmarkReference& reference, const std::string& machine) {
  std::size_t regressed = 0;
  for (const auto& v : verdicts) regressed += v.regressed ? 1 : 0;
  std::string md = fmt::format(
      "# qocsim benchmark\n\n{} of {} benchmarks regressed. A metric regresses when it differs "
      "from its reference by more than the combined 95% CIs (1e-9 relative where both are "
      "exact). Performance is reported as ratios, not judged.\n\n"
      "- this machine: {}\n- the reference's: {} (qocsim {})\n\n"
      "| benchmark | verdict | robots | seeds | real-time factor | ratio to reference | us per "
      "robot-period | ratio | peak RSS [MiB] |\n|---|---|---|---|---|---|---|---|---|\n",
      regressed, verdicts.size(), machine, reference.machine, reference.qocsim_version);
  for (const auto& v : verdicts) {
    const BenchmarkResult& r = v.result;
    md +=
        fmt::format("| {} | {} | {} | {} | {:.4g} | {:.3g} | {:.4g} | {:.3g} | {:.1f} |\n", r.name,
                    v.regressed ? "**regressed**" : "ok", r.robots, r.seeds, r.real_time_factor,
                    v.rtf_ratio, r.us_per_robot_period, v.time_ratio, r.peak_rss_mib);
  }
  for (const auto& v : verdicts) {
    md += fmt::format(
        "\n## {}\n\n| metric | now | reference | tolerance | verdict |\n"
        "|---|---|---|---|---|\n",
        v.result.name);
    for (const MetricVerdict& m : v.metrics) {
      md += fmt::format("| {} | {} | {} | {:.3g} | {} |\n", m.metric, Format(m.now),
                        Format(m.reference), m.tolerance, m.regressed ? "**regressed**" : "ok");
    }
  }
  return md;
}

std::string DescribeMachine() {
  std::string model = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kib = 0;
  meminfo >> key >> kib;
  return fmt::format("{}, {} cores, {:.0f} GiB", model, std::thread::hardware_concurrency(),
                     kib / (1024.0 * 1024.0));
}

}  // namespace qocsim::batch
