// The qocsim binary end to end: exit codes, messages, outputs.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "render/image.h"
#include "tests/app/qocsim_process.h"

namespace {
namespace fs = std::filesystem;

using qocsim::testing::Outcome;
using qocsim::testing::Qocsim;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}

TEST(Cli, HelpAndVersion) {
  EXPECT_EQ(Qocsim("--help").code, 0);
  const Outcome v = Qocsim("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("qocsim " QOCSIM_VERSION " (built from git "), std::string::npos);
  // The commit the sources are at, as git names it now (the build looks at every build).
  std::string head;
  if (FILE* git =
          ::popen("git -C '" QOCSIM_SOURCE_DIR "' rev-parse --short HEAD 2>/dev/null", "r")) {
    char line[64] = {};
    if (std::fgets(line, sizeof line, git)) head = line;
    ::pclose(git);
  }
  if (!head.empty()) {
    head.pop_back();  // the newline
    EXPECT_NE(v.output.find(head), std::string::npos) << v.output << " does not name " << head;
  }
  // Every help ends with the exit codes, the bad-input code among them.
  for (const char* help : {"--help", "table --help", "run --help"}) {
    const Outcome h = Qocsim(help);
    EXPECT_EQ(h.code, 0);
    EXPECT_NE(h.output.find("Exit codes: 0 done;"), std::string::npos) << help;
    EXPECT_NE(h.output.find("2 bad input"), std::string::npos) << help;
  }
  // docs/cli.md quotes the footer as --help prints it.
  std::ifstream doc(QOCSIM_SOURCE_DIR "/docs/cli.md");
  const std::string cli_md((std::istreambuf_iterator<char>(doc)), {});
  const Outcome top = Qocsim("--help");
  const std::size_t at = top.output.find("Exit codes:");
  ASSERT_NE(at, std::string::npos);
  const std::string footer = top.output.substr(at, top.output.find('\n', at) - at);
  EXPECT_NE(cli_md.find(footer), std::string::npos) << "docs/cli.md does not quote: " << footer;
}

TEST(Cli, BadArgumentsExitTwoNamingTheArgument) {
  const fs::path dir = FreshDir("qocsim_cli_bad");
  struct Case {
    std::string args, must_mention;
  } cases[] = {
      {"table --sigma 1", "--sigma"},
      {"table --horizon 2parsecs", "--horizon"},
      {"table --period 10", "--period"},
      {"table --curve wobbly", "--curve"},
      {"table --law squash", "--law"},
      {"table --runs 1", "--runs"},
      {"table --robots 1", "--robots"},
      {"table --pattern UXD --curve grid", "--pattern"},
      {"table --runs many", "--runs"},
      {"nosuchcommand", "nosuchcommand"},
      // A typo of a command or a flag is named with what was meant.
      {"tabel", "did you mean 'table'?"},
      {"table --sigmaa 1ms", "did you mean '--sigma'?"},
      {"table --bound squash", "--bound"},
      {"table --q-ul 2", "--q-ul"},
      {"table --square 0", "--square"},
      {"table --law constant --mean -1ms", "--mean"},
      {"table --sigma 0ms", "--sigma"},
      {"table --method guess", "--method"},
      {"table --method exact --topology random_geometric", "--topology"},
      {"table --square 1e300", "--square"},
      // The reduced form holds a command for up to 8 missed periods.
      {"table --method exact --on-loss timeout --timeout-periods 9", "--timeout-periods"},
      {"table --method exact --on-loss timeout --timeout-periods 9 --topology ring",
       "--timeout-periods"},
      {"stability --gains 0", "--gains"},
      {"stability --on-loss timeout --timeout-periods 9", "--timeout-periods"},
      {"stability --sigma 0ms", "--sigma"},
      {"table --topology random_geometric --radius 0", "--radius"},
      {"validity " + std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/paper_d2.yaml",
       "robots.model"},
      {"validity " + std::string(QOCSIM_SOURCE_DIR) +
           "/assets/scenes/formation_keeping_80_wheeled.yaml --gains 0.1,-1",
       "--gains"},
  };
  for (const auto& c : cases) {
    const Outcome o = Qocsim(c.args + " --out " + dir.string());
    EXPECT_EQ(o.code, 2) << c.args << "\n" << o.output;
    EXPECT_NE(o.output.find(c.must_mention), std::string::npos) << c.args << "\n" << o.output;
    EXPECT_FALSE(fs::exists(dir)) << "bad input must not create outputs: " << c.args;
  }
  const Outcome empty = Qocsim("table --curve deterministic --out ''");  // an empty directory
  EXPECT_EQ(empty.code, 2) << empty.output;
  EXPECT_NE(empty.output.find("--out"), std::string::npos) << empty.output;
}

TEST(Cli, TableWritesCsvJsonAndFigure) {
  const fs::path dir = FreshDir("qocsim_cli_table");
  const Outcome o =
      Qocsim("table --runs 3 --robots 10 --curve deterministic,stochastic --out " + dir.string());
  ASSERT_EQ(o.code, 0) << o.output;
  for (const char* f : {"table.csv", "table.json", "table.svg"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  std::ifstream json(dir / "table.json");
  std::stringstream ss;
  ss << json.rdbuf();
  EXPECT_NE(ss.str().find("\"seed\": 1"), std::string::npos);
  EXPECT_NE(ss.str().find("\"sigma\": \"1ms\""), std::string::npos);
  EXPECT_NE(ss.str().find("\"qocsim_version\""), std::string::npos);
  // Nothing temporary left behind.
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
  }
}

TEST(Cli, SameSeedSameBytesAnyThreadCount) {
  const fs::path a = FreshDir("qocsim_cli_seed_a"), b = FreshDir("qocsim_cli_seed_b");
  const std::string common =
      "table --method montecarlo --runs 4 --robots 16 --curve stochastic,grid --pattern UDUUD ";
  ASSERT_EQ(Qocsim(common + "--threads 1 --out " + a.string()).code, 0);
  ASSERT_EQ(Qocsim(common + "--threads 2 --out " + b.string()).code, 0);
  for (const char* f : {"table.csv", "table.svg"}) {
    std::ifstream fa(a / f), fb(b / f);
    std::stringstream sa, sb;
    sa << fa.rdbuf();
    sb << fb.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << f;
  }
}

TEST(Cli, DimensionAnswersFeasibleAndInfeasibleWithExitZero) {
  const Outcome ok = Qocsim("dimension --json");
  ASSERT_EQ(ok.code, 0) << ok.output;
  for (const char* key :
       {"\"prb_per_robot_ul\": 2", "\"prb_per_robot_dl\": 2", "\"robots_per_slot_ul\"",
        "\"ul_slots_per_period\"", "\"dl_slots_per_period\"", "\"max_robots\"",
        "\"feasible\": true", "\"suggestions\""}) {
    EXPECT_NE(ok.output.find(key), std::string::npos) << key << "\n" << ok.output;
  }
  const Outcome no = Qocsim("dimension --dimensioning tbs --json");
  ASSERT_EQ(no.code, 0) << no.output;
  EXPECT_NE(no.output.find("\"feasible\": false"), std::string::npos);
  EXPECT_NE(no.output.find("\"field\": \"robots\""), std::string::npos);
  EXPECT_EQ(Qocsim("dimension --dimensioning tbs").code, 0);
}

TEST(Cli, DimensionAndTbsBadInput) {
  struct Case {
    std::string args, must_mention;
  } cases[] = {
      {"dimension --pattern UUXDD", "--pattern"},
      {"dimension --bandwidth 0MHz", "--bandwidth"},
      {"dimension --bandwidth 50", "--bandwidth"},
      {"dimension --mcs 31", "--mcs"},
      {"dimension --mcs-table 3", "--mcs-table"},
      {"dimension --payload 640", "--payload"},
      {"dimension --dimensioning guess", "--dimensioning"},
      {"tbs --prbs 0 --mcs 7", "--prbs"},
      {"tbs --prbs 10 --qm 3 --rate 500", "--qm"},
      {"tbs --prbs 10 --qm 2 --rate 1200", "--rate"},
      {"tbs --prbs 10", "--mcs"},
      {"tbs --prbs 10 --mcs 7 --layers 5", "--layers"},
  };
  for (const auto& c : cases) {
    const Outcome o = Qocsim(c.args);
    EXPECT_EQ(o.code, 2) << c.args << "\n" << o.output;
    EXPECT_NE(o.output.find(c.must_mention), std::string::npos) << c.args << "\n" << o.output;
  }
}

TEST(Cli, TbsCalculator) {
  const Outcome a = Qocsim("tbs --prbs 32 --mcs 7 --json");
  ASSERT_EQ(a.code, 0) << a.output;
  EXPECT_NE(a.output.find("\"tbs\": 5120"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("\"code_blocks\": 1"), std::string::npos);
  const Outcome b = Qocsim("tbs --prbs 273 --qm 8 --rate 948 --json");
  EXPECT_NE(b.output.find("\"tbs\": 319784"), std::string::npos) << b.output;
  const Outcome c = Qocsim("tbs --prbs 100 --mcs 27 --mcs-table 2 --layers 4 --scaling 0.5");
  EXPECT_EQ(c.code, 0) << c.output;
}

TEST(Cli, ScheduleWritesAPlan) {
  const fs::path dir = FreshDir("qocsim_cli_schedule");
  const Outcome o = Qocsim("schedule --scheme 1 --robots 10 --table-runs 4 --out " +
                           (dir / "plan.json").string());
  ASSERT_EQ(o.code, 0) << o.output;
  std::ifstream in(dir / "plan.json");
  std::stringstream ss;
  ss << in.rdbuf();
  for (const char* key : {"\"robots\"", "\"d_e2e_ms\"", "\"d_alloc_ms\"", "\"objective\"",
                          "\"solver\"", "\"solve_ms\"", "\"status\": \"optimal\"", "\"table\""}) {
    EXPECT_NE(ss.str().find(key), std::string::npos) << key;
  }
}

TEST(Cli, ScheduleAndPaperBadInput) {
  const fs::path dir = FreshDir("qocsim_cli_sched_bad");
  struct Case {
    std::string args, must_mention;
  } cases[] = {
      {"schedule --scheme 5", "--scheme"},
      {"schedule --reliability-rule sometimes", "--reliability-rule"},
      {"schedule --solver magic", "--solver"},
      {"schedule --sigma 1", "--sigma"},
      {"schedule --table-runs 1", "--table-runs"},
      {"schedule --time-limit 10", "--time-limit"},
      {"paper --runs 1", "--runs"},
      {"paper --bandwidth 7MHz", "--bandwidth"},
  };
  for (const auto& c : cases) {
    const Outcome o = Qocsim(c.args + " --out " + (dir / "x").string());
    EXPECT_EQ(o.code, 2) << c.args << "\n" << o.output;
    EXPECT_NE(o.output.find(c.must_mention), std::string::npos) << c.args << "\n" << o.output;
    EXPECT_FALSE(fs::exists(dir / "x")) << c.args;
  }
}

TEST(Cli, PaperWritesEveryCaseAndTheReport) {
  const fs::path dir = FreshDir("qocsim_cli_paper");
  const Outcome o = Qocsim("paper --runs 2 --table-runs 2 --robots 8 --out " + dir.string());
  ASSERT_EQ(o.code, 0) << o.output;
  std::ifstream csv(dir / "results.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 2 * 2 * 3 * 4);
  std::ifstream report(dir / "report.md");
  std::stringstream ss;
  ss << report.rdbuf();
  EXPECT_NE(ss.str().find("less control energy than scheme 4"), std::string::npos);
  // The claims as values: every claim of the paper under both rules and both metrics, each with
  // a verdict; one AUC_max; the splitting stated.
  std::ifstream results(dir / "results.json");
  const auto json = nlohmann::json::parse(results);
  EXPECT_GT(json.at("auc_max").get<double>(), 0.0);
  EXPECT_TRUE(json.at("parameters").contains("split_note"));
  std::map<std::string, int> ids;
  for (const auto& c : json.at("claims")) {
    ++ids[c.at("id").get<std::string>()];
    const std::string v = c.at("verdict").get<std::string>();
    EXPECT_TRUE(v == "holds" || v == "does not hold" || v == "inconclusive") << v;
  }
  // Per rule and metric: the AUC curves of d1 and d2, 3 + 4 x 3 + 3 pattern claims, TDD, energy.
  EXPECT_EQ(ids["auc.curves"], 2 * 2 * 2);
  EXPECT_EQ(ids["d2.scheme1_best"], 2 * 2 * 3);
  EXPECT_EQ(ids["energy.saving"], 2 * 2);
  EXPECT_EQ(json.at("claims").size(), 2u * 2 * (2 + 3 * (1 + 4 + 1) + 2));
  EXPECT_NE(ss.str().find("Rule `alloc`"), std::string::npos);
  EXPECT_NE(ss.str().find("Rule `e2e`"), std::string::npos);
  for (const char* f : {"results.json", "qoc_per_scheme_alloc.svg", "delay_per_robot_e2e.svg",
                        "qoc_vs_pattern_alloc.svg"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path WriteScene(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

// ffprobe's stream entries of a video's first stream, counting its frames (errors included).
std::string Probe(const fs::path& video, const std::string& entries) {
  FILE* pipe =
      popen(("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=" + entries +
             " -of csv=p=0 " + video.string() + " 2>&1")
                .c_str(),
            "r");
  std::array<char, 256> buf{};
  std::string probe;
  while (std::fgets(buf.data(), buf.size(), pipe)) probe += buf.data();
  pclose(pipe);
  return probe;
}

const char* kSmallScene =
    "robots:\n  count: 8\n  model: rigid\n  layout: uniform\n  square: 10\n"
    "controller:\n  kappa: 2\nscheduler:\n  table_runs: 3\nsimulation:\n  horizon: 1s\n";

TEST(Cli, RunWritesEveryOutputAndRepeatsItself) {
  const fs::path scene = WriteScene("qocsim_cli_scene.yaml", kSmallScene);
  const fs::path a = FreshDir("qocsim_cli_run_a"), b = FreshDir("qocsim_cli_run_b");
  ASSERT_EQ(Qocsim("run " + scene.string() + " --out " + a.string()).code, 0);
  ASSERT_EQ(Qocsim("run " + scene.string() + " --out " + b.string()).code, 0);
  for (const char* f :
       {"metrics.json", "curves.csv", "plan.json", "scene.resolved.yaml", "curves.svg"}) {
    EXPECT_TRUE(fs::exists(a / f)) << f;
  }
  EXPECT_EQ(ReadFile(a / "curves.csv"), ReadFile(b / "curves.csv"));
  auto strip_timing = [](std::string m) { return m.substr(0, m.find("\"timing\"")); };
  EXPECT_EQ(strip_timing(ReadFile(a / "metrics.json")), strip_timing(ReadFile(b / "metrics.json")));
  const std::string metrics = ReadFile(a / "metrics.json");
  for (const char* key :
       {"\"auc_mean\"", "\"qoc_mean\"", "\"control_effort_mean\"", "\"settling_time_mean_s\"",
        "\"packets_sent\"", "\"late\"", "\"contact_episodes\"", "\"real_time_factor\""}) {
    EXPECT_NE(metrics.find(key), std::string::npos) << key;
  }
  // The resolved scene runs again to the same result.
  const fs::path c = FreshDir("qocsim_cli_run_c");
  ASSERT_EQ(Qocsim("run " + (a / "scene.resolved.yaml").string() + " --out " + c.string()).code, 0);
  EXPECT_EQ(ReadFile(a / "curves.csv"), ReadFile(c / "curves.csv"));
}

TEST(Cli, RunReportsDivergenceWithExitOne) {
  const fs::path scene =
      WriteScene("qocsim_cli_diverge.yaml",
                 "robots:\n  count: 8\ncontroller:\n  kappa: 40\nscheduler:\n  table_runs: 3\n"
                 "simulation:\n  horizon: 10s\n");
  const fs::path dir = FreshDir("qocsim_cli_diverge");
  const Outcome o = Qocsim("run " + scene.string() + " --out " + dir.string());
  EXPECT_EQ(o.code, 1) << o.output;
  EXPECT_NE(o.output.find("DIVERGED"), std::string::npos) << o.output;
  EXPECT_NE(ReadFile(dir / "metrics.json").find("\"diverged\": true"), std::string::npos);
}

TEST(Cli, MalformedScenesExitTwoWithFileAndLine) {
  struct Case {
    std::string text, must_mention;
  } cases[] = {
      {"robots:\n  count: 8\n  colour: red\n", ":3: robots.colour"},
      {"robots:\n  count: eight\n", ":2: robots.count"},
      {"robots:\n  count: -1\n", ":2: robots.count"},
      {"simulation:\n  physics_dt: 0.7ms\n", ":2: simulation.physics_dt"},
  };
  const fs::path dir = FreshDir("qocsim_cli_bad_scene");
  for (const auto& c : cases) {
    const fs::path scene = WriteScene("qocsim_cli_bad.yaml", c.text);
    for (const std::string cmd : {"validate ", "run "}) {
      const Outcome o =
          Qocsim(cmd + scene.string() + (cmd == "run " ? " --out " + dir.string() : ""));
      EXPECT_EQ(o.code, 2) << cmd << c.text << o.output;
      EXPECT_NE(o.output.find(c.must_mention), std::string::npos) << o.output;
    }
    EXPECT_FALSE(fs::exists(dir));
  }
  EXPECT_EQ(Qocsim("validate /nonexistent.yaml").code, 2);
  EXPECT_EQ(
      Qocsim("validate " + std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/paper_d2.yaml").code,
      0);
}

TEST(Cli, DocsOutputsIsWhatQocsimColumnsPrints) {
  std::ifstream in(std::string(QOCSIM_SOURCE_DIR) + "/docs/outputs.md");
  std::stringstream docs;
  docs << in.rdbuf();
  const Outcome all = Qocsim("columns");
  EXPECT_EQ(all.code, 0);
  EXPECT_EQ(all.output, docs.str()) << "regenerate: qocsim columns > docs/outputs.md";
  const Outcome one = Qocsim("columns table.csv");
  EXPECT_EQ(one.code, 0);
  EXPECT_NE(one.output.find("| `d_alloc_ms` | ms |"), std::string::npos) << one.output;
  const Outcome bad = Qocsim("columns tabel.csv");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("file: 'tabel.csv' is not an output"), std::string::npos);
}

TEST(Cli, RunWritesAVideoAndRenderRedrawsIt) {
  const fs::path scene = WriteScene("qocsim_cli_video.yaml", kSmallScene);
  const fs::path dir = FreshDir("qocsim_cli_video");
  const Outcome o = Qocsim("run " + scene.string() + " --fps 10 --size 320x180 --out " +
                           dir.string() + " --video " + (dir / "run.mp4").string() + " --mesh " +
                           QOCSIM_SOURCE_DIR + "/assets/meshes/agv.obj");
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_EQ(Probe(dir / "run.mp4", "nb_read_frames,width,height"),
            "320,180,11\n");  // 1 s at 10 fps: frames at 0, 0.1, ..., 1.0 s
  const fs::path frames = dir / "again";
  const Outcome r = Qocsim("render " + dir.string() + " --size 160x90 --frames " + frames.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(frames / "frame_00000.png"));
  EXPECT_TRUE(fs::exists(frames / "frame_00010.png"));
  EXPECT_FALSE(fs::exists(frames / "frame_00011.png"));
  // A recording is checked like a scene: a zero period (the renderer divides by it) or a
  // trajectory cut inside a frame is exit 2 naming what is wrong, nothing drawn.
  auto read = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string meta = read(dir / "recording.json");
  const std::string traj = read(dir / "trajectory.csv");
  std::ofstream(dir / "recording.json")
      << std::regex_replace(meta, std::regex("\"period_ns\": [0-9]+"), "\"period_ns\": 0");
  const fs::path more = dir / "more";
  Outcome bad = Qocsim("render " + dir.string() + " --size 160x90 --frames " + more.string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("period_ns"), std::string::npos) << bad.output;
  std::ofstream(dir / "recording.json") << meta;
  std::ofstream(dir / "trajectory.csv") << traj.substr(0, traj.rfind('\n', traj.size() - 2) + 1);
  bad = Qocsim("render " + dir.string() + " --size 160x90 --frames " + more.string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("last frame"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(more));
}

// The recording holds the body pose: a rigid AGV's chassis frame rests on the floor (z = 0)
// with its controlled point the look-ahead distance ahead of it along its heading; a format 1
// recording (no pose columns) still renders.
// Two runs at once with the same --video outside their --out: each encodes into its own
// temporary name, so whichever renames last, the published MP4 is one whole video.
TEST(Cli, TwoConcurrentRunsOntoOneVideoPublishAWholeFile) {
  const fs::path scene = WriteScene("qocsim_cli_video_pair.yaml", kSmallScene);
  const fs::path dir = FreshDir("qocsim_cli_video_pair");
  fs::create_directories(dir);
  const fs::path video = dir / "shared.mp4";
  const std::string both = fmt::format(
      "for k in a b; do ({0} run {1} --fps 20 --size 320x180 --out {2}/$k --video {3} "
      ">/dev/null 2>&1; echo $? > {2}/$k.rc) & done; wait",
      QOCSIM_BINARY, scene.string(), dir.string(), video.string());
  std::system(both.c_str());
  EXPECT_EQ(ReadFile(dir / "a.rc"), "0\n");
  EXPECT_EQ(ReadFile(dir / "b.rc"), "0\n");
  EXPECT_EQ(Probe(video, "nb_read_frames"), "21\n");   // 1 s at 20 fps, whole
  for (const auto& e : fs::directory_iterator(dir)) {  // no temporary left behind
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

// The frames' "fleet AUC so far" comes from the run's own integrals, not from the frames: at
// 2 and at 10 frames per second the values at the same instants agree to the bit, and the last
// one is metrics.json's fleet AUC (it was a trapezoid over the frames: 0.25 s at 2 fps for a run
// whose fleet AUC is 0.063 s).
TEST(Cli, TheRunningFleetAucDoesNotDependOnTheFrameRate) {
  const std::string scene = std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/paper_d1.yaml";
  std::map<int, std::vector<double>> so_far;
  double fleet = 0;
  for (int fps : {2, 10}) {
    const fs::path d = FreshDir("qocsim_cli_so_far_" + std::to_string(fps));
    ASSERT_EQ(Qocsim("run " + scene + " --no-reference --quiet --fps " + std::to_string(fps) +
                     " --out " + d.string())
                  .code,
              0);
    const auto r = nlohmann::json::parse(ReadFile(d / "recording.json"));
    so_far[fps] = r["fleet_auc_so_far_s"].get<std::vector<double>>();
    fleet = nlohmann::json::parse(ReadFile(d / "metrics.json"))["fleet"]["fleet_auc"];
  }
  ASSERT_EQ(so_far[2].size(), 5u);  // 0, 0.5, ..., 2 s
  ASSERT_EQ(so_far[10].size(), 21u);
  for (std::size_t k = 0; k < so_far[2].size(); ++k) EXPECT_EQ(so_far[2][k], so_far[10][5 * k]);
  EXPECT_EQ(so_far[2].front(), 0.0);
  EXPECT_NEAR(so_far[2].back(), fleet, 1e-12 * fleet);
  for (std::size_t k = 1; k < so_far[10].size(); ++k) {  // non-decreasing, to rounding
    EXPECT_GE(so_far[10][k], so_far[10][k - 1] - 1e-12 * fleet);
  }
}

TEST(Cli, TheRecordingHoldsTheBodyPoseAndFormatOneStillRenders) {
  const fs::path scene = WriteScene("qocsim_cli_pose.yaml", kSmallScene);
  const fs::path dir = FreshDir("qocsim_cli_pose");
  ASSERT_EQ(Qocsim("run " + scene.string() + " --no-reference --fps 10 --out " + dir.string() +
                   " --frames " + (dir / "frames").string())
                .code,
            0);
  std::istringstream traj(ReadFile(dir / "trajectory.csv"));
  std::string line;
  std::getline(traj, line);
  ASSERT_NE(line.find("body_z_m,body_roll_rad,body_pitch_rad,body_yaw_rad"), std::string::npos);
  int rows = 0;
  std::string v1 = "t_s,robot,x_m,y_m,yaw_rad,lost\n";
  std::string v2 = line.substr(0, line.find(",safety")) + "\n";
  while (std::getline(traj, line)) {
    std::vector<double> c;
    std::istringstream cells(line);
    std::string first_six, first_twelve;
    for (std::string cell; std::getline(cells, cell, ',');) {
      if (c.size() < 6) first_six += (c.empty() ? "" : ",") + cell;
      if (c.size() < 12) first_twelve += (c.empty() ? "" : ",") + cell;
      c.push_back(std::stod(cell));
    }
    ASSERT_EQ(c.size(), 14u);
    EXPECT_EQ(c[12], 0.0);  // no safety layer in this scene
    EXPECT_TRUE(c[13] == 0.0 || c[13] == 1.0);
    EXPECT_NEAR(c[8], 0.0, 1e-3);  // on the floor
    EXPECT_NEAR(c[2] - c[6], 0.3 * std::cos(c[11]), 1e-6);
    EXPECT_NEAR(c[3] - c[7], 0.3 * std::sin(c[11]), 1e-6);
    ++rows;
    v1 += first_six + "\n";
    v2 += first_twelve + "\n";
  }
  EXPECT_EQ(rows, 8 * 11);
  const std::string meta = ReadFile(dir / "recording.json");
  // Format 2 (the body poses without the safety and contact columns) and format 1 (no "format"
  // key, the first six columns) still render.
  for (const auto& [format, rows_text, frames] :
       {std::tuple{std::string("\"format\": 2,"), v2, "two"}, {std::string(""), v1, "old"}}) {
    std::ofstream(dir / "recording.json")
        << std::regex_replace(meta, std::regex("\"format\": 3,"), format);
    std::ofstream(dir / "trajectory.csv") << rows_text;
    const Outcome o =
        Qocsim("render " + dir.string() + " --size 160x90 --frames " + (dir / frames).string());
    EXPECT_EQ(o.code, 0) << frames << ": " << o.output;
    EXPECT_TRUE(fs::exists(dir / frames / "frame_00010.png")) << frames;
  }
}

// Comparison panels share the seed, so the same packets are lost in each; ideal robots meet
// sooner than rigid ones; the frames hold both panels. A panel with another fleet is refused.
TEST(Cli, CompareDrawsPanelsOnTheSamePacketDraws) {
  const fs::path scene = WriteScene("qocsim_cli_compare.yaml", kSmallScene);
  const fs::path dir = FreshDir("qocsim_cli_compare");
  const Outcome o = Qocsim("compare " + scene.string() +
                           " --panel 'ideal: robots.model=ideal' --panel 'rigid: ' --fps 10 "
                           "--size 640x180 --out " +
                           dir.string() + " --frames " + (dir / "frames").string());
  ASSERT_EQ(o.code, 0) << o.output;
  const auto j = nlohmann::json::parse(ReadFile(dir / "compare.json"));
  ASSERT_EQ(j["panels"].size(), 2u);
  EXPECT_EQ(j["panels"][0]["loops_lost"], j["panels"][1]["loops_lost"]);
  EXPECT_LT(j["panels"][0]["fleet_auc_s"].get<double>(),
            j["panels"][1]["fleet_auc_s"].get<double>());
  EXPECT_TRUE(fs::exists(dir / "panel_2" / "trajectory.csv"));
  const std::string report = ReadFile(dir / "report.html");  // both panels' metrics and curves
  EXPECT_NE(report.find("<svg"), std::string::npos);
  EXPECT_NE(report.find(j["panels"][1]["label"].get<std::string>()), std::string::npos);
  const auto frame = qocsim::render::ReadPng((dir / "frames" / "frame_00005.png").string());
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(frame->width, 640);
  const fs::path refused = dir.string() + "_refused";
  const Outcome bad = Qocsim("compare " + scene.string() +
                             " --panel 'eight: ' --panel 'nine: robots.count=9' --size 640x180 "
                             "--frames " +
                             refused.string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--panel"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("robots"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(refused));
}

// SIGTERM while ffmpeg encodes: the staged run (its video included) is removed, the encoder
// stopped, the earlier output left as it was.
TEST(Cli, AnInterruptedRunLeavesNoStagedFile) {
  const fs::path scene = WriteScene("qocsim_cli_interrupt.yaml", kSmallScene);
  const fs::path parent = FreshDir("qocsim_cli_interrupt");
  const fs::path dir = parent / "run";
  fs::create_directories(dir);  // an empty output directory: it must stay empty
  const std::string video = (dir / "v.mp4").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(QOCSIM_BINARY, "qocsim", "run", scene.c_str(), "--out", dir.c_str(), "--video",
          video.c_str(), "--fps", "60", "--size", "1280x720", "--set", "simulation.horizon=4s",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // The staged video: .run.staging.PID.RANDOM/.v.mp4.tmp.PID.RANDOM.mp4
  auto encoding_started = [&] {
    const std::string prefix = ".run.staging." + std::to_string(pid) + ".";
    std::error_code ec;
    for (const auto& d : fs::directory_iterator(parent, ec)) {
      const std::string name = d.path().filename().string();
      if (name.rfind(prefix, 0) != 0 || !d.is_directory()) continue;
      for (const auto& f : fs::directory_iterator(d.path(), ec)) {
        if (f.path().filename().string().rfind(".v.mp4.tmp.", 0) == 0 && f.file_size(ec) > 0)
          return true;
      }
    }
    return false;
  };
  bool encoding = false;
  for (int k = 0; k < 600 && !encoding; ++k) {  // up to 60 s for the encoder to start
    encoding = encoding_started();
    if (!encoding) usleep(100'000);
  }
  ASSERT_TRUE(encoding) << "the video never started";
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143);
  EXPECT_TRUE(fs::is_empty(dir));
  for (const auto& entry : fs::directory_iterator(parent)) EXPECT_EQ(entry.path(), dir);
}

TEST(Cli, VideoBadInput) {
  const fs::path scene = WriteScene("qocsim_cli_video_bad.yaml", kSmallScene);
  const fs::path dir = FreshDir("qocsim_cli_video_bad");
  struct Case {
    std::string args, must_mention;
  } cases[] = {
      {"run " + scene.string() + " --video x.mp4 --size 7x7", "--size"},
      {"run " + scene.string() + " --video x.mp4 --size 321x180", "--size"},
      {"run " + scene.string() + " --video x.mp4 --fps 0", "--fps"},
      {"run " + scene.string() + " --video x.mp4 --camera drone", "--camera"},
      {"run " + scene.string() + " --video x.mp4 --mesh /nonexistent/agv.obj", "no such mesh"},
      {"render /nonexistent --video x.mp4", "recording.json"},
      {"render " + dir.string(), "--video"},
  };
  for (const auto& c : cases) {
    const Outcome o =
        Qocsim(c.args + (c.args.rfind("run", 0) == 0 ? " --out " + dir.string() : ""));
    EXPECT_EQ(o.code, 2) << c.args << "\n" << o.output;
    EXPECT_NE(o.output.find(c.must_mention), std::string::npos) << c.args << "\n" << o.output;
  }
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace

namespace qocsim {
namespace {

// The shipped measured scene end to end: its trace, replayed through network.trace, drives the
// same robots byte for byte, and the resolved scene runs again to the same numbers.
TEST(Cli, TheMeasuredSceneRunsAndItsTraceReplaysByteForByte) {
  const std::string scene =
      std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/measured_5g_midband.yaml";
  const std::string sets =
      " --set simulation.horizon=0.5s --set controller.late_command=apply_if_newer";
  const fs::path a = FreshDir("qocsim_cli_measured_a"), b = FreshDir("qocsim_cli_measured_b");
  const fs::path b_trace = fs::temp_directory_path() / "qocsim_cli_measured_b_trace.csv";
  fs::remove(b_trace);
  const auto first = Qocsim("run " + scene + sets + " --out " + a.string() + " --trace " +
                            (a / "trace.csv").string());
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_NE(first.output.find("applied late"), std::string::npos);
  EXPECT_FALSE(fs::exists(a / "plan.json"));  // no slot plan on a measured link
  const std::string trace = ReadFile(a / "trace.csv");
  EXPECT_EQ(trace.substr(0, trace.find('\n')),
            "robot,period,t_sample_ns,ul_arrival_ns,edge_done_ns,dl_arrival_ns,command");
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 1 + 80 * 50);
  EXPECT_NE(trace.find(",applied_late\n"), std::string::npos);
  const auto replay =
      Qocsim("run " + scene + sets + " --set network.trace=" + (a / "trace.csv").string() +
             " --out " + b.string() + " --trace " + b_trace.string());
  ASSERT_EQ(replay.code, 0) << replay.output;
  EXPECT_EQ(ReadFile(b_trace), trace);
  EXPECT_EQ(ReadFile(b / "curves.csv"), ReadFile(a / "curves.csv"));
  const auto ma = nlohmann::json::parse(ReadFile(a / "metrics.json"));
  const auto mb = nlohmann::json::parse(ReadFile(b / "metrics.json"));
  EXPECT_EQ(ma["link"], "measured");
  EXPECT_EQ(mb["link"], "trace");
  EXPECT_EQ(ma["fleet"], mb["fleet"]);
  EXPECT_EQ(ma["robots"], mb["robots"]);
  EXPECT_GT(ma["fleet"]["applied_late"].get<long>(), 80 * 50 / 2);
  const auto rec = nlohmann::json::parse(ReadFile(a / "recording.json"));
  EXPECT_EQ(rec["link"], "measured");  // frames say so instead of drawing a slot plan
  EXPECT_EQ(rec["late_command"], "apply_if_newer");
  const fs::path c = FreshDir("qocsim_cli_measured_c");
  ASSERT_EQ(Qocsim("run " + (a / "scene.resolved.yaml").string() + " --out " + c.string()).code, 0);
  EXPECT_EQ(ReadFile(c / "curves.csv"), ReadFile(a / "curves.csv"));
}

// The measured point of the scene's table, and the period sweep: at the paper's gain the 10 ms
// loop is unstable, at 20 ms both policies converge (the loop of 13.9 ms fits). Under drop the
// row is exact by default (a command takes effect within its period or never); apply_if_newer
// applies commands periods late, which only Monte-Carlo covers: asked exactly, it is refused
// naming the policy.
TEST(Cli, TheMeasuredSceneHasATableRowAndAPeriodSweep) {
  const std::string scene =
      std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/measured_5g_midband.yaml";
  const std::string small = " --set scheduler.table_runs=20 --set simulation.horizon=1s";
  const fs::path t = FreshDir("qocsim_cli_measured_table");
  const auto quiet = Qocsim("table --scene " + scene + small + " --quiet --out " + t.string());
  ASSERT_EQ(quiet.code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("qocsim table:"), std::string::npos) << quiet.output;  // no progress
  const std::string csv = ReadFile(t / "table.csv");
  const std::size_t row = csv.find("\nmeasured,13.89");
  ASSERT_NE(row, std::string::npos) << csv;
  const std::string measured = csv.substr(row + 1, csv.find('\n', row + 1) - row - 1);
  EXPECT_NE(measured.find(",0.9801,"), std::string::npos) << measured;  // p = q_ul q_dl
  EXPECT_NE(measured.find(",exact,"), std::string::npos) << measured;
  EXPECT_EQ(csv.find("nan"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("inf"), std::string::npos) << csv;
  const auto exact = Qocsim("table --scene " + scene +
                            " --set scheduler.table_method=exact"
                            " --set controller.late_command=apply_if_newer --out " +
                            FreshDir("qocsim_cli_measured_exact").string());
  EXPECT_EQ(exact.code, 2);  // named as asked, with the field that keeps exact from applying
  EXPECT_NE(exact.output.find("--set scheduler.table_method"), std::string::npos) << exact.output;
  EXPECT_NE(exact.output.find("late_command"), std::string::npos) << exact.output;
  // Beyond two periods (loops of up to 35.3 ms at 10 ms): the deadline that would make it exact.
  EXPECT_NE(exact.output.find("within two periods"), std::string::npos) << exact.output;
  EXPECT_NE(exact.output.find("command_deadline of at most 20 ms"), std::string::npos)
      << exact.output;
  const fs::path p = FreshDir("qocsim_cli_measured_periods");
  ASSERT_EQ(Qocsim("periods " + scene + small + " --periods 10ms,20ms --out " + p.string()).code,
            0);
  std::istringstream rows(ReadFile(p / "periods.csv"));
  std::string line;
  std::getline(rows, line);
  std::map<std::string, int> column;
  {
    std::istringstream in(line);
    int k = 0;
    for (std::string cell; std::getline(in, cell, ',');) column[cell] = k++;
  }
  std::map<std::string, double> auc;
  std::map<std::string, std::string> method;
  while (std::getline(rows, line)) {
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), column.size()) << line;
    const std::string key = cells[column["period_ms"]] + " " + cells[column["late_command"]];
    auc[key] = std::stod(cells[column["fleet_auc"]]);
    method[key] = cells[column["method"]];
  }
  EXPECT_GT(auc["10 drop"], 1.0);
  EXPECT_GT(auc["10 apply_if_newer"], 1.0);
  EXPECT_LT(auc["20 drop"], 0.1);
  EXPECT_LT(auc["20 apply_if_newer"], 0.1);
  EXPECT_EQ(method["20 drop"], "exact");
  EXPECT_EQ(method["20 apply_if_newer"], "exact");  // within two periods: the late form
  EXPECT_EQ(method["10 apply_if_newer"], "montecarlo");
  EXPECT_TRUE(fs::exists(p / "periods.svg"));
}

// The bash completion, run in bash as the shell runs it: commands, a command's flags, scene keys
// after --set; and the man page built beside the binary lists every command with its exit codes.
TEST(Cli, CompletionAndManPageCoverEveryCommand) {
  const fs::path script = fs::temp_directory_path() / "qocsim_completion.bash";
  const auto made = Qocsim("completion bash");
  ASSERT_EQ(made.code, 0) << made.output;
  std::ofstream(script) << made.output;
  auto complete = [&](const std::string& words, int cword) {
    const std::string cmd = "bash -c 'source " + script.string() + "; COMP_WORDS=(" + words +
                            "); COMP_CWORD=" + std::to_string(cword) +
                            "; _qocsim; echo \"${COMPREPLY[@]}\"' 2>&1";
    std::string out;
    FILE* pipe = popen(cmd.c_str(), "r");
    for (char buf[4096]; std::fgets(buf, sizeof buf, pipe);) out += buf;
    pclose(pipe);
    return out;
  };
  EXPECT_EQ(complete("qocsim tab", 1), "table\n");
  EXPECT_EQ(complete("qocsim de", 1), "design\n");
  EXPECT_EQ(complete("qocsim table --sig", 2), "--sigma\n");
  EXPECT_EQ(complete("qocsim run x.yaml --set network.q_", 4), "network.q_ul= network.q_dl=\n");
  const fs::path man = fs::path(QOCSIM_BINARY).parent_path() / "qocsim.1";
  if (!fs::exists(man)) GTEST_SKIP() << "no help2man at configure time (scripts/setup installs it)";
  const std::string page = ReadFile(man);
  for (const char* cmd : {"table", "run", "design", "sweep", "completion"}) {
    EXPECT_NE(page.find(std::string("qocsim ") + cmd + "\""), std::string::npos) << cmd;
  }
  EXPECT_NE(page.find("EXIT STATUS"), std::string::npos);
}

// qocsim design, exactly (drop): the best point of the grid and its refinement is stable, lower
// than every other stable point, and far below the scene's 10 ms / kappa N tau = 1, whose fleet
// AUC is the one `qocsim table` gives for the scene. A period off the slot grid is refused
// before any output exists.
TEST(Cli, DesignFindsTheBestPeriodAndGainOfAMeasuredNetworkExactly) {
  const std::string scene =
      std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/measured_5g_midband.yaml";
  const fs::path d = FreshDir("qocsim_cli_design");
  const auto run = Qocsim("design " + scene +
                          " --policies drop --periods 10ms,15ms,20ms,30ms"
                          " --gain-products 0.25,0.5,1 --refine 3 --out " +
                          d.string());
  ASSERT_EQ(run.code, 0) << run.output;
  const auto j = nlohmann::json::parse(ReadFile(d / "design.json"));
  const auto& drop = j["policies"][0];
  EXPECT_EQ(drop["late_command"], "drop");
  EXPECT_EQ(drop["best"]["method"], "exact");
  EXPECT_TRUE(drop["best"]["stable"].get<bool>());
  EXPECT_LT(drop["best"]["ms_radius"].get<double>(), 1.0);
  const double best = drop["best"]["fleet_auc_s"];
  EXPECT_FALSE(drop["scene"]["stable"].get<bool>());
  EXPECT_GT(drop["scene_over_best"].get<double>(), 100.0);
  std::istringstream rows(ReadFile(d / "design.csv"));
  std::string line;
  std::getline(rows, line);
  int points = 0;
  while (std::getline(rows, line)) {
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    ++points;
    EXPECT_EQ(cells[5], "exact") << line;
    if (std::stod(cells[7]) < 1.0) {  // stable
      EXPECT_GE(std::stod(cells[6]), best) << line;
    }
  }
  EXPECT_EQ(points, drop["points"].get<int>());
  EXPECT_GT(points, 12);  // the grid and a finer one around the best
  const fs::path t = FreshDir("qocsim_cli_design_table");
  ASSERT_EQ(Qocsim("table --scene " + scene + " --out " + t.string()).code, 0);
  const std::string table = ReadFile(t / "table.csv");
  EXPECT_NE(table.find(fmt::format("{}", drop["scene"]["fleet_auc_s"].get<double>())),
            std::string::npos)
      << table;
  const fs::path bad = FreshDir("qocsim_cli_design_bad");
  const auto refused = Qocsim("design " + scene + " --periods 10.3ms --out " + bad.string());
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.output.find("--periods"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(bad / "design.json"));
}

}  // namespace
}  // namespace qocsim

// Sweeps (docs/sweeps.md): a spec on the paper's d1 scene, 4 points x 3 seeds.
namespace sweep {

fs::path WriteSpec(const std::string& name, const std::string& seeds = "{from: 1, count: 3}") {
  return WriteScene(name, "base: " + std::string(QOCSIM_SOURCE_DIR) +
                              "/assets/scenes/paper_d1.yaml\n"
                              "set: {simulation.horizon: 0.5s, robots.count: 12}\n"
                              "axes:\n"
                              "  - key: controller.kappa\n"
                              "    values: [0.5, 1.25]\n"
                              "  - zip:\n"
                              "      - {key: network.q_ul, values: [0.9, 0.99]}\n"
                              "      - {key: network.q_dl, values: [0.9, 0.99]}\n"
                              "seeds: " +
                              seeds +
                              "\n"
                              "outputs: [metrics, curves]\n");
}

// Every file under `dir` but provenance.json (the one that records the commands run), by name.
std::map<std::string, std::string> Results(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).string();
    if (e.is_regular_file() && name != "provenance.json") files[name] = ReadFile(e.path());
  }
  return files;
}

std::string ShardsArg(const fs::path& root, int n) {
  std::string dirs;
  for (int k = 0; k < n; ++k) dirs += " " + (root / std::to_string(k)).string();
  return dirs;
}

Outcome RunShards(const fs::path& spec, const fs::path& root, int n) {
  for (int k = 0; k < n; ++k) {
    const auto r = Qocsim(fmt::format("sweep {} --shard {}/{} --out {}", spec.string(), k, n,
                                      (root / std::to_string(k)).string()));
    if (r.code != 0) return r;
  }
  return {0, ""};
}

}  // namespace sweep

TEST(Cli, ASweepMergedFromShardsIsTheBytesOfOneRunAndItsItemsAreQocsimRuns) {
  const fs::path spec = sweep::WriteSpec("qocsim_cli_sweep_spec.yaml");
  const fs::path local = FreshDir("qocsim_cli_sweep_local");
  const auto one = Qocsim("sweep " + spec.string() + " --out " + local.string());
  ASSERT_EQ(one.code, 0) << one.output;
  const auto reference = sweep::Results(local / "results");
  ASSERT_EQ(reference.count("sweep.csv"), 1u);
  EXPECT_EQ(std::count(reference.at("sweep.csv").begin(), reference.at("sweep.csv").end(), '\n'),
            5);
  EXPECT_EQ(reference.count("points/3/curves.csv"), 1u);
  for (int n : {2, 5}) {
    const fs::path root = FreshDir("qocsim_cli_sweep_shards" + std::to_string(n));
    const auto shards = sweep::RunShards(spec, root, n);
    ASSERT_EQ(shards.code, 0) << shards.output;
    const fs::path merged = root / "merged";
    const auto merge = Qocsim("merge" + sweep::ShardsArg(root, n) + " --out " + merged.string());
    ASSERT_EQ(merge.code, 0) << merge.output;
    EXPECT_EQ(sweep::Results(merged), reference) << n << " shards";
  }
  // An item is `qocsim run` of its point and seed: point 3 (kappa 1.25, q 0.99), seed 2.
  const fs::path run = FreshDir("qocsim_cli_sweep_run");
  const auto direct = Qocsim("run " + std::string(QOCSIM_SOURCE_DIR) +
                             "/assets/scenes/paper_d1.yaml --set simulation.horizon=0.5s --set "
                             "robots.count=12 --set controller.kappa=1.25 --set network.q_ul=0.99 "
                             "--set network.q_dl=0.99 --seed 2 --no-reference --out " +
                             run.string());
  ASSERT_EQ(direct.code, 0) << direct.output;
  const auto point = nlohmann::json::parse(reference.at("points/3/metrics.json"));
  EXPECT_EQ(point["per_run"][1]["seed"], 2);
  // Every metric a spec may name is in the record (the list is kept beside run_io's): a number,
  // or null where the run has none (q_net without a reference run).
  const auto& fleet = point["per_run"][1]["fleet"];
  for (const auto& [name, estimate] : point["fleet"].items()) {
    ASSERT_TRUE(fleet.contains(name)) << name;
    EXPECT_TRUE(fleet[name].is_number() || (fleet[name].is_null() && name.find("q_net") == 0) ||
                (fleet[name].is_null() && name == "fleet_auc_perfect_network") ||
                (fleet[name].is_null() && name == "growth_rate_per_s"))
        << name;
  }
  EXPECT_EQ(point["per_run"][1]["fleet"],
            nlohmann::json::parse(ReadFile(run / "metrics.json"))["fleet"]);
}

TEST(Cli, AnInterruptedSweepResumesToTheSameBytesAndAnotherSweepIsRefusedItsDirectory) {
  const fs::path spec = sweep::WriteSpec("qocsim_cli_sweep_resume.yaml");
  const fs::path whole = FreshDir("qocsim_cli_sweep_whole"), cut = FreshDir("qocsim_cli_sweep_cut");
  ASSERT_EQ(Qocsim("sweep " + spec.string() + " --out " + whole.string()).code, 0);
  // The state a kill -9 leaves: 5 records whole, the 6th cut in the middle, no results yet.
  fs::create_directories(cut);
  for (const char* f : {".qocsim-sweep", "spec.yaml", "base.yaml"}) fs::copy(whole / f, cut / f);
  std::istringstream lines(ReadFile(whole / "journal.jsonl"));
  std::string journal, line;
  for (int i = 0; i < 6 && std::getline(lines, line); ++i) {
    journal += i < 5 ? line + "\n" : line.substr(0, line.size() / 2);
  }
  std::ofstream(cut / "journal.jsonl") << journal;
  const auto resumed = Qocsim("sweep " + spec.string() + " --out " + cut.string());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming: 5 of 12 items already done"), std::string::npos)
      << resumed.output;
  EXPECT_EQ(sweep::Results(cut / "results"), sweep::Results(whole / "results"));
  // The same directory for a sweep with other seeds: refused, nothing changed.
  const fs::path other = sweep::WriteSpec("qocsim_cli_sweep_other.yaml", "[4, 5]");
  const std::string before = ReadFile(cut / "journal.jsonl");
  const auto refused = Qocsim("sweep " + other.string() + " --out " + cut.string());
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.output.find("holds another sweep or shard"), std::string::npos)
      << refused.output;
  EXPECT_EQ(ReadFile(cut / "journal.jsonl"), before);
  // A real kill -9 in the middle of a longer sweep (40 seeds), then the same command again.
  const fs::path longer = sweep::WriteSpec("qocsim_cli_sweep_killed.yaml", "{from: 1, count: 40}");
  const fs::path killed = FreshDir("qocsim_cli_sweep_killed"),
                 calm = FreshDir("qocsim_cli_sweep_calm");
  ASSERT_EQ(Qocsim("sweep " + longer.string() + " --out " + calm.string()).code, 0);
  const std::string journal_path = (killed / "journal.jsonl").string();
  const std::string kill = "(" + std::string(QOCSIM_BINARY) + " sweep " + longer.string() +
                           " --out " + killed.string() +
                           " >/dev/null 2>&1 & pid=$!; for i in $(seq 400); do "
                           "[ \"$(wc -l < " +
                           journal_path +
                           " 2>/dev/null || echo 0)\" -ge 10 ] "
                           "&& break; sleep 0.02; done; kill -9 $pid; wait $pid) 2>/dev/null";
  std::system(kill.c_str());
  const auto after = Qocsim("sweep " + longer.string() + " --out " + killed.string());
  ASSERT_EQ(after.code, 0) << after.output;
  EXPECT_NE(after.output.find("resuming:"), std::string::npos) << after.output;
  EXPECT_EQ(sweep::Results(killed / "results"), sweep::Results(calm / "results"));
}

// sweep.csv against an independent reading of the journal, on every shipped spec: each CSV cell
// of a run sweep is the plain mean over the point's seeds of the journal's value of the metric
// its column names; of a plan sweep, the record's plan value of that name.
TEST(Cli, EveryShippedSweepsCsvColumnHoldsTheJournalsValueOfItsName) {
  for (const char* name : {"gain_seeds", "schemes_patterns", "table_period"}) {
    const fs::path dir = FreshDir(std::string("qocsim_cli_sweep_csv_") + name);
    const auto r = Qocsim(fmt::format("sweep {}/assets/sweeps/{}.yaml --out {}", QOCSIM_SOURCE_DIR,
                                      name, dir.string()));
    ASSERT_EQ(r.code, 0) << r.output;
    std::map<std::size_t, std::vector<nlohmann::json>> records;  // by point
    std::istringstream journal(ReadFile(dir / "journal.jsonl"));
    for (std::string line; std::getline(journal, line);) {
      const auto j = nlohmann::json::parse(line.substr(0, line.rfind('\t')));  // tab, CRC32C
      records[j["point"].get<std::size_t>()].push_back(j);
    }
    std::istringstream csv(ReadFile(dir / "results" / "sweep.csv"));
    std::string header;
    std::getline(csv, header);
    std::vector<std::string> columns;
    for (std::size_t at = 0; at != std::string::npos;) {
      const std::size_t comma = header.find(',', at);
      columns.push_back(header.substr(at, comma == std::string::npos ? comma : comma - at));
      at = comma == std::string::npos ? comma : comma + 1;
    }
    std::size_t checked = 0;
    std::map<std::size_t, std::size_t> table_rows;  // point -> rows seen (a table sweep)
    for (std::string row; std::getline(csv, row);) {
      std::vector<std::string> cells;
      std::stringstream ss(row);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      const std::size_t point = std::stoul(cells[0]);
      const auto& items = records.at(point);
      if (items[0].contains("table_csv")) {  // the point's table row by row, after the axes
        std::istringstream table(items[0]["table_csv"].get<std::string>());
        std::string line;
        for (std::size_t k = 0; k <= table_rows[point] + 1; ++k) std::getline(table, line);
        ++table_rows[point];
        EXPECT_EQ(row.substr(row.size() - line.size()), line) << name << " point " << point;
        EXPECT_NE(line, "");
        ++checked;
        continue;
      }
      for (std::size_t c = 0; c < columns.size() && c < cells.size(); ++c) {
        const std::string& col = columns[c];
        if (col.size() > 5 && col.substr(col.size() - 5) == "_mean" && items[0].contains("fleet")) {
          const std::string metric = col.substr(0, col.size() - 5);
          double sum = 0;
          for (const auto& j : items) sum += j["fleet"][metric].get<double>();
          EXPECT_NEAR(std::stod(cells[c]), sum / static_cast<double>(items.size()),
                      1e-12 * std::max(1.0, std::abs(sum)))
              << name << " column " << col;
          ++checked;
        } else if (items[0].contains("plan") && items[0]["plan"].contains(col) &&
                   items[0]["plan"][col].is_number()) {
          EXPECT_EQ(std::stod(cells[c]), items[0]["plan"][col].get<double>())
              << name << " column " << col;
          ++checked;
        }
      }
    }
    EXPECT_GT(checked, 0u) << name;
  }
}

// Two different sweeps started at once into one new directory: one claims it, the other is
// refused (exit 2); the results are the claimer's, labelled with its spec.
TEST(Cli, TwoSweepsStartedIntoOneNewDirectoryLeaveOneOwner) {
  const fs::path a = sweep::WriteSpec("qocsim_cli_sweep_race_a.yaml", "[1, 2]");
  const fs::path b = sweep::WriteSpec("qocsim_cli_sweep_race_b.yaml", "[3, 4]");
  for (int attempt = 0; attempt < 5; ++attempt) {
    const fs::path dir = FreshDir("qocsim_cli_sweep_race");
    const std::string both = fmt::format(
        "({0} sweep {1} --out {3} >/dev/null 2>&1; echo $? > {3}.a) & "
        "({0} sweep {2} --out {3} >/dev/null 2>&1; echo $? > {3}.b) & wait",
        QOCSIM_BINARY, a.string(), b.string(), dir.string());
    std::system(both.c_str());
    const int ca = std::stoi(ReadFile(dir.string() + ".a")),
              cb = std::stoi(ReadFile(dir.string() + ".b"));
    EXPECT_TRUE((ca == 0 && cb == 2) || (ca == 2 && cb == 0)) << ca << " " << cb;
    const std::string winner = ReadFile(ca == 0 ? a : b);
    EXPECT_EQ(ReadFile(dir / "results" / "spec.yaml"), winner);
    const auto seeds = nlohmann::json::parse(ReadFile(dir / "results" / "sweep.json"))["seeds"];
    EXPECT_EQ(seeds, ca == 0 ? nlohmann::json({1, 2}) : nlohmann::json({3, 4}));
  }
}

// A record changed on disk is never merged: the resume names its line.
TEST(Cli, ADamagedJournalRecordIsReportedWithItsLineAndNotMerged) {
  const fs::path spec = sweep::WriteSpec("qocsim_cli_sweep_damaged.yaml", "[1, 2]");
  const fs::path dir = FreshDir("qocsim_cli_sweep_damaged");
  ASSERT_EQ(Qocsim("sweep " + spec.string() + " --out " + dir.string()).code, 0);
  std::string journal = ReadFile(dir / "journal.jsonl");
  const std::size_t third = journal.find('\n', journal.find('\n') + 1) + 1;
  const std::size_t digit = journal.find_first_of("123456789", journal.find("fleet_auc", third));
  journal[digit] = journal[digit] == '9' ? '8' : static_cast<char>(journal[digit] + 1);
  std::ofstream(dir / "journal.jsonl") << journal;
  fs::remove_all(dir / "results");
  const auto r = Qocsim("sweep " + spec.string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("journal.jsonl:3: a journal record is damaged"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "results"));
}

TEST(Cli, MergeRefusesAMissingDuplicatedForeignOrUnfinishedShardAndWritesNothing) {
  const fs::path spec = sweep::WriteSpec("qocsim_cli_sweep_merge.yaml");
  const fs::path root = FreshDir("qocsim_cli_sweep_merge");
  ASSERT_EQ(sweep::RunShards(spec, root, 3).code, 0);
  const fs::path foreign = FreshDir("qocsim_cli_sweep_foreign");
  ASSERT_EQ(
      sweep::RunShards(sweep::WriteSpec("qocsim_cli_sweep_foreign.yaml", "[7, 8, 9]"), foreign, 3)
          .code,
      0);
  const fs::path out = FreshDir("qocsim_cli_sweep_merge_out");
  const std::string s0 = (root / "0").string(), s1 = (root / "1").string(),
                    s2 = (root / "2").string();
  struct Case {
    std::string dirs, expect;
  };
  for (const Case& c : std::vector<Case>{
           {s0 + " " + s1, "shard 2 of 3 is missing"},
           {s0 + " " + s1 + " " + s1 + " " + s2, "shard 1/3 is given twice"},
           {s0 + " " + (foreign / "1").string() + " " + s2, "shards of different specs"},
           {s0 + " " + (fs::temp_directory_path()).string(), "is not a qocsim sweep directory"},
       }) {
    const auto r = Qocsim("merge " + c.dirs + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << c.dirs;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  // Shard 1 cut short (a task still running, or killed): merge says to finish it.
  const std::string journal = ReadFile(root / "1" / "journal.jsonl");
  std::ofstream(root / "1" / "journal.jsonl") << journal.substr(0, journal.find('\n') + 1);
  const auto unfinished = Qocsim("merge " + s0 + " " + s1 + " " + s2 + " --out " + out.string());
  EXPECT_EQ(unfinished.code, 2);
  EXPECT_NE(unfinished.output.find("shard 1/3 has 1 of its"), std::string::npos)
      << unfinished.output;
  EXPECT_FALSE(fs::exists(out));
}

// The generated job array without Slurm: each task run by hand with its SLURM_ARRAY_TASK_ID,
// then the merge job; tests/slurm/slurm_sweep_test.sh submits the same scripts to a real Slurm.
TEST(Cli, TheSlurmScriptsRunOneShardPerTaskIdAndMergeToTheLocalBytes) {
  const fs::path spec = sweep::WriteSpec("qocsim_cli_sweep_slurm.yaml");
  const fs::path local = FreshDir("qocsim_cli_sweep_slurm_local"),
                 cluster = FreshDir("qocsim_cli_sweep_slurm");
  ASSERT_EQ(Qocsim("sweep " + spec.string() + " --out " + local.string()).code, 0);
  const auto written = Qocsim("sweep " + spec.string() +
                              " --slurm --array-size 3 --cpus 1 --time "
                              "0:30:00 --partition batch --out " +
                              cluster.string());
  ASSERT_EQ(written.code, 0) << written.output;
  const std::string array = ReadFile(cluster / "slurm" / "array.sbatch");
  EXPECT_NE(array.find("#SBATCH --array=0-2\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --partition=batch\n"), std::string::npos);
  EXPECT_NE(array.find("#SBATCH --time=0:30:00\n"), std::string::npos);
  EXPECT_NE(array.find("--shard \"${SLURM_ARRAY_TASK_ID}/3\""), std::string::npos);
  for (int k = 0; k < 3; ++k) {
    const std::string cmd = fmt::format("SLURM_ARRAY_TASK_ID={} bash {} > /dev/null 2>&1", k,
                                        (cluster / "slurm" / "array.sbatch").string());
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  const std::string merge =
      "bash " + (cluster / "slurm" / "merge.sbatch").string() + " > /dev/null";
  ASSERT_EQ(std::system(merge.c_str()), 0);
  EXPECT_EQ(sweep::Results(cluster / "results"), sweep::Results(local / "results"));
}

// compute: plan: one slot plan per point; the solver's time is left out, so shards merge to the
// same bytes, and a scene without a slot plan (a measured link) is refused before any work.
TEST(Cli, APlanSweepGivesOnePlanPerSchemeAndMergesByteForByte) {
  const std::string spec = std::string(QOCSIM_SOURCE_DIR) + "/assets/sweeps/schemes_patterns.yaml";
  const fs::path local = FreshDir("qocsim_cli_plan_local"), root = FreshDir("qocsim_cli_plan");
  const auto one = Qocsim("sweep " + spec + " --out " + local.string());
  ASSERT_EQ(one.code, 0) << one.output;
  const std::string csv = ReadFile(local / "results" / "sweep.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "point,scheduler.scheme,network.pattern,scheme,objective,status,solver,gap,s0,su,"
            "q_mean,d_e2e_mean_ms");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13);
  const auto plan =
      nlohmann::json::parse(ReadFile(local / "results" / "points" / "00" / "plan.json"));
  EXPECT_EQ(plan["solve_ms"], 0.0);
  ASSERT_EQ(sweep::RunShards(spec, root, 3).code, 0);
  ASSERT_EQ(Qocsim("merge" + sweep::ShardsArg(root, 3) + " --out " + (root / "m").string()).code,
            0);
  EXPECT_EQ(sweep::Results(root / "m"), sweep::Results(local / "results"));
}

// compute: table: a point's table.csv is `qocsim table --scene` of that point, byte for byte.
TEST(Cli, ATableSweepPointIsTheScenesTable) {
  const std::string spec = std::string(QOCSIM_SOURCE_DIR) + "/assets/sweeps/table_period.yaml";
  const fs::path sweep_dir = FreshDir("qocsim_cli_table_sweep"),
                 table = FreshDir("qocsim_cli_table_one");
  ASSERT_EQ(Qocsim("sweep " + spec + " --threads 1 --out " + sweep_dir.string()).code, 0);
  const auto direct = Qocsim("table --scene " + std::string(QOCSIM_SOURCE_DIR) +
                             "/assets/scenes/paper_d1.yaml --set scheduler.table_runs=100 --set "
                             "network.period=20ms --out " +
                             table.string());
  ASSERT_EQ(direct.code, 0) << direct.output;
  EXPECT_EQ(ReadFile(sweep_dir / "results" / "points" / "1" / "table.csv"),
            ReadFile(table / "table.csv"));
}

// ---- qocsim benchmark ---------------------------------------------------------------------------

// A two-benchmark suite on small fleets, beside its reference.
fs::path SmallBenchmarkSuite(const fs::path& dir) {
  fs::create_directories(dir);
  const std::string scenes = std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes";
  std::ofstream(dir / "suite.yaml") << fmt::format(
      "benchmarks:\n"
      "  - name: eight\n"
      "    purpose: 8 ideal robots\n"
      "    scene: {0}/paper_d1.yaml\n"
      "    set: {{robots.count: 8, controller.kappa: 12.5, simulation.horizon: 0.5s}}\n"
      "    seeds: 4\n"
      "    suite: quick\n"
      "    metrics: [fleet_auc, qoc_mean, late]\n"
      "  - name: sixteen_d2\n"
      "    purpose: 16 ideal robots on d2\n"
      "    scene: {0}/paper_d2.yaml\n"
      "    set: {{robots.count: 16, controller.kappa: 6.25, simulation.horizon: 0.5s}}\n"
      "    seeds: 3\n"
      "    suite: full\n"
      "    metrics: [fleet_auc, uplink_lost]\n",
      scenes);
  return dir / "suite.yaml";
}

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadFile(p)); }

TEST(Cli, BenchmarkAgainstItsOwnReferenceIsOkAndReproducesEveryMetricBitForBit) {
  const fs::path dir = FreshDir("qocsim_bench_ok");
  const fs::path suite = SmallBenchmarkSuite(dir);
  const std::string base = fmt::format("benchmark --suite-file {} ", suite.string());
  ASSERT_EQ(Qocsim(base + "--suite full --write-reference " + (dir / "reference.json").string() +
                   " --out " + (dir / "unused").string())
                .code,
            0);
  EXPECT_FALSE(fs::exists(dir / "unused" / "benchmark.json"));  // a reference run compares nothing
  const Outcome a = Qocsim(base + "--suite full --threads 1 --out " + (dir / "a").string());
  ASSERT_EQ(a.code, 0) << a.output;
  const Outcome b = Qocsim(base + "--suite full --threads 2 --out " + (dir / "b").string());
  ASSERT_EQ(b.code, 0) << b.output;
  const nlohmann::json ja = ReadJson(dir / "a" / "benchmark.json"),
                       jb = ReadJson(dir / "b" / "benchmark.json");
  EXPECT_EQ(ja["verdict"], "ok");
  ASSERT_EQ(ja["benchmarks"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(ja["benchmarks"][i]["metrics"], jb["benchmarks"][i]["metrics"]);  // the same bits
    for (const auto& m : ja["benchmarks"][i]["metrics"]) {
      EXPECT_EQ(m["now"], m["reference"]) << m["metric"];
    }
  }
  // The quick suite is the quick benchmark alone; --only one of them.
  const Outcome quick = Qocsim(base + "--out " + (dir / "q").string());
  ASSERT_EQ(quick.code, 0) << quick.output;
  EXPECT_EQ(ReadJson(dir / "q" / "benchmark.json")["benchmarks"].size(), 1u);
  const Outcome only = Qocsim(base + "--only sixteen_d2 --out " + (dir / "o").string());
  ASSERT_EQ(only.code, 0) << only.output;
  EXPECT_EQ(ReadJson(dir / "o" / "benchmark.json")["benchmarks"][0]["benchmark"], "sixteen_d2");
}

TEST(Cli, APerturbedReferenceMakesThatBenchmarkRegressWithExitOne) {
  const fs::path dir = FreshDir("qocsim_bench_regress");
  const fs::path suite = SmallBenchmarkSuite(dir);
  const std::string base = fmt::format("benchmark --suite-file {} --suite full ", suite.string());
  ASSERT_EQ(Qocsim(base + "--write-reference " + (dir / "reference.json").string()).code, 0);
  nlohmann::json ref = ReadJson(dir / "reference.json");
  auto& auc = ref["benchmarks"]["sixteen_d2"]["metrics"]["fleet_auc"];
  // Just beyond the combined CI (the run's CI equals the reference's: sqrt(2) ci).
  auc["mean"] = auc["mean"].get<double>() + 1.5 * auc["ci95"].get<double>();
  std::ofstream(dir / "reference.json") << ref.dump(2);
  const Outcome r = Qocsim(base + "--out " + (dir / "out").string());
  EXPECT_EQ(r.code, 1) << r.output;
  const nlohmann::json out = ReadJson(dir / "out" / "benchmark.json");
  EXPECT_EQ(out["verdict"], "regressed");
  EXPECT_EQ(out["benchmarks"][0]["verdict"], "ok");
  EXPECT_EQ(out["benchmarks"][1]["verdict"], "regressed");
  EXPECT_NE(r.output.find("sixteen_d2"), std::string::npos);
  EXPECT_NE(ReadFile(dir / "out" / "benchmark.md").find("**regressed**"), std::string::npos);
  for (const auto& m : out["benchmarks"][1]["metrics"]) {  // 1.5 ci over sqrt(2) ci
    EXPECT_NEAR(m["deviation"].get<double>(), m["metric"] == "fleet_auc" ? 1.5 / std::sqrt(2.0) : 0,
                1e-6)
        << m["metric"];
  }
  // The report: the verdicts' tables, the deviations' figure and benchmark.md.
  const std::string html = ReadFile(dir / "out" / "benchmark.html");
  EXPECT_NE(html.find("qocsim benchmark: the full suite"), std::string::npos);
  EXPECT_NE(html.find("largest deviation"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("regressed"), std::string::npos);
  EXPECT_NE(html.find("sixteen_d2"), std::string::npos);
  // Inside the combined CI it is noise.
  auc["mean"] = auc["mean"].get<double>() - 1.0 * auc["ci95"].get<double>();
  std::ofstream(dir / "reference.json") << ref.dump(2);
  EXPECT_EQ(Qocsim(base + "--out " + (dir / "out2").string()).code, 0);
}

TEST(Cli, BenchmarkBadInputExitsTwoNamingItAndWritesNothing) {
  const fs::path dir = FreshDir("qocsim_bench_bad");
  const fs::path suite = SmallBenchmarkSuite(dir);
  const std::string base = fmt::format("benchmark --suite-file {} ", suite.string());
  ASSERT_EQ(
      Qocsim(base + "--suite full --write-reference " + (dir / "reference.json").string()).code, 0);
  const nlohmann::json good = ReadJson(dir / "reference.json");
  auto with_reference = [&](const nlohmann::json& ref, const std::string& name) {
    std::ofstream(dir / name) << ref.dump(2);
    return base + "--reference " + (dir / name).string() + " ";
  };
  nlohmann::json missing = good, extra = good, wrong = good, seeds = good;
  missing["benchmarks"].erase("eight");
  extra["benchmarks"]["nine"] = good["benchmarks"]["eight"];
  wrong["benchmarks"]["eight"]["metrics"]["fleet_auc"] = {{"average", 1.0}};
  seeds["benchmarks"]["eight"]["seeds"] = 7;
  struct Case {
    std::string args, mention;
  } cases[] = {
      {base + "--only nope", "'nope' is not a benchmark"},
      {base + "--suite huge", "--suite: 'huge' is not a suite"},
      {with_reference(missing, "missing.json"), "benchmarks.eight: missing"},
      {with_reference(extra, "extra.json"), "'nine' is not a benchmark"},
      {with_reference(wrong, "wrong.json"), "benchmarks.eight.metrics.fleet_auc"},
      {with_reference(seeds, "seeds.json"),
       "benchmarks.eight.seeds: 7 in the reference, 4 in the suite"},
      {"benchmark --suite-file " + (dir / "none.yaml").string(), "none.yaml"},
  };
  for (const auto& c : cases) {
    const Outcome r = Qocsim(c.args + " --out " + (dir / "out").string());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.mention), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.args;
  }
  // A suite file's errors name the line.
  std::ofstream(dir / "broken.yaml")
      << "benchmarks:\n  - name: x\n    purpose: p\n    scene: "
         "nowhere.yaml\n    suite: quick\n    metrics: [fleet_aucc]\n";
  const Outcome r = Qocsim("benchmark --suite-file " + (dir / "broken.yaml").string() + " --out " +
                           (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("broken.yaml:6: metrics: 'fleet_aucc' is not a fleet metric"),
            std::string::npos)
      << r.output;
}
