#pragma once
// Frames and videos of a recorded run: the recording turned into render scenes (AGVs coloured
// by their disagreement, a flash on a lost packet, the meeting point, trails, the live
// disagreement curve and the slot timeline), drawn off screen, written as PNGs and/or MP4.
#include <string>

#include "core/result.h"
#include "render/render_scene.h"
#include "sim/recording.h"

namespace qocsim::app {

struct VideoOptions {
  std::string video;       // MP4 path (empty: none)
  std::string frames_dir;  // PNG per frame (empty: none)
  std::string size = "1280x720";
  std::string camera = "perspective";  // top | perspective | follow
  std::string mesh;                    // OBJ/glTF/STL (empty: a box)
  int msaa = 1;
  int fps = 30;
};

// Checks the options (before any simulation).
core::Status ValidateVideoOptions(const VideoOptions& o);
core::Status RenderRecording(const sim::Recording& recording, const VideoOptions& o);
// The scene of frame f.
render::RenderScene SceneOfFrame(const sim::Recording& r, std::size_t f,
                                 render::CameraPreset camera, const std::vector<double>& mean_delta,
                                 double extent);

}  // namespace qocsim::app
