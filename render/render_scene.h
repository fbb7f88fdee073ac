#pragma once
// What a frame shows, with no GL in it: built from a recorded run, drawn by a backend. The world
// part (meshes, floor lines) is in metres, z up; the overlay part (panels, lines, text) in
// pixels, origin at the top-left corner, y down.
#include <string>
#include <vector>

#include "core/geometry.h"

namespace qocsim::render {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

// A camera orbiting `target`: azimuth from +x counter-clockwise, elevation above the floor.
// Orthographic cameras show 2 half_height metres vertically; perspective ones have a 46 deg
// vertical field of view at `distance`.
struct Camera {
  bool orthographic = false;
  double target_x = 0, target_y = 0, target_z = 0;
  double distance = 20, azimuth_deg = -80, elevation_deg = 42;
  double half_height = 10;  // orthographic only [m]
};

// One instance of a mesh: its pose, a per-axis scale of the mesh's own size, a colour.
struct MeshInstance {
  core::Pose3 pose;
  float sx = 1, sy = 1, sz = 1;
  Rgb colour;
};

struct WorldLine {  // a segment in metres
  float x0, y0, z0, x1, y1, z1;
  Rgb colour;
};

struct OverlayRect {  // a filled rectangle in pixels
  float x0, y0, x1, y1;
  Rgb colour;
  float alpha = 1;
};

struct OverlayLine {  // a segment in pixels, `width` pixels wide
  float x0, y0, x1, y1;
  Rgb colour;
  float width = 1;
};

enum class Anchor { kLeft, kCentre, kRight };

struct OverlayText {  // UTF-8; (x, y) is the baseline at the anchor
  std::string text;
  float x = 0, y = 0;
  int size_px = 14;
  Rgb colour;
  Anchor anchor = Anchor::kLeft;
};

struct RenderScene {
  Camera camera;
  Rgb background{0.93f, 0.94f, 0.96f};
  core::Point2 floor_centre;         // the floor grid around it
  double floor_extent = 20.0;        // half-size of the floor grid [m]
  std::vector<MeshInstance> bodies;  // the AGV mesh
  std::vector<MeshInstance> wheels;  // a cylinder of radius 1 and width 1 along y
  std::vector<MeshInstance> discs;   // a cylinder of diameter 1 and height 1 along z
  std::vector<WorldLine> lines;      // trails, rings, formation
  std::vector<OverlayRect> rects;
  std::vector<OverlayLine> overlay_lines;
  std::vector<OverlayText> texts;
};

}  // namespace qocsim::render
