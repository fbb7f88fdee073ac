#pragma once
// Oriented rectangles in the plane (AGV footprints, scanner fields): whether two overlap and the
// exact distance between them.
#include "core/geometry.h"

namespace qocsim::core {

struct Rectangle {
  Point2 centre;
  double yaw = 0.0;                            // of the length axis [rad]
  double half_length = 0.0, half_width = 0.0;  // [m]
};

// Whether a and b share any point (separating axes).
bool Overlap(const Rectangle& a, const Rectangle& b);

// The least distance between a point of a and a point of b [m]; 0 when they overlap.
double Gap(const Rectangle& a, const Rectangle& b);

// The least distance from p to the rectangle [m]; 0 inside it.
double Gap(const Rectangle& r, Point2 p);

}  // namespace qocsim::core
