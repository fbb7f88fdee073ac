#pragma once
// Frames and videos of a recorded run: the recording turned into render scenes
// (viz/frame_scene.h), drawn off screen, written as PNGs and/or MP4.
#include <optional>
#include <string>

#include "control/monte_carlo.h"
#include "core/atomic_file.h"
#include "core/resources.h"
#include "core/result.h"
#include "render/gl_renderer.h"
#include "sim/recording.h"
#include "viz/frame_scene.h"
#include "viz/video_options.h"

namespace qocsim::viz {

// Checks the options (before any simulation); `robots` > 0 checks --follow against it.
core::Status ValidateVideoOptions(const VideoOptions& o, int robots = 0);
// The frame options the video options give (already validated).
FrameOptions ToFrameOptions(const VideoOptions& o);

// The work of drawing `frames` frames of `robots` AGVs (options already validated).
core::WorkEstimate RenderWork(std::size_t frames, int robots, const VideoOptions& o);

// Where --video and --frames are written, checked before any work. Inside the command's output
// directory (`out`, when it has one) they are staged with it and appear with it; outside it,
// --frames is an output directory of its own (published by Publish()) and --video a file renamed
// into place when encoded.
class VideoTargets {
 public:
  static core::Result<VideoTargets> Prepare(const VideoOptions& o, const core::OutputDir* out);
  const VideoOptions& staged() const { return staged_; }  // the options with the paths to write
  core::Status Publish();

 private:
  VideoOptions staged_;
  std::optional<core::OutputDir> frames_;
};
// `progress` is told of each frame drawn (and encoded: frames go to the encoder as drawn).
core::Status RenderRecording(const sim::Recording& recording, const VideoOptions& o,
                             const control::ProgressFn& progress = {});

// qocsim render: the recorded run in `dir` (its recording.json) drawn again into o.video and/or
// o.frames_dir, each checked before any drawing; nothing is published when drawing fails.
// Returns the number of frames.
core::Result<std::size_t> RenderRunDirectory(const std::string& dir, const VideoOptions& o,
                                             const control::ProgressFn& progress = {});

// Runs drawn side by side, each panel labelled, into one video or frame sequence (the panels'
// frame counts already checked equal).
struct Panel {
  const sim::Recording* recording;
  std::string label;
};
core::Status RenderPanels(const std::vector<Panel>& panels, const VideoOptions& o,
                          const control::ProgressFn& progress = {});

// The --size option as width and height.
core::Result<std::pair<int, int>> ParseSize(const std::string& s);

}  // namespace qocsim::viz
