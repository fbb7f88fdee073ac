#include "app/video_flags.h"

#include <CLI/CLI.hpp>

namespace qocsim::app {

void AddVideoOptions(CLI::App& app, viz::VideoOptions& v, bool with_video_flag) {
  if (with_video_flag) app.add_option("--video", v.video, "Write an MP4 (H.264) of the run");
  app.add_option("--frames", v.frames_dir, "Write every frame as PNG into this directory");
  app.add_option("--fps", v.fps, "Frames per second (recording and video)")->capture_default_str();
  app.add_option("--size", v.size, "Frame size WIDTHxHEIGHT")->capture_default_str();
  app.add_option("--camera", v.camera, "top | perspective | follow (needs --follow)")
      ->capture_default_str();
  app.add_option("--follow", v.follow,
                 "Robot id the follow camera follows; the overlay shows its planned slots");
  app.add_option("--camera-path", v.camera_path,
                 "Camera keyframes, CSV t_s,x_m,y_m,distance_m,azimuth_deg,elevation_deg");
  app.add_option("--msaa", v.msaa, "Multisampling: 1, 2, 4, 8")->capture_default_str();
  app.add_option("--mesh", v.mesh, "AGV mesh (OBJ, glTF, STL); default a box of the AGV's size");
  app.add_option("--gl", v.gl,
                 "Off-screen GL: auto (EGL device, EGL surfaceless, OSMesa) | egl | "
                 "osmesa")
      ->capture_default_str();
  app.add_option("--font", v.font, "TrueType font of the overlay (default DejaVu Sans)");
  app.add_option("--ideal-size", v.ideal_size, "Disc diameter of an ideal robot [m]")
      ->capture_default_str();
  app.add_flag("--show-lookahead", v.show_lookahead, "Mark each robot's controlled point");
  app.add_flag("--no-overlay", v.no_overlay, "Frames without text, legend, inset or scale bar");
}

}  // namespace qocsim::app
