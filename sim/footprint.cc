#include "sim/footprint.h"

#include <algorithm>
#include <cmath>

namespace qocsim::sim {
namespace {

// Half-extent of a rectangle (half length hl along yaw, half width hw) projected on a unit axis.
double Radius(double hl, double hw, double yaw, double ax, double ay) {
  return hl * std::abs(std::cos(yaw) * ax + std::sin(yaw) * ay) +
         hw * std::abs(-std::sin(yaw) * ax + std::cos(yaw) * ay);
}

}  // namespace

core::Point2 BodyCentre(const Footprint& f, core::Point2 p, double yaw) {
  return {p.x - f.lookahead * std::cos(yaw), p.y - f.lookahead * std::sin(yaw)};
}

bool Clear(const Footprint& f, core::Point2 a, double ya, core::Point2 b, double yb,
           double clearance) {
  const core::Point2 ca = BodyCentre(f, a, ya), cb = BodyCentre(f, b, yb);
  const double hl = f.length / 2 + clearance / 2, hw = f.width / 2 + clearance / 2;
  const double dx = cb.x - ca.x, dy = cb.y - ca.y;
  if (std::hypot(dx, dy) > 2 * std::hypot(hl, hw)) return true;  // circles apart
  for (double axis_yaw : {ya, ya + M_PI / 2, yb, yb + M_PI / 2}) {
    const double ax = std::cos(axis_yaw), ay = std::sin(axis_yaw);
    const double gap = std::abs(dx * ax + dy * ay);
    if (gap > Radius(hl, hw, ya, ax, ay) + Radius(hl, hw, yb, ax, ay)) return true;
  }
  return false;
}

std::optional<std::pair<int, int>> FirstOverlap(const Footprint& f,
                                                const std::vector<core::Point2>& points,
                                                const std::vector<double>& yaw, double clearance) {
  for (std::size_t j = 1; j < points.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (!Clear(f, points[i], yaw[i], points[j], yaw[j], clearance)) {
        return std::pair{static_cast<int>(i), static_cast<int>(j)};
      }
    }
  }
  return std::nullopt;
}

double SlotPitch(const Footprint& f, double clearance) {
  return std::hypot(f.length, f.width) + 2 * f.lookahead + clearance;
}

}  // namespace qocsim::sim
