// qocsim compare: flags and printing around viz::RunCompare (viz/compare.h).
#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/video_flags.h"
#include "viz/compare.h"

namespace qocsim::app {
namespace {

struct CompareOptions {
  viz::CompareRequest request;
  std::string seed;
};

int Compare(const CompareOptions& o) {
  viz::CompareRequest request = o.request;
  auto seed = SeedAndModelOverrides(o.seed, "");
  if (!seed.ok()) return ReportError(seed.error());
  request.set = std::move(*seed);
  std::optional<Progress> frames;  // from the first frame: its ETA counts drawing only
  auto doc = viz::RunCompare(request, Note, [&](std::size_t done, std::size_t total) {
    if (!frames) frames.emplace("qocsim compare", "frames");
    frames->Update(done, total);
  });
  if (!doc.ok()) return ReportError(doc.error());
  for (const auto& p : (*doc)["panels"]) {
    std::printf(
        "%-24s fleet AUC %.6g s, QoC %.4f, %ld/%ld loops lost, %ld contact episodes, %ld safety "
        "interventions, %ld deadlocks\n",
        p["label"].get<std::string>().c_str(), p["fleet_auc_s"].get<double>(),
        p["qoc"].get<double>(), p["loops_lost"].get<long>(), p["loops_sent"].get<long>(),
        p["contact_episodes"].get<long>(), p["safety_interventions"].get<long>(),
        p["deadlocks"].get<long>());
  }
  std::printf("wrote %s\n", request.out.c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterCompareCommand(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  viz::CompareRequest& r = o->request;
  app.add_option("scene", r.scene, "Scene file (YAML)")->required();
  app.add_option("--panel", r.panels,
                 "A panel: 'LABEL: key=value; ...' (scene overrides as --set; network=perfect "
                 "for a perfect network); 2 to 6, left to right")
      ->required();
  app.add_option("--out", r.out, "Output directory")->capture_default_str();
  app.add_option("--seed", o->seed, "Override simulation.seed (the same for every panel)");
  AddForceFlag(app, r.force);
  AddVideoOptions(app, r.video, true);
  return [o] { return Compare(*o); };
}

}  // namespace qocsim::app
