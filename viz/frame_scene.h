#pragma once
// The frames of a recorded run as render scenes: every AGV at its body pose with its wheels
// (ideal robots as discs), the meeting point or formation slots, trails, and an overlay that
// says what is shown: scene, model, scheme and pattern, time and real-time factor, fleet AUC and
// losses so far, a legend for every colour, a log-scale disagreement inset placed where it hides
// the fewest robots, a scale bar, and the network's failures per period with the plan's slots.
#include <functional>
#include <string>
#include <vector>

#include "core/result.h"
#include "render/render_scene.h"
#include "sim/recording.h"

namespace qocsim::viz {

enum class CameraMode { kTop, kPerspective, kFollow };

// A camera keyframe: the orbit camera at time t; frames between keyframes interpolate.
struct CameraKey {
  double t = 0;
  double x = 0, y = 0, distance = 10, azimuth_deg = -80, elevation_deg = 42;
};

struct FrameOptions {
  CameraMode camera = CameraMode::kPerspective;
  int follow = -1;              // robot the camera follows and the overlay shows the slots of
  std::vector<CameraKey> path;  // non-empty: the camera path, replacing `camera`
  double ideal_size = 0.25;     // disc diameter of an ideal robot [m]
  bool show_lookahead = false;  // a marker on each controlled point
  bool overlay = true;          // text, legend, inset, scale bar, network strip
  std::string label;            // a panel label above the title (comparison videos)
  double fps = 30;              // video frames per second, for the real-time factor
};

// Reads a camera path: CSV with the header t_s,x_m,y_m,distance_m,azimuth_deg,elevation_deg,
// times increasing from 0.
core::Result<std::vector<CameraKey>> LoadCameraPath(const std::string& path);

// Measures text in pixels (the renderer's font).
using TextWidthFn = std::function<float(const std::string&, int)>;

class FrameComposer {
 public:
  FrameComposer(const sim::Recording& recording, const FrameOptions& options, int width, int height,
                TextWidthFn text_width);
  render::RenderScene Compose(std::size_t f) const;
  // Which corner the inset sits in (0 top-left, 1 top-right, 2 bottom-left, 3 bottom-right).
  int inset_corner() const { return inset_corner_; }

 private:
  render::Camera CameraAt(std::size_t f) const;
  void AddWorld(render::RenderScene& s, std::size_t f) const;
  // The overlay, one panel each: title, legend, inset, loss strip, slot bar, scale bar.
  void AddOverlay(render::RenderScene& s, std::size_t f) const;
  struct Pen;
  void AddTitle(const Pen& pen, std::size_t f) const;
  void AddLegend(const Pen& pen) const;
  struct LegendItem {
    render::Rgb colour;
    std::string what;
    bool ramp = false;  // the disagreement colour ramp instead of one colour
  };
  // Every colour the frames show, in the legend's order.
  std::vector<LegendItem> LegendItems() const;
  void AddInset(const Pen& pen, std::size_t f) const;
  void AddLossStrip(const Pen& pen, std::size_t f) const;
  void AddSlotBar(const Pen& pen) const;
  void AddScaleBar(const Pen& pen) const;
  struct Box {
    float x0, y0, x1, y1;
  };
  Box InsetBox(int corner) const;
  struct Strip {  // the bottom strip [px]: its box, the slot bar's width, the bars' top and bottom
    float x0, y0, x1, y1, slots_w, by0, by1;
  };
  Strip StripBox() const;

  const sim::Recording& r_;
  FrameOptions o_;
  int w_, h_;
  float ui_;  // overlay scale: 1 at 720 px high and 1000 px wide
  TextWidthFn text_width_;
  double extent_ = 2;               // half-size of the scene around the meeting point
  std::vector<double> mean_delta_;  // per frame [m]
  std::vector<double> fleet_auc_;   // per frame, sum_i int |delta_i|^2 / sum |delta_i(0)|^2
  std::vector<double> d0_;          // per robot |delta_i(0)|
  struct SoFar {                    // loops lost in the periods started so far
    long uplink = 0, late = 0, downlink = 0;
    std::size_t periods = 0;
  };
  std::vector<SoFar> so_far_;  // per frame
  int inset_corner_ = 2;
  std::size_t legend_rows_ = 0;  // LegendItems().size(): the top-right inset goes below them
};

}  // namespace qocsim::viz
