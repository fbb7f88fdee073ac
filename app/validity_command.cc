// qocsim validity: where the paper's QoC table predicts the physical AGVs (studies/validity.h).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/atomic_file.h"
#include "render/plot.h"
#include "sim/resources.h"
#include "studies/validity.h"
#include "viz/validity_figure.h"

namespace qocsim::app {
namespace {

struct ValidityOptions {
  std::string scene, out = "out/validity", model;
  std::vector<std::string> set;
  studies::ValidityConfig config;
  bool force = false;
};

int Validity(const ValidityOptions& o) {
  auto scene = LoadSceneWithFlags(o.scene, o.set, "", o.model);
  if (!scene.ok()) return ReportError(scene.error());
  if (auto st =
          core::CheckResources(studies::EstimateValidity(*scene, scene->robots.model, o.config),
                               o.force, core::AtFlag("--seeds"));
      !st.ok()) {
    return ReportError(st.error());
  }
  Note(fmt::format("qocsim validity: {} cells, each its own table and plan...",
                   o.config.gains.size() * o.config.spreads.size()));
  auto plan = studies::PrepareValidity(*scene, o.config);
  if (!plan.ok()) return ReportError(AsFlag(plan.error()));
  auto outputs = core::OutputDir::Open(o.out);
  if (!outputs.ok()) return ReportError(outputs.error());
  Progress progress("qocsim validity", "runs");
  auto map = studies::RunValidity(*plan, progress.Callback());
  if (!map.ok()) return ReportError(map.error());
  const std::string md = studies::ValidityMarkdown(*map);
  for (const auto& st :
       {outputs->Write("validity.csv", studies::ValidityCsv(*map)),
        outputs->Write("validity.json", studies::ValidityJson(*map)),
        outputs->Write("validity.md", md),
        outputs->Write("validity.svg", render::RenderSvg(viz::ValidityFigure(*map)))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  std::printf("%s", md.c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterValidityCommand(CLI::App& app) {
  auto o = std::make_shared<ValidityOptions>();
  app.add_option("scene", o->scene, "Scene file (YAML) with a physical model")->required();
  app.add_option("--out", o->out, "Output directory")->capture_default_str();
  app.add_option("--gains", o->config.gains, "kappa N tau values (comma-separated)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--spreads", o->config.spreads,
                 "initial spreads as multiples of the scene's (its square, spacing or jitter)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--seeds", o->config.seeds, "seeds per cell")->capture_default_str();
  app.add_flag("--fixed-layout", o->config.fixed_layout,
               "Every seed on the scene seed's layout and headings (seeds then vary the packets "
               "only)");
  app.add_option("--valid-ratio", o->config.valid_ratio,
                 "physical / ideal fleet AUC up to which the table predicts the AGVs")
      ->capture_default_str();
  app.add_option("--model", o->model, "override the scene's robots.model");
  app.add_option("--set", o->set, "Override any scene value: key.path=value (repeatable)");
  AddForceFlag(app, o->force);
  return [o] { return Validity(*o); };
}

}  // namespace qocsim::app
