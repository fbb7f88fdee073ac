#pragma once
// Planar geometry shared by the consensus model, the AGVs and the renderer.

namespace qocsim::core {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

}  // namespace qocsim::core
