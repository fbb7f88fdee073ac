#pragma once
// What happened in a run, for report.html: faults first (diverged, a body off the floor, robots
// deadlocked at the end), then warnings with their numbers (contacts, a body peak beyond its
// declared limit, growth, robots not settled), then the run's headline figures.
#include <vector>

#include "agv/fleet.h"
#include "sim/run_io.h"
#include "viz/html_report.h"

namespace qocsim::viz {

// `limits`: the robots' declared limits (the scene's robots.*).
std::vector<Finding> RunFindings(const sim::FleetRow& row, const agv::AgvParams& limits);

}  // namespace qocsim::viz
