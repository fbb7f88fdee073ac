#include "sim/footprint.h"

#include <cmath>

#include "core/rectangle.h"

namespace qocsim::sim {
namespace {

core::Rectangle Body(const Footprint& f, core::Point2 p, double yaw, double grow) {
  return core::RectangleBehind(p, yaw, f.lookahead, f.length / 2 + grow, f.width / 2 + grow);
}

}  // namespace

core::Point2 BodyCentre(const Footprint& f, core::Point2 p, double yaw) {
  return Body(f, p, yaw, 0.0).centre;
}

bool Clear(const Footprint& f, core::Point2 a, double ya, core::Point2 b, double yb,
           double clearance) {
  const core::Rectangle ra = Body(f, a, ya, clearance / 2), rb = Body(f, b, yb, clearance / 2);
  const double dx = rb.centre.x - ra.centre.x, dy = rb.centre.y - ra.centre.y;
  // Circles apart: no need for the separating axes.
  if (std::hypot(dx, dy) > 2 * std::hypot(ra.half_length, ra.half_width)) return true;
  return !core::Overlap(ra, rb);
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
  return core::HeadingFreeDistance(f.length / 2, f.width / 2, f.lookahead, clearance);
}

}  // namespace qocsim::sim
