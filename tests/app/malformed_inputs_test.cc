// The catalogue of malformed inputs: every scene key, every --set key, every value flag of every
// command, and every file qocsim reads (scene, layout, histogram, recording, trajectory, mesh,
// output directories), each given something wrong. Each case asserts the exit code (2), that the
// message names what is wrong (the flag, the key with its file:line, or the file), and that
// nothing was written: no output directory, no file beside the inputs.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "sim/scene.h"
#include "tests/app/qocsim_process.h"

namespace {
namespace fs = std::filesystem;

constexpr const char* kFifo = "<fifo>";          // a file content that makes the file a FIFO
constexpr const char* kDangling = "<dangling>";  // ... a link to nothing

struct BadInput {
  std::string name;  // [A-Za-z0-9_] only: a test name
  std::string args;  // {dir}: the case's directory; {out}: an output directory that must not appear
  std::vector<std::pair<std::string, std::string>> files;  // written into {dir} first
  std::string expect;                                      // in the message, after substitution
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.args; }

using qocsim::testing::Outcome;
using qocsim::testing::Qocsim;

std::string Substitute(std::string s, const fs::path& dir) {
  s = std::regex_replace(s, std::regex("\\{out\\}"), (dir / "out").string());
  return std::regex_replace(s, std::regex("\\{dir\\}"), dir.string());
}

std::string Identifier(std::string s) {
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return s;
}

// A small, quick scene: if a case were wrongly accepted, it would finish, not hang.
const char* kScene =
    "robots:\n  count: 4\n  square: 4\ncontroller:\n  kappa: 2\nscheduler:\n  table_runs: 3\n"
    "simulation:\n  horizon: 0.2s\n";
const char* kSpec =
    "base: scene.yaml\naxes:\n  - key: controller.kappa\n    values: [1, 2]\nseeds: [1, 2]\n";
const char* kRecording =
    "{\"robots\": 2, \"frames\": 2, \"consensus_point\": [0, 0], \"offsets\": [], "
    "\"slot_types\": \"UUUDDUUUDDUUUDDUUUDD\", \"slot_ns\": 500000, \"period_ns\": 10000000, "
    "\"sample_offset_ns\": 1000000, \"agv_size_m\": [0.89, 0.58, 0.35]}\n";
const char* kTrajectory =
    "t_s,robot,x_m,y_m,yaw_rad,lost\n0,0,1,1,0,0\n0,1,-1,-1,0,0\n0.1,0,0.5,0.5,0,0\n"
    "0.1,1,-0.5,-0.5,0,1\n";
// Format 2: the body pose columns, labels, wheels, plan slots and period losses.
const std::string kRecording2 = std::string("{\"format\": 2, ") + (kRecording + 1) +
                                "";  // completed below (the closing brace replaced)
const std::string kRecording2Fields =
    ", \"scene\": \"s\", \"model\": \"wheeled\", \"scheme\": \"max_qoc\", "
    "\"reliability_rule\": \"alloc\", \"lookahead_m\": 0.3, "
    "\"wheels_m\": [[0, 0.18, 0, 0.1, 0.06]], \"ul_slots\": [[0], [1]], "
    "\"dl_slots\": [[3], [4]], \"period_losses\": {\"uplink\": [0, 1], \"late\": [0, 0], "
    "\"downlink\": [1, 0]}}\n";
const char* kTrajectory2 =
    "t_s,robot,x_m,y_m,yaw_rad,lost,body_x_m,body_y_m,body_z_m,body_roll_rad,body_pitch_rad,"
    "body_yaw_rad\n0,0,1,1,0,0,0.7,1,0.1,0,0,0\n0,1,-1,-1,0,0,-1.3,-1,0.1,0,0,0\n"
    "0.1,0,0.5,0.5,0,0,0.2,0.5,0.1,0,0,0\n0.1,1,-0.5,-0.5,0,1,-0.8,-0.5,0.1,0,0,0\n";
const char* kHistogramHeader = "lower_ms,upper_ms,weight\n";

// The value flags of a command, from its --help (so a new flag is covered by the catalogue).
std::vector<std::string> ValueFlags(const std::string& command) {
  const Outcome help = Qocsim(command + " --help");
  std::vector<std::string> flags;
  std::istringstream in(help.output);
  std::string line;
  const std::regex flag("^  (--[a-z0-9-]+) [A-Z]+");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, flag)) flags.push_back(m[1]);
  }
  return flags;
}

