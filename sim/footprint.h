#pragma once
// AGV footprints for legal initial states: an oriented rectangle (the body) whose centre sits
// `lookahead` behind the controlled point. Two bodies are clear when their rectangles, each grown
// by clearance / 2 on every side, do not overlap (separating axes; the grown corners are square,
// so the test is slightly conservative at the corners).
#include <optional>
#include <utility>
#include <vector>

#include "core/geometry.h"

namespace qocsim::sim {

struct Footprint {
  double length = 0.0, width = 0.0;  // [m]
  double lookahead = 0.0;            // controlled point ahead of the body centre [m]
};

core::Point2 BodyCentre(const Footprint& f, core::Point2 controlled, double yaw);

// Whether the bodies whose controlled points are a and b (headings ya, yb) are `clearance` apart.
bool Clear(const Footprint& f, core::Point2 a, double ya, core::Point2 b, double yb,
           double clearance);

// The first pair of robots (i < j) whose bodies are closer than `clearance`, if any.
std::optional<std::pair<int, int>> FirstOverlap(const Footprint& f,
                                                const std::vector<core::Point2>& points,
                                                const std::vector<double>& yaw, double clearance);

// The smallest distance between two formation slots (controlled points) at which the bodies are
// clear whatever their headings: the bodies' circumscribed circles, each around a centre within
// `lookahead` of its slot.
double SlotPitch(const Footprint& f, double clearance);

}  // namespace qocsim::sim
