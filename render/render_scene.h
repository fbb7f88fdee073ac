#pragma once
// What a frame shows, with no GL in it: built from a recorded run, drawn by a backend.
#include <string>
#include <vector>

#include "core/geometry.h"

namespace qocsim::render {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

enum class CameraPreset { kTop, kPerspective, kFollow };

struct AgvInstance {
  double x = 0, y = 0, yaw = 0;
  Rgb colour;
  bool flash = false;  // a packet of this robot was lost this period
};

struct RenderScene {
  CameraPreset camera = CameraPreset::kPerspective;
  core::Point2 centre;   // what the camera looks at (the fleet's centroid)
  double extent = 20.0;  // half-size of the view around the centre [m]
  core::Point2 meeting_point;
  std::vector<AgvInstance> agvs;
  std::vector<std::vector<core::Point2>> trails;  // recent controlled-point positions
  // Overlays: the live disagreement curve (values so far, scaled to the y range) and the slot
  // timeline of the period (U/D/S per slot, the current one highlighted).
  std::vector<double> curve_t, curve_value;
  double curve_t_max = 1.0, curve_value_max = 1.0;
  std::string slot_pattern;  // one char per slot of the period
  int current_slot = -1;
};

}  // namespace qocsim::render
