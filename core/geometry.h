#pragma once
// Geometry shared by the consensus model, the AGVs and the renderer.

namespace qocsim::core {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

// A rigid body's pose: position [m] and Z-Y-X Euler angles [rad] (yaw about z, then pitch about
// the new y, then roll about the new x), z up.
struct Pose3 {
  double x = 0.0, y = 0.0, z = 0.0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
};

}  // namespace qocsim::core
