// The resource estimates against the commands themselves: each shipped scene and command at a
// few sizes runs as its own process, and its peak RSS (wait4's ru_maxrss) must be within 1.5x
// of what sim/resources.h estimates, so the refusal of absurd work before it starts is honest.
// The time ratio is printed beside it (docs/performance.md quotes it); a time is not asserted.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "control/qoc_table.h"
#include "sim/resources.h"
#include "sim/scene.h"
#include "studies/ablation.h"
#include "studies/paper.h"
#include "studies/validity.h"

namespace qocsim {
namespace {
namespace fs = std::filesystem;

struct Measured {
  int code = -1;
  double rss_bytes = 0, seconds = 0;
};

// Runs qocsim with `args` (no shell), its output discarded.
Measured Run(const std::vector<std::string>& args) {
  std::fflush(stdout);  // else the child's copy of the buffer is printed again
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    std::vector<char*> argv{const_cast<char*>("qocsim")};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(QOCSIM_BINARY, argv.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  Measured m;
  m.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  m.rss_bytes = static_cast<double>(usage.ru_maxrss) * 1024.0;
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

std::string Scene(const std::string& name) {
  return std::string(QOCSIM_SOURCE_DIR) + "/assets/scenes/" + name + ".yaml";
}

sim::SceneConfig Load(const std::string& name, const std::vector<std::string>& set) {
  auto scene = sim::LoadScene(Scene(name), set);
  EXPECT_TRUE(scene.ok()) << scene.error().What();
  return *scene;
}

void Expect(const std::string& what, const core::WorkEstimate& estimate,
            const std::vector<std::string>& args) {
  const fs::path out = fs::temp_directory_path() / "qocsim_resource_estimates";
  fs::remove_all(out);
  std::vector<std::string> all = args;
  all.insert(all.end(), {"--out", out.string()});
  const Measured m = Run(all);
  ASSERT_EQ(m.code, 0) << what;
  const double peak = core::PeakBytes(estimate);
  const double memory = m.rss_bytes / peak, time = m.seconds / estimate.seconds;
  std::printf(
      "%-44s RSS %7.1f MiB, estimate %7.1f MiB (x%.2f); %6.2f s, estimate %6.2f s (x%.2f)\n",
      what.c_str(), m.rss_bytes / 1048576, peak / 1048576, memory, m.seconds, estimate.seconds,
      time);
  EXPECT_LE(memory, 1.5) << what;
  EXPECT_GE(memory, 1 / 1.5) << what;
  fs::remove_all(out);
}

constexpr core::TimeNs kFrameNs = 33'333'333;  // --fps 30, the default: 1e9 / 30 rounded

TEST(ResourceEstimates, RunsOfTheShippedScenesAreWithinOneAndAHalfTimesOfTheirMemory) {
  for (const char* horizon : {"80s", "320s", "640s"}) {
    const std::vector<std::string> set{std::string("simulation.horizon=") + horizon};
    const sim::SceneConfig s = Load("paper_d2", set);
    Expect(fmt::format("run paper_d2 {}", horizon), sim::EstimateRun(s, 2, kFrameNs),
           {"run", Scene("paper_d2"), "--set", set[0]});
  }
  {
    const std::vector<std::string> set{"simulation.horizon=640s"};
    const sim::SceneConfig s = Load("paper_d2", set);
    Expect("run paper_d2 640s --fps 1 --no-reference", sim::EstimateRun(s, 1, core::kNsPerS),
           {"run", Scene("paper_d2"), "--set", set[0], "--fps", "1", "--no-reference"});
  }
  // Every shipped scene, with its own model, over 3 s.
  for (const char* name :
       {"paper_d1", "formation_80_wheeled", "formation_keeping_80_wheeled",
        "rendezvous_80_wheeled_slow", "measured_5g_midband", "benchmark_1000_rigid"}) {
    const std::vector<std::string> set{"simulation.horizon=3s"};
    const sim::SceneConfig s = Load(name, set);
    Expect(fmt::format("run {} 3s --no-reference", name), sim::EstimateRun(s, 1, kFrameNs),
           {"run", Scene(name), "--set", set[0], "--no-reference"});
  }
}

TEST(ResourceEstimates, StudiesAndTablesAreWithinOneAndAHalfTimesOfTheirMemory) {
  {
    const std::vector<std::string> set{"simulation.horizon=2s"};
    const sim::SceneConfig s = Load("paper_d1", set);
    for (int seeds : {2, 4}) {
      Expect(fmt::format("ablation paper_d1 2s --seeds {}", seeds),
             studies::EstimateAblation(s, seeds),
             {"ablation", Scene("paper_d1"), "--set", set[0], "--seeds", std::to_string(seeds)});
    }
  }
  for (int robots : {40, 80}) {
    control::QocTableConfig c;
    c.consensus.robots = robots;
    c.consensus.topology.kind = control::TopologyKind::kRing;
    auto model = control::CompileQocTable(c);
    ASSERT_TRUE(model.ok());
    Expect(fmt::format("table --topology ring --robots {}", robots),
           sim::EstimateTable(c, model->points.size()),
           {"table", "--topology", "ring", "--robots", std::to_string(robots)});
  }
  {
    control::StabilityConfig c;
    Expect("stability", sim::EstimateStability(c), {"stability"});
  }
  {
    studies::PaperConfig c;
    c.sim_runs = 10;
    Expect("paper --runs 10", studies::EstimatePaper(c), {"paper", "--runs", "10"});
  }
  {
    const std::vector<std::string> set{"simulation.horizon=2s"};
    const sim::SceneConfig s = Load("formation_keeping_80_wheeled", set);
    studies::ValidityConfig c;
    c.gains = {0.4};
    c.spreads = {1};
    Expect("validity formation_keeping 2s, 1 cell", studies::EstimateValidity(s, s.robots.model, c),
           {"validity", Scene("formation_keeping_80_wheeled"), "--set", set[0], "--gains", "0.4",
            "--spreads", "1"});
  }
}

}  // namespace
}  // namespace qocsim
