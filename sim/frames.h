#pragma once
// Frames for the renderer: every robot's controlled point, heading, body pose and whether its
// loop failed in the current period, at a fixed interval of simulated time (never wall-clock).
#include <vector>

#include "core/geometry.h"
#include "core/units.h"

namespace qocsim::sim {

struct Frame {
  double t = 0;
  std::vector<core::Point2> points;
  std::vector<double> yaw;
  std::vector<char> lost;
  std::vector<core::Pose3> bodies;  // each chassis frame (agv::Pose); empty for ideal robots
  std::vector<char> safety;         // agv::SafetyState per robot; empty: no safety layer
  std::vector<char> contact;        // touching another robot (physics models)
};

// Hands out the frame times 0, interval, 2 interval, ... up to the horizon, in order.
class FrameRecorder {
 public:
  FrameRecorder(core::TimeNs interval_ns, core::TimeNs horizon_ns)
      : interval_ns_(interval_ns), horizon_ns_(horizon_ns) {}

  // The frame times before `end_ns` (or at it, when `inclusive`) not yet handed out, in order.
  std::vector<core::TimeNs> TakeDue(core::TimeNs end_ns, bool inclusive) {
    std::vector<core::TimeNs> due;
    while (interval_ns_ > 0 && next_ns_ <= horizon_ns_ &&
           (inclusive ? next_ns_ <= end_ns : next_ns_ < end_ns)) {
      due.push_back(next_ns_);
      next_ns_ += interval_ns_;
    }
    return due;
  }

  Frame& Add(core::TimeNs t_ns, std::vector<core::Point2> points, std::vector<double> yaw,
             const std::vector<char>& lost, std::vector<core::Pose3> bodies = {}) {
    return frames_.emplace_back(Frame{
        core::ToSeconds(t_ns), std::move(points), std::move(yaw), lost, std::move(bodies), {}, {}});
  }

  std::vector<Frame> Take() { return std::move(frames_); }

 private:
  core::TimeNs interval_ns_, horizon_ns_;
  core::TimeNs next_ns_ = 0;
  std::vector<Frame> frames_;
};

}  // namespace qocsim::sim
