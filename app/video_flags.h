#pragma once
// The video and frame flags of run, compare and render, into viz::VideoOptions.
#include "viz/video_output.h"

namespace CLI {
class App;
}  // namespace CLI

namespace qocsim::app {

void AddVideoOptions(CLI::App& app, viz::VideoOptions& v, bool with_video_flag);

}  // namespace qocsim::app