// Scene keys: each given a map where a value belongs, in the file (named with its file:line) and
// each given a nonsense value with --set (named as --set KEY).
void AddSceneKeyCases(std::vector<BadInput>& cases) {
  std::istringstream keys(qocsim::sim::SceneKeys());
  std::string line;
  while (std::getline(keys, line)) {
    const std::string key = line.substr(0, line.find('\t'));
    std::vector<std::string> parts;
    for (std::size_t start = 0;;) {
      const std::size_t dot = key.find('.', start);
      parts.push_back(key.substr(start, dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    std::string yaml;
    for (std::size_t d = 0; d < parts.size(); ++d) {
      yaml += std::string(2 * d, ' ') + parts[d] + (d + 1 < parts.size() ? ":\n" : ": {x: 1}\n");
    }
    cases.push_back({"scene_" + Identifier(key),
                     "run {dir}/scene.yaml --out {out}",
                     {{"scene.yaml", yaml}},
                     "scene.yaml:" + std::to_string(parts.size()) + ": " + key});
    std::string needs;  // what makes the key read at all
    if (key == "robots.csv") needs = " --set robots.layout=csv";
    if (key == "network.backhaul.histogram") needs = " --set network.backhaul.law=empirical";
    cases.push_back({"set_" + Identifier(key),
                     "run {dir}/scene.yaml" + needs + " --set '" + key + "=%bad%' --out {out}",
                     {{"scene.yaml", kScene}},
                     "--set " + key});
  }
}

// Every value flag of every command given a value it cannot take. Paths are free text (they get
// their own cases below); --set is covered per key.
void AddFlagCases(std::vector<BadInput>& cases) {
  const std::set<std::string> free_text{"--out", "--video", "--frames", "--set"};
  struct Command {
    std::string name, before, after;
    std::vector<std::pair<std::string, std::string>> files;
  };
  const std::vector<Command> commands{
      {"table", "", " --out {out}", {}},
      {"stability", "", " --out {out}", {}},
      {"dimension", "", "", {}},
      {"tbs", "", "", {}},
      {"schedule", "", " --out {out}/plan.json", {}},
      {"paper", "", " --out {out}", {}},
      {"run", " {dir}/scene.yaml", " --out {out}", {{"scene.yaml", kScene}}},
      {"ablation", " {dir}/scene.yaml", " --out {out}", {{"scene.yaml", kScene}}},
      {"validity", " {dir}/scene.yaml", " --out {out}", {{"scene.yaml", kScene}}},
      {"sweep", " {dir}/spec.yaml", " --out {out}", {{"scene.yaml", kScene}, {"spec.yaml", kSpec}}},
      {"render",
       " {dir}/rec",
       " --frames {out}",
       {{"rec/recording.json", kRecording}, {"rec/trajectory.csv", kTrajectory}}},
  };
  for (const Command& c : commands) {
    for (const std::string& flag : ValueFlags(c.name)) {
      if (free_text.count(flag)) continue;
      cases.push_back({"flag_" + c.name + "_" + Identifier(flag.substr(2)),
                       c.name + c.before + " " + flag + " '%bad%'" + c.after, c.files, flag});
    }
  }
}

// Sweep specs (docs/sweeps.md) and the sweep's own flags: each names the spec's line or the flag.
void AddSweepCases(std::vector<BadInput>& cases) {
  auto spec = [&](const std::string& name, const std::string& text, const std::string& expect,
                  const std::string& flags = "") {
    cases.push_back({"sweep_" + name,
                     "sweep {dir}/spec.yaml" + flags + " --out {out}",
                     {{"scene.yaml", kScene}, {"spec.yaml", text}},
                     expect});
  };
  const std::string axis = "axes:\n  - key: controller.kappa\n    values: [1, 2]\n";
  spec("not_yaml", "base: [\n", "{dir}/spec.yaml:");
  spec("no_base", axis, "base: missing");
  spec("work_above_max_core_hours",
       "base: scene.yaml\n" + axis + "seeds: {from: 1, count: 10000000}\n",
       "above max_core_hours 12: pass --yes");
  spec("max_core_hours_zero", "base: scene.yaml\n" + axis + "max_core_hours: 0\n",
       "max_core_hours: must be a number of hours > 0");
  spec("base_missing_file", "base: nowhere.yaml\n" + axis, "base:");
  spec("unknown_top_key", "base: scene.yaml\nfoo: 1\n" + axis,
       "{dir}/spec.yaml:2: foo: unknown key");
  spec("no_axes", "base: scene.yaml\n", "axes: missing");
  spec("empty_axes", "base: scene.yaml\naxes: []\n", "{dir}/spec.yaml:2: axes:");
  spec("unknown_scene_key", "base: scene.yaml\naxes:\n  - key: controller.kapa\n    values: [1]\n",
       "{dir}/spec.yaml:3: axes[0].key: 'controller.kapa' is not a scene key");
  spec("empty_values", "base: scene.yaml\naxes:\n  - key: controller.kappa\n    values: []\n",
       "{dir}/spec.yaml:4: axes[0].values: must be a non-empty list");
  spec("bad_value", "base: scene.yaml\naxes:\n  - key: controller.kappa\n    values: [1, -3]\n",
       "{dir}/spec.yaml:4: axes[0] value -3: controller.kappa");
  spec("key_twice",
       "base: scene.yaml\nset: {controller.kappa: 1}\naxes:\n  - key: controller.kappa\n    "
       "values: [1]\n",
       "{dir}/spec.yaml:4: axes[0].key: 'controller.kappa' is given twice");
  spec("range_backwards",
       "base: scene.yaml\naxes:\n  - key: controller.kappa\n    range: {from: 2, to: 1, step: "
       "0.5}\n",
       "{dir}/spec.yaml:4: axes[0].range: to (1) is below from (2)");
  spec("range_zero_step",
       "base: scene.yaml\naxes:\n  - key: controller.kappa\n    range: {from: 1, to: 2, step: 0}\n",
       "axes[0].range.step: must be > 0");
  spec("zip_lengths",
       "base: scene.yaml\naxes:\n  - zip:\n      - {key: network.q_ul, values: [0.9, 0.99]}\n  "
       "    - {key: network.q_dl, values: [0.9]}\n",
       "{dir}/spec.yaml:5: axes[0].zip[1]: 1 values, but the zip's first axis has 2");
  spec("seeds_empty", "base: scene.yaml\n" + axis + "seeds: []\n",
       "{dir}/spec.yaml:5: seeds: must not be empty");
  spec("seeds_negative", "base: scene.yaml\n" + axis + "seeds: [1, -2]\n",
       "seeds[1]: '-2' is not a whole number");
  spec("seeds_twice", "base: scene.yaml\n" + axis + "seeds: [3, 3]\n",
       "seeds[1]: 3 is given twice");
  spec("unknown_metric", "base: scene.yaml\n" + axis + "metrics: [fleet_aux]\n",
       "{dir}/spec.yaml:5: metrics: 'fleet_aux' is not a fleet metric");
  spec("table_with_seeds", "base: scene.yaml\ncompute: table\n" + axis + "seeds: [1]\n",
       "seeds: a table or a plan is one item per point");
  spec("unknown_compute", "base: scene.yaml\ncompute: walk\n" + axis,
       "{dir}/spec.yaml:2: compute:");
  spec("too_many_points", "base: scene.yaml\nmax_points: 1\n" + axis,
       "above max_points 1: pass --yes");
  spec("shard_k_equals_n", std::string(kSpec), "--shard", " --shard 2/2");
  spec("shard_zero_n", std::string(kSpec), "--shard", " --shard 0/0");
  spec("shard_not_k_of_n", std::string(kSpec), "--shard", " --shard 1");
  spec("slurm_bad_time", std::string(kSpec), "--time", " --slurm --time 1:99:00");
  spec("slurm_bad_partition", std::string(kSpec), "--partition", " --slurm --partition 'a b'");
  spec("slurm_array_too_large", std::string(kSpec), "--array-size", " --slurm --array-size 5000");
  spec("slurm_more_tasks_than_items", std::string(kSpec), "--array-size",
       " --slurm --array-size 5");
  spec("slurm_with_shard", std::string(kSpec), "--shard", " --slurm --shard 0/2");
  spec("submit_without_slurm", std::string(kSpec), "--submit", " --submit");
  spec("cpus_without_slurm", std::string(kSpec), "--cpus", " --cpus 2");
  spec("fifo", kFifo, "{dir}/spec.yaml");
  cases.push_back({"sweep_plan_of_a_measured_link",
                   "sweep {dir}/spec.yaml --out {out}",
                   {{"scene.yaml", std::string(kScene) + "network:\n  link: measured\n"},
                    {"spec.yaml", "base: scene.yaml\ncompute: plan\n" + axis}},
                   "compute: plan, but"});
}

// The readers of files, the numbers that would wrap, the output paths.
void AddFileCases(std::vector<BadInput>& cases) {
  const std::string run = "run {dir}/scene.yaml --out {out}";
  auto scene = [](const std::string& extra) { return std::string(kScene) + extra; };
  auto emp = [&](const std::string& name, const std::string& histogram, const std::string& expect) {
    cases.push_back({"histogram_" + name,
                     "table --law empirical --histogram {dir}/h.csv --curve deterministic "
                     "--out {out}",
                     {{"h.csv", histogram}},
                     expect});
  };
  const std::string h = kHistogramHeader;
  emp("no_header", "0,1,1\n", "{dir}/h.csv:1");
  emp("header_extra_column", "lower_ms,upper_ms,weight,note\n0,1,1\n", "{dir}/h.csv:1");
  emp("text_value", h + "0,one,1\n", "{dir}/h.csv:2");
  emp("extra_column", h + "0,1,1,7\n", "{dir}/h.csv:2");
  emp("unit_suffix", h + "0,1ms,1\n", "{dir}/h.csv:2");
  emp("missing_column", h + "0,1\n", "{dir}/h.csv:2");
  emp("nan_weight", h + "0,1,nan\n", "{dir}/h.csv:2");
  emp("inf_upper", h + "0,inf,1\n", "{dir}/h.csv:2");
  emp("negative_weight", h + "0,1,-1\n", "{dir}/h.csv:2");
  emp("inverted_bin", h + "2,1,1\n", "{dir}/h.csv:2");  // a bin of zero width is an atom
  emp("negative_lower", h + "-1,1,1\n", "{dir}/h.csv:2");
  emp("overlapping_bins", h + "0,2,1\n1,3,1\n", "{dir}/h.csv:3");
  emp("decreasing_bins", h + "2,3,1\n0,1,1\n", "{dir}/h.csv:3");
  emp("all_zero", h + "0,1,0\n1,2,0\n", "no bins with positive weight");
  emp("overflowing_total", h + "0,1,1e308\n1,2,1e308\n", "add up to more");
  emp("empty_file", "", "no bins");
  emp("fifo", kFifo, "{dir}/h.csv");
  // The measured formats and their units (docs/model.md §4b), through a measured scene.
  const std::string measured =
      "robots:\n  count: 2\n  square: 4\ncontroller:\n  kappa: 2\nscheduler:\n  table_runs: "
      "3\nsimulation:\n  horizon: 0.05s\nnetwork:\n  link: measured\n  uplink:\n    law: "
      "empirical\n    histogram: u.txt\n";
  auto up = [&](const std::string& name, const std::string& extra, const std::string& file,
                const std::string& expect) {
    cases.push_back(
        {"measured_" + name, run, {{"scene.yaml", measured + extra}, {"u.txt", file}}, expect});
  };
  up("no_unit", "", "1 0.5\n2 0\n", "set unit");
  up("unsorted_two_column", "    unit: ms\n", "3 0.5\n1 0.5\n2 0\n", "{dir}/u.txt:1");
  up("last_row_not_closing", "    unit: ms\n", "1 0.5\n2 0.5\n", "{dir}/u.txt:2");
  up("nan_sample", "    unit: ms\n    format: samples\n", "1\nnan\n", "{dir}/u.txt:2");
  up("negative_sample", "    unit: ms\n    format: samples\n", "1\n-2\n", "{dir}/u.txt:2");
  up("xml_unknown_unit", "",
     "<histogram><bin low=\"1ms\">1</bin><bin low=\"2m\">0</bin>"
     "</histogram>",
     "unknown time unit");
  up("counts_three_columns", "    unit: us\n    format: counts_csv\n", "h\n1,0,2\n",
     "{dir}/u.txt:2");
  up("fifo", "    unit: ms\n", kFifo, "{dir}/u.txt");
  up("unknown_format", "    unit: ms\n    format: pcap\n", "1 1\n2 0\n", "network.uplink.format");
  up("unknown_unit", "    unit: minutes\n", "1 1\n2 0\n", "network.uplink.unit");
  const std::string tiny_measured =
      "robots:\n  count: 2\nnetwork:\n  link: measured\nsimulation:\n  horizon: 0.05s\n";
  cases.push_back({"trace_replaces_metrics",
                   "run {dir}/scene.yaml --out {out} --trace {out}/metrics.json",
                   {{"scene.yaml", tiny_measured}},
                   "--trace: would replace the run's own metrics.json"});
  cases.push_back({"trace_is_the_output_directory",
                   "run {dir}/scene.yaml --out {out} --trace {out}",
                   {{"scene.yaml", tiny_measured}},
                   "--trace"});
  cases.push_back({"scheme_on_a_measured_scene",
                   run,
                   {{"scene.yaml",
                     "robots:\n  count: 2\nscheduler:\n  scheme: 2\nnetwork:\n  link: measured\n"}},
                   "scheduler.scheme: network.link: measured has no slot plan"});
  cases.push_back({"uplink_on_a_slot_scene",
                   run,
                   {{"scene.yaml", scene("network:\n  uplink:\n    law: constant\n    mean: "
                                         "5ms\n")}},
                   "network.uplink"});
  // Bursty losses (docs/model.md §4c): their keys where they apply, bursts a loss allows.
  cases.push_back({"loss_burst_without_gilbert_elliott",
                   run,
                   {{"scene.yaml", scene("network:\n  loss_burst: 5\n")}},
                   "{dir}/scene.yaml:11: network.loss_burst: is read only by "
                   "network.loss_model: gilbert_elliott"});
  cases.push_back({"gilbert_elliott_on_a_measured_scene",
                   run,
                   {{"scene.yaml",
                     "robots:\n  count: 2\nnetwork:\n  link: measured\n  loss_model: "
                     "gilbert_elliott\n"}},
                   "network.loss_model: gilbert_elliott shapes the slot plan's losses"});
  cases.push_back({"loss_burst_below_one_packet",
                   run,
                   {{"scene.yaml", scene("network:\n  loss_model: gilbert_elliott\n  "
                                         "loss_burst: 0.5\n")}},
                   "network.loss_burst"});
  cases.push_back({"loss_burst_too_short_for_the_loss",
                   run,
                   {{"scene.yaml", scene("network:\n  loss_model: gilbert_elliott\n  "
                                         "loss_burst: 1\n  q_ul: 0.3\n")}},
                   "network.loss_burst: a loss of 0.7 needs a mean burst of at least 2.333 "
                   "packets, got 1"});
  cases.push_back({"unknown_loss_model",
                   run,
                   {{"scene.yaml", scene("network:\n  loss_model: bursty\n")}},
                   "network.loss_model"});
  cases.push_back({"trace_on_a_slot_scene",
                   "run {dir}/scene.yaml --out {out} --trace {dir}/t.csv",
                   {{"scene.yaml", kScene}},
                   "--trace"});
  // Replayed traces: every row checked, file:line.
  const std::string trace_scene =
      "robots:\n  count: 2\n  square: 4\ncontroller:\n  kappa: 2\nscheduler:\n  table_runs: "
      "3\nsimulation:\n  horizon: 0.02s\nnetwork:\n  link: measured\n  trace: t.csv\n";
  const std::string th =
      "robot,period,t_sample_ns,ul_arrival_ns,edge_done_ns,dl_arrival_ns,command\n";
  auto trace = [&](const std::string& name, const std::string& rows, const std::string& expect) {
    cases.push_back({"trace_" + name, run, {{"scene.yaml", trace_scene}, {"t.csv", rows}}, expect});
  };
  const std::string ok0 = "0,0,0,1000,2000,3000,applied\n1,0,0,1000,2000,3000,applied\n";
  trace("no_header", ok0, "{dir}/t.csv:1");
  trace("short", th + ok0, "needs 2 periods");
  trace("wrong_robot", th + "1,0,0,1000,2000,3000,applied\n", "{dir}/t.csv:2");
  trace("off_schedule", th + "0,0,5,1000,2000,3000,applied\n", "{dir}/t.csv:2");
  trace("backwards", th + "0,0,0,3000,2000,3000,applied\n", "{dir}/t.csv:2");
  trace("columns", th + "0,0,0,1000,2000,3000\n", "{dir}/t.csv:2");
  trace("lost_with_times", th + "0,0,0,lost,2000,3000,uplink_lost\n", "{dir}/t.csv:2");
  trace("unknown_fate", th + "0,0,0,1000,2000,3000,teleported\n", "{dir}/t.csv:2");
  trace("text_time", th + "0,0,0,1ms,2000,3000,applied\n", "{dir}/t.csv:2");
  trace("fifo", kFifo, "{dir}/t.csv");
  cases.push_back({"histogram_missing",
                   "table --law empirical --histogram {dir}/none.csv --out {out}",
                   {},
                   "{dir}/none.csv"});
  cases.push_back({"histogram_a_directory",
                   "table --law empirical --histogram {dir} --out {out}",
                   {},
                   "{dir}"});
  cases.push_back({"histogram_dev_zero",
                   "table --law empirical --histogram /dev/zero --out {out}",
                   {},
                   "/dev/zero"});
  cases.push_back({"histogram_without_empirical_law",
                   "table --histogram {dir}/h.csv --out {out}",
                   {{"h.csv", h + "0,1,1\n"}},
                   "--histogram"});

  const std::string csv_scene =
      std::regex_replace(kScene, std::regex("  square: 4\n"), "  layout: csv\n  csv: pts.csv\n");
  auto layout = [&](const std::string& name, const std::string& csv, const std::string& expect) {
    cases.push_back({"layout_" + name, run, {{"scene.yaml", csv_scene}, {"pts.csv", csv}}, expect});
  };
  layout("too_few_rows", "0,0\n1,1\n", "has 2 positions for robots.count = 4");
  layout("extra_column", "0,0,0\n1,1\n2,2\n3,3\n", "pts.csv:1");
  layout("text", "0,0\n1,one\n2,2\n3,3\n", "pts.csv:2");
  layout("nan", "0,0\nnan,1\n2,2\n3,3\n", "pts.csv:2");
  layout("semicolon", "0;0\n1;1\n2;2\n3;3\n", "pts.csv:1");
  layout("unit_suffix", "0,0\n1m,1\n2,2\n3,3\n", "pts.csv:2");
  layout("far_away", "0,0\n1,1\n2,2\n3,1e9\n", "pts.csv:4");
  layout("fifo", kFifo, "pts.csv");
  cases.push_back({"layout_missing_file",
                   run,
                   {{"scene.yaml", std::regex_replace(kScene, std::regex("  square: 4\n"),
                                                      "  layout: csv\n  csv: none.csv\n")}},
                   "none.csv"});
  cases.push_back({"layout_csv_without_layout",
                   run,
                   {{"scene.yaml", scene("").replace(0, 8, "robots:\n  csv: pts.csv\n")},
                    {"pts.csv", "0,0\n1,1\n2,2\n3,3\n"}},
                   "robots.csv"});

  auto scene_case = [&](const std::string& name, const std::string& text,
                        const std::string& expect) {
    cases.push_back({"scenefile_" + name, run, {{"scene.yaml", text}}, expect});
  };
  scene_case("not_yaml", "robots: [1,\n", "scene.yaml:");
  scene_case("count_wraps", "robots:\n  count: 4294967300\n", "scene.yaml:2: robots.count");
  scene_case("negative_seed", std::string(kScene) + "  seed: -1\n",
             "scene.yaml:10: simulation.seed");
  scene_case("duplicate_key", "robots:\n  count: 4\n  count: 5\n", "scene.yaml:3");
  scene_case("complex_key", "robots:\n  count: 4\n? [a, b]\n: 1\n", "scene.yaml:3");
  scene_case("unknown_section", "sensors:\n  lidar: true\n", "scene.yaml:1: sensors");
  scene_case("unknown_key", "robots:\n  colour: red\n", "scene.yaml:2: robots.colour");
  scene_case("a_list", "- robots\n", "scene.yaml: a scene is a mapping");
  scene_case("horizon_without_unit", "simulation:\n  horizon: 2\n", "scene.yaml:2");
  scene_case("period_not_whole_slots", "network:\n  period: 10.3ms\n", "scene.yaml:2");
  scene_case("period_of_many_slots", "network:\n  period: 100000s\n", "slots per period");
  scene_case("huge_square", "robots:\n  square: 1e300\n", "scene.yaml:2: robots.square");
  scene_case("infinite_kappa", "controller:\n  kappa: .inf\n", "scene.yaml:2: controller.kappa");
  scene_case("sinr_count", "robots:\n  count: 3\n  sinr_db: [1, 2]\n", "scene.yaml:3");
  scene_case("slots_without_formation", "robots:\n  layout: slots\n", "scene.yaml:2");
  scene_case("horizon_too_long", std::regex_replace(kScene, std::regex("0.2s"), "10000000s"),
             "--force");
  scene_case("fifo", kFifo, "scene.yaml");
  cases.push_back({"scenefile_missing", "run {dir}/none.yaml --out {out}", {}, "none.yaml"});
  cases.push_back({"scenefile_a_directory", "run {dir} --out {out}", {}, "{dir}"});
  cases.push_back({"scenefile_dev_zero", "validate /dev/zero", {}, "/dev/zero"});
  cases.push_back({"set_without_equals",
                   "run {dir}/scene.yaml --set robots.count --out {out}",
                   {{"scene.yaml", kScene}},
                   "--set"});
  cases.push_back({"set_empty_key_part",
                   "run {dir}/scene.yaml --set robots..count=4 --out {out}",
                   {{"scene.yaml", kScene}},
                   "--set robots..count"});

  auto rec = [&](const std::string& name, const std::string& meta, const std::string& traj,
                 const std::string& expect) {
    cases.push_back({"recording_" + name,
                     "render {dir}/rec --size 160x90 --frames {out}",
                     {{"rec/recording.json", meta}, {"rec/trajectory.csv", traj}},
                     expect});
  };
  auto meta_with = [](const std::string& from, const std::string& to) {
    return std::regex_replace(kRecording, std::regex(from), to);
  };
  rec("zero_period", meta_with("\"period_ns\": 10000000", "\"period_ns\": 0"), kTrajectory,
      "period_ns");
  rec("zero_slot", meta_with("\"slot_ns\": 500000", "\"slot_ns\": 0"), kTrajectory, "slot_ns");
  rec("fractional_robots", meta_with("\"robots\": 2", "\"robots\": 2.5"), kTrajectory, "robots");
  rec("huge_robots", meta_with("\"robots\": 2", "\"robots\": 2000000000"), kTrajectory, "robots");
  rec("wrapping_robots", meta_with("\"robots\": 2", "\"robots\": 4294967298"), kTrajectory,
      "robots");
  rec("negative_offset", meta_with("\"sample_offset_ns\": 1000000", "\"sample_offset_ns\": -1"),
      kTrajectory, "sample_offset_ns");
  rec("empty_slot_types", meta_with("UUUDDUUUDDUUUDDUUUDD", ""), kTrajectory, "slot_types");
  rec("zero_size", meta_with("0.89", "0"), kTrajectory, "agv_size_m");
  rec("not_json", "{robots: 2", kTrajectory, "recording.json");
  rec("missing_field", meta_with(", \"slot_ns\": 500000", ""), kTrajectory, "recording.json");
  rec("frame_count_mismatch", meta_with("\"frames\": 2", "\"frames\": 3"), kTrajectory,
      "trajectory.csv");
  rec("robot_out_of_range", kRecording, std::string(kTrajectory) + "0.2,5,0,0,0,0\n",
      "trajectory.csv:6");
  rec("robot_out_of_order", kRecording,
      "t_s,robot,x_m,y_m,yaw_rad,lost\n0,1,1,1,0,0\n0,0,-1,-1,0,0\n", "trajectory.csv:2");
  rec("cut_frame", meta_with("\"frames\": 2", "\"frames\": 3"),
      std::string(kTrajectory) + "0.2,0,0,0,0,0\n", "last frame");
  rec("nan_position", kRecording, "t_s,robot,x_m,y_m,yaw_rad,lost\n0,0,nan,1,0,0\n0,1,1,1,0,0\n",
      "trajectory.csv:2");
  rec("extra_column", kRecording, "t_s,robot,x_m,y_m,yaw_rad,lost\n0,0,1,1,0,0,9\n0,1,1,1,0,0\n",
      "trajectory.csv:2");
  rec("lost_not_a_flag", kRecording, "t_s,robot,x_m,y_m,yaw_rad,lost\n0,0,1,1,0,7\n0,1,1,1,0,0\n",
      "trajectory.csv:2");
  rec("no_frames", meta_with("\"frames\": 2, ", ""), "t_s,robot,x_m,y_m,yaw_rad,lost\n",
      "no frames");
  rec("trajectory_fifo", kRecording, kFifo, "trajectory.csv");
  const std::string v2 = kRecording2.substr(0, kRecording2.rfind('}')) + kRecording2Fields;
  auto v2_with = [&](const std::string& from, const std::string& to) {
    return std::regex_replace(v2, std::regex(from), to);
  };
  rec("v2_without_pose_columns", v2, kTrajectory, "format 1's columns");
  rec("v2_newer_format", v2_with("\"format\": 2", "\"format\": 3"), kTrajectory2, "format");
  rec("v2_unknown_model", v2_with("wheeled", "warp"), kTrajectory2, "model");
  rec("v2_slot_outside_period", v2_with("\\[\\[3\\]", "[[99]"), kTrajectory2, "dl_slots");
  rec("v2_negative_wheel", v2_with("0.1, 0.06", "-0.1, 0.06"), kTrajectory2, "wheels_m");
  rec("v2_losses_above_robots", v2_with("\"late\": \\[0, 0\\]", "\"late\": [0, 9]"), kTrajectory2,
      "period_losses");
  rec("v2_losses_ragged", v2_with("\"late\": \\[0, 0\\]", "\"late\": [0]"), kTrajectory2,
      "period_losses");
  auto view = [&](const std::string& name, const std::string& flags, const std::string& expect,
                  const std::vector<std::pair<std::string, std::string>>& extra = {}) {
    std::vector<std::pair<std::string, std::string>> files = {{"rec/recording.json", v2},
                                                              {"rec/trajectory.csv", kTrajectory2}};
    files.insert(files.end(), extra.begin(), extra.end());
    cases.push_back({"render_" + name, "render {dir}/rec --size 160x90 --frames {out} " + flags,
                     files, expect});
  };
  view("follow_unknown_robot", "--camera follow --follow 2", "--follow");
  view("follow_negative_robot", "--follow -3", "--follow");
  view("follow_without_robot", "--camera follow", "--camera");
  view("unknown_camera", "--camera drone", "--camera");
  view("missing_font", "--font {dir}/none.ttf", "--font");
  view("font_not_a_font", "--font {dir}/rec/trajectory.csv", "--font");
  view("unknown_gl", "--gl vulkan", "--gl");
  view("camera_path_header", "--camera-path {dir}/path.csv", "path.csv:1",
       {{"path.csv", "t,x,y\n0,0,0\n"}});
  view("camera_path_time_back", "--camera-path {dir}/path.csv", "path.csv:3",
       {{"path.csv",
         "t_s,x_m,y_m,distance_m,azimuth_deg,elevation_deg\n1,0,0,10,0,45\n"
         "0.5,0,0,10,0,45\n"}});
  view("camera_path_below_floor", "--camera-path {dir}/path.csv", "path.csv:2",
       {{"path.csv", "t_s,x_m,y_m,distance_m,azimuth_deg,elevation_deg\n0,0,0,10,0,-5\n"}});
  view("ideal_size_zero", "--ideal-size 0", "--ideal-size");
  cases.push_back({"recording_missing", "render {dir} --frames {out}", {}, "recording.json"});
  {  // a slot-type list shorter than the period (20 slots of 0.5 ms in 10 ms)
    std::string short_types = kRecording;
    short_types.replace(short_types.find("UUUDDUUUDDUUUDDUUUDD"), 20, "UUUDD");
    cases.push_back({"recording_slot_types_short_of_the_period",
                     "render {dir}/rec --frames {out}",
                     {{"rec/recording.json", short_types}, {"rec/trajectory.csv", kTrajectory}},
                     "slot_types"});
  }
  // A 540-byte glTF that declares a 3 GB buffer: refused before assimp allocates it.
  cases.push_back({"mesh_gltf_declares_a_huge_buffer",
                   "run {dir}/scene.yaml --video {out}/v.mp4 --mesh {dir}/agv.gltf --out {out}",
                   {{"scene.yaml", kScene},
                    {"agv.gltf",
                     "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"uri\": "
                     "\"data:application/octet-stream;base64,AAAA\", \"byteLength\": "
                     "3000000000}]}"}},
                   "byteLength"});

  auto mesh = [&](const std::string& name, const std::string& file, const std::string& text,
                  const std::string& expect) {
    cases.push_back(
        {"mesh_" + name,
         "run {dir}/scene.yaml --video {out}/v.mp4 --mesh {dir}/" + file + " --out {out}",
         {{"scene.yaml", kScene}, {file, text}},
         expect});
  };
  mesh("empty_obj", "agv.obj", "", "--mesh");
  mesh("nan_vertex", "agv.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "--mesh");
  mesh("no_faces", "agv.obj", "v 0 0 0\nv 1 0 0\n", "--mesh");
  mesh("unknown_format", "agv.blend", "BLENDER", "--mesh");
  mesh("fifo", "agv.obj", kFifo, "--mesh");
  mesh("gltf_escaping_its_directory", "agv.gltf",
       "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"uri\": "
       "\"../../../../../../../../etc/passwd\", \"byteLength\": 36}]}",
       "--mesh");
  cases.push_back({"mesh_missing",
                   "run {dir}/scene.yaml --video {out}/v.mp4 --mesh {dir}/none.obj --out {out}",
                   {{"scene.yaml", kScene}},
                   "--mesh"});

  cases.push_back({"out_holds_foreign_files",
                   "table --curve deterministic --out {dir}/mine",
                   {{"mine/thesis.tex", "my thesis"}},
                   "did not write"});
  cases.push_back({"out_is_a_file",
                   "table --curve deterministic --out {dir}/f",
                   {{"f", "a file"}},
                   "not a directory"});
  cases.push_back({"out_is_empty", "table --curve deterministic --out ''", {}, "--out"});
  cases.push_back({"out_is_root", "table --curve deterministic --out /", {}, "--out"});
  cases.push_back({"frames_hold_foreign_files",
                   "run {dir}/scene.yaml --out {out} --frames {dir}/mine",
                   {{"scene.yaml", kScene}, {"mine/photo.png", "png"}},
                   "--frames"});
  cases.push_back({"video_is_a_directory",
                   "run {dir}/scene.yaml --out {out} --video {dir}/d",
                   {{"scene.yaml", kScene}, {"d/keep", "x"}},
                   "--video"});
  cases.push_back({"video_is_the_output_directory",
                   "run {dir}/scene.yaml --out {out} --video {out}",
                   {{"scene.yaml", kScene}},
                   "--video"});
  cases.push_back(
      {"schedule_out_is_a_directory", "schedule --out {dir}/d", {{"d/keep", "x"}}, "--out"});

  // The first error wins, named as given (issue: "network.backhaul: unknown key" for a bad
  // network.q_ul), on scenes with backhaul, uplink and downlink blocks.
  const std::string blocks =
      std::string(kScene) +
      "network:\n  link: measured\n  backhaul:\n    law: gaussian\n    sigma: 1ms\n"
      "  uplink:\n    law: constant\n    mean: 2ms\n  downlink:\n    law: constant\n"
      "    mean: 3ms\n";
  for (const auto& [set, expect] : std::vector<std::pair<std::string, std::string>>{
           {"network.q_ul=2", "--set network.q_ul: network.q_ul: must be in [0, 1]"},
           {"network.period=10", "--set network.period"},
           {"network.backhaul.sigma=-1ms", "--set network.backhaul.sigma"},
           {"network.uplink.law=foo", "--set network.uplink.law"},
           {"scheduler.table_method=exact", "--set scheduler.table_method"}}) {
    cases.push_back({"set_first_error_" + Identifier(set),
                     "validate {dir}/scene.yaml --set " + set,
                     {{"scene.yaml", blocks}},
                     expect});
  }
  // A file named without a directory is named as the file, not turned into a flag.
  cases.push_back({"histogram_bare_file_name",
                   "table --law empirical --histogram h_zero.csv --out {out}",
                   {},
                   "h_zero.csv: cannot open"});
  // Invalid UTF-8 in a path, a label or a scene: refused before any work.
  cases.push_back({"out_not_utf8",
                   "table --curve deterministic --out \"{dir}/$(printf '\\377')\"",
                   {},
                   "not UTF-8"});
  cases.push_back({"scenefile_not_utf8",
                   "validate {dir}/scene.yaml",
                   {{"scene.yaml", std::string(kScene) + "# caf\xe9\n"}},
                   "scene.yaml:10"});
  // Targets that can never be replaced fail before the work, with exit 2.
  cases.push_back({"out_is_a_dangling_link",
                   "table --curve deterministic --out {dir}/link",
                   {{"link", kDangling}},
                   "link to nothing"});
  cases.push_back(
      {"out_is_a_mount_point", "table --curve deterministic --out /proc", {}, "mount point"});
  cases.push_back({"out_holds_a_user_file",
                   "table --curve deterministic --out {dir}/earlier",
                   {{"earlier/.qocsim-output", "# qocsim\ntable.csv\n"},
                    {"earlier/table.csv", "x"},
                    {"earlier/notes.txt", "mine"}},
                   "notes.txt"});
  cases.push_back({"video_is_the_runs_own_file",
                   "run {dir}/scene.yaml --out {out} --video {out}/metrics.json",
                   {{"scene.yaml", kScene}},
                   "--video: would replace the run's own metrics.json"});
  cases.push_back({"frames_is_the_runs_own_file",
                   "run {dir}/scene.yaml --out {out} --frames {out}/trajectory.csv",
                   {{"scene.yaml", kScene}},
                   "--frames: would replace the run's own trajectory.csv"});

  // Numbers that would wrap or saturate, and resource bounds.
  const std::vector<std::pair<std::string, std::string>> numbers{
      {"table --robots 2000000000 --out {out}", "--robots"},
      {"table --reliability-points 2000000000 --out {out}", "--reliability-points"},
      {"table --runs '' --out {out}", "--runs"},
      {"table --runs 4294967297 --out {out}", "--runs"},
      {"table --threads 100000 --out {out}", "--threads"},
      {"table --threads -1 --out {out}", "--threads"},
      {"table --seed -1 --out {out}", "--seed"},
      {"table --seed 18446744073709551616 --out {out}", "--seed"},
      {"table --square inf --out {out}", "--square"},
      {"table --square nan --out {out}", "--square"},
      {"table --method montecarlo --runs 100000000 --out {out}", "--force"},
      {"tbs --prbs 2000000000 --mcs 7", "--prbs"},
      {"tbs --prbs 0 --mcs 7", "--prbs"},
      {"tbs --prbs 10 --mcs 99", "--mcs"},
      {"dimension --ul-symbols 15", "--ul-symbols"},
      {"dimension --robots 0", "--robots"},
      // One fleet-size field for every command: a consensus needs two robots.
      {"dimension --robots 1", "--robots: must be in [2, 1000000]"},
      {"stability --robots 1 --out {out}", "--robots: must be in [2, 1000000]"},
      {"schedule --robots 1 --out {out}", "--robots: must be in [2, 1000000]"},
      {"dimension --mu 9", "--mu"},
      {"paper --runs 1 --out {out}", "--runs"},
      {"ablation {dir}/scene.yaml --seeds 1 --out {out}", "--seeds"},
      {"run {dir}/scene.yaml --seed -3 --out {out}", "--seed"},
      {"run {dir}/scene.yaml --model hovercraft --out {out}", "--model"},
      {"run {dir}/scene.yaml --size 99999x99999 --video {out}/v.mp4 --out {out}", "--size"},
      // Work refused before it starts (sim/resources.h), each naming what drives it.
      {"run {dir}/scene.yaml --set robots.count=80 --set simulation.horizon=40000s --out {out}",
       "simulation.horizon"},
      {"table --topology grid --robots 1500 --out {out}", "reduce --robots"},
      {"ablation {dir}/scene.yaml --seeds 1000000 --out {out}", "--seeds"},
      {"paper --runs 100000000 --out {out}", "--runs"},
  };
  for (const auto& [args, expect] : numbers) {
    cases.push_back({"number_" + Identifier(args.substr(0, args.find(" --out"))),
                     args,
                     {{"scene.yaml", kScene}},
                     expect});
  }
}

std::vector<BadInput> Catalogue() {
  std::vector<BadInput> cases;
  AddSceneKeyCases(cases);
  AddFlagCases(cases);
  AddFileCases(cases);
  AddSweepCases(cases);
  return cases;
}

class Malformed : public ::testing::TestWithParam<BadInput> {};

TEST_P(Malformed, ExitsTwoNamingTheProblemAndWritesNothing) {
  const BadInput& c = GetParam();
  const fs::path dir = fs::temp_directory_path() / "qocsim_malformed" / c.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::set<fs::path> inputs;
  for (const auto& [name, content] : c.files) {
    const fs::path path = dir / name;
    fs::create_directories(path.parent_path());
    if (content == kFifo) {
      ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    } else if (content == kDangling) {
      fs::create_symlink(dir / "nowhere", path);
    } else {
      std::ofstream(path) << content;
    }
    for (fs::path p = path; p != dir; p = p.parent_path()) inputs.insert(p);
  }
  const std::string args = Substitute(c.args, dir);
  const Outcome o = Qocsim(args);
  EXPECT_EQ(o.code, 2) << args << "\n" << o.output;
  const std::string expect = Substitute(c.expect, dir);
  EXPECT_NE(o.output.find(expect), std::string::npos)
      << args << "\nexpected to mention: " << expect << "\n"
      << o.output;
  EXPECT_NE(o.output.find("qocsim: error: "), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("terminate called"), std::string::npos) << o.output;
  // Nothing written: exactly the inputs are in the case's directory.
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    EXPECT_TRUE(inputs.count(e.path())) << "written by a refused command: " << e.path() << "\n"
                                        << args;
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, Malformed, ::testing::ValuesIn(Catalogue()),
                         [](const ::testing::TestParamInfo<BadInput>& param_info) {
                           return param_info.param.name;
                         });

// The catalogue is as large as the issue asks (>= 150 inputs) and covers every reader.
TEST(MalformedCatalogue, CoversEveryReaderWithAtLeast150Inputs) {
  const std::vector<BadInput> cases = Catalogue();
  EXPECT_GE(cases.size(), 150u);
  std::set<std::string> names;
  for (const auto& c : cases) EXPECT_TRUE(names.insert(c.name).second) << "twice: " << c.name;
  for (const char* reader : {"scene_", "set_", "flag_", "histogram_", "layout_", "scenefile_",
                             "recording_", "mesh_", "out_", "number_"}) {
    EXPECT_TRUE(std::any_of(cases.begin(), cases.end(), [&](const BadInput& c) {
      return c.name.rfind(reader, 0) == 0;
    })) << reader;
  }
}

}  // namespace
