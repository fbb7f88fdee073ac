#pragma once
// What a run's frames and video look like, as one field list: the command line's flags (run,
// compare, render: app/video_flags.h) and the Python functions' keyword arguments (render,
// compare) are both bound from it. A plain struct with no GL behind it, so the Python module
// documents it without loading the render libraries.
#include <limits>
#include <string>

#include "core/fields.h"

namespace qocsim::viz {

struct VideoOptions {
  std::string video;       // MP4 path (empty: none)
  std::string frames_dir;  // PNG per frame (empty: none)
  std::string size = "1280x720";
  std::string camera = "perspective";  // top | perspective | follow
  int follow = -1;                     // robot id (camera follow; its slots in the overlay)
  std::string camera_path;             // keyframe CSV (viz/frame_scene.h), replaces --camera
  std::string mesh;                    // OBJ/glTF/STL (empty: a box)
  std::string gl = "auto";             // auto | egl | osmesa
  std::string font;                    // TrueType file (empty: DejaVu Sans)
  double ideal_size = 0.25;            // [m]
  bool show_lookahead = false;
  bool no_overlay = false;
  int msaa = 1;
  int fps = 30;
  bool force = false;  // render work above the resource limits (each command's own --force)
};

// The checks beyond each kind's range are ValidateVideoOptions' (viz/video_output.h): the size's
// form, the camera and GL names, the files.
template <typename A>
void Fields(A& a, VideoOptions& o) {
  namespace f = core::fields;
  a.Field("video", o.video, f::Text(), "Write an MP4 (H.264) of the run to this file");
  a.Field("frames", o.frames_dir, f::Text(), "Write every frame as PNG into this directory");
  a.Field("fps", o.fps, f::Int(1, 240), "Frames per second (recording and video)");
  a.Field("size", o.size, f::Text(), "Frame size WIDTHxHEIGHT");
  a.Field("camera", o.camera, f::Text(), "top | perspective | follow (needs follow)");
  a.Field("follow", o.follow, f::Int(-1, std::numeric_limits<int>::max()),
          "Robot id the follow camera follows; the overlay shows its planned slots");
  a.Field("camera_path", o.camera_path, f::Text(),
          "Camera keyframes, CSV t_s,x_m,y_m,distance_m,azimuth_deg,elevation_deg");
  a.Field("msaa", o.msaa, f::Int(1, 8), "Multisampling: 1, 2, 4, 8");
  a.Field("mesh", o.mesh, f::Text(), "AGV mesh (OBJ, glTF, STL); default a box of the AGV's size");
  a.Field("gl", o.gl, f::Text(),
          "Off-screen GL: auto (EGL device, EGL surfaceless, OSMesa) | egl | osmesa");
  a.Field("font", o.font, f::Text(), "TrueType font of the overlay (default DejaVu Sans)");
  a.Field("ideal_size", o.ideal_size, f::Real(0.0, 100.0), "Disc diameter of an ideal robot [m]");
  a.Field("show_lookahead", o.show_lookahead, f::Bool(), "Mark each robot's controlled point");
  a.Field("no_overlay", o.no_overlay, f::Bool(), "Frames without text, legend, inset or scale bar");
}

}  // namespace qocsim::viz
