#pragma once
// A run's outputs as `qocsim run` writes them: its files and its one-line summary.
#include <string>

#include "core/atomic_file.h"
#include "sim/experiment.h"
#include "sim/recording.h"

namespace qocsim::viz {

// A run's files into its staged output directory: trajectory.csv, recording.json, contacts.csv,
// metrics.json, curves.csv and curves.svg, plan.json (slot links), scene.resolved.yaml and
// report.html (which links `video` when one is written).
core::Status WriteRunFiles(const std::string& scene_name, const sim::Experiment& run,
                           const sim::SceneRun& runs, const sim::Recording& recording,
                           const std::string& video, core::OutputDir& outputs);

// The run's one-line summary: AUC, Q_net, the bodies' peaks against their limits, packets,
// contacts and safety, and any verdict (diverged, deadlocked, a physical fault).
std::string RunSummaryLine(const std::string& scene_name, const sim::SceneConfig& scene,
                           const sim::ClosedLoopResult& result,
                           const sim::ClosedLoopResult* reference, const std::string& out_dir);

}  // namespace qocsim::viz
