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

// The rectangle of a body whose reference point lies `offset` ahead of its centre along `yaw`
// (an AGV's footprint from its controlled point).
Rectangle RectangleBehind(Point2 point, double yaw, double offset, double half_length,
                          double half_width);

// How far apart two such reference points must be for the rectangles to be at least `gap` apart
// whatever their headings: each rectangle lies within its circumscribed circle, around a centre
// `offset` from its point.
double HeadingFreeDistance(double half_length, double half_width, double offset, double gap);

}  // namespace qocsim::core
