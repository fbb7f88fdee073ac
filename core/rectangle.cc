#include "core/rectangle.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace qocsim::core {
namespace {

std::array<Point2, 4> Corners(const Rectangle& r) {
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  const double lx = c * r.half_length, ly = s * r.half_length;
  const double wx = -s * r.half_width, wy = c * r.half_width;
  const Point2 o = r.centre;
  return {{{o.x + lx + wx, o.y + ly + wy},
           {o.x - lx + wx, o.y - ly + wy},
           {o.x - lx - wx, o.y - ly - wy},
           {o.x + lx - wx, o.y + ly - wy}}};
}

// Half-extent of r projected on the unit axis (ax, ay).
double Radius(const Rectangle& r, double ax, double ay) {
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  return r.half_length * std::abs(c * ax + s * ay) + r.half_width * std::abs(-s * ax + c * ay);
}

double SegmentDistance(Point2 p, Point2 a, Point2 b) {
  const double ex = b.x - a.x, ey = b.y - a.y;
  const double len2 = ex * ex + ey * ey;
  const double t =
      len2 > 0 ? std::clamp(((p.x - a.x) * ex + (p.y - a.y) * ey) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - a.x - t * ex, p.y - a.y - t * ey);
}

}  // namespace

bool Overlap(const Rectangle& a, const Rectangle& b) {
  const double dx = b.centre.x - a.centre.x, dy = b.centre.y - a.centre.y;
  for (double axis : {a.yaw, a.yaw + M_PI / 2, b.yaw, b.yaw + M_PI / 2}) {
    const double ax = std::cos(axis), ay = std::sin(axis);
    if (std::abs(dx * ax + dy * ay) > Radius(a, ax, ay) + Radius(b, ax, ay)) return false;
  }
  return true;
}

double Gap(const Rectangle& a, const Rectangle& b) {
  if (Overlap(a, b)) return 0.0;
  // Apart convex polygons: the least distance is from a corner of one to an edge of the other.
  const std::array<Point2, 4> ca = Corners(a), cb = Corners(b);
  double gap = INFINITY;
  for (int k = 0; k < 4; ++k) {
    for (int e = 0; e < 4; ++e) {
      gap = std::min(gap, SegmentDistance(ca[k], cb[e], cb[(e + 1) % 4]));
      gap = std::min(gap, SegmentDistance(cb[k], ca[e], ca[(e + 1) % 4]));
    }
  }
  return gap;
}

double Gap(const Rectangle& r, Point2 p) {
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  const double dx = p.x - r.centre.x, dy = p.y - r.centre.y;
  const double along = std::max(std::abs(c * dx + s * dy) - r.half_length, 0.0);
  const double across = std::max(std::abs(-s * dx + c * dy) - r.half_width, 0.0);
  return std::hypot(along, across);
}

Rectangle RectangleBehind(Point2 point, double yaw, double offset, double half_length,
                          double half_width) {
  return {{point.x - offset * std::cos(yaw), point.y - offset * std::sin(yaw)},
          yaw,
          half_length,
          half_width};
}

double HeadingFreeDistance(double half_length, double half_width, double offset, double gap) {
  return 2 * std::hypot(half_length, half_width) + 2 * offset + gap;
}

}  // namespace qocsim::core
