#pragma once
// qocsim compare: the same scene run in two or more variants on the same seed (so the same
// packet draws), each panel labelled: ideal against physical robots, one ablation level or
// scheme against another, the actual network against a perfect one. The command line and the
// Python module (qocsim.compare) fill the same request.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/monte_carlo.h"
#include "core/result.h"
#include "viz/video_options.h"

namespace qocsim::viz {

struct CompareRequest {
  std::string scene;
  std::vector<std::string> set;     // key.path=value for every panel (the seed), before theirs
  std::vector<std::string> panels;  // "LABEL: key=value; ..."; network=perfect; 2 to 6
  std::string out = "out/compare";
  std::string panels_name = "--panel";  // how the caller spells the panels, for errors
  bool force = false;                   // work above the resource limits
  VideoOptions video = Wide();          // no video and no frames: the files only

  // Panels side by side: a wider frame than a run's.
  static VideoOptions Wide() {
    VideoOptions v;
    v.size = "1920x720";
    return v;
  }
};

// Every panel compiled and checked (one fleet over one time) and the work estimated before any
// output exists; then each panel run and its files staged in `out`: panel_K/trajectory.csv,
// recording.json, scene.resolved.yaml, then compare.json, curves.svg (each panel's mean
// disagreement), report.html, and the side-by-side video and/or frames when asked. Nothing is
// published when a step fails. `note` receives a line per stage, `progress` each frame drawn.
// Returns compare.json.
core::Result<nlohmann::ordered_json> RunCompare(const CompareRequest& request,
                                                const std::function<void(const std::string&)>& note,
                                                const control::ProgressFn& progress = {});

}  // namespace qocsim::viz
