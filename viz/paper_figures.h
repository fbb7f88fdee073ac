#pragma once
// The paper command's figures: QoC per scheme, delay per robot, QoC against the TDD pattern.
#include "render/plot.h"
#include "studies/paper.h"

namespace qocsim::viz {

// Mean QoC per scheme, one panel per distribution, one bar series per pattern.
render::Figure QocPerScheme(const studies::PaperResults& r, scheduler::ReliabilityRule rule);
// Each robot's loop delay under each scheme, sorted.
render::Figure DelayPerRobot(const studies::PaperResults& r, scheduler::ReliabilityRule rule);
// QoC per scheme against the TDD pattern, d2.
render::Figure QocVsPattern(const studies::PaperResults& r, scheduler::ReliabilityRule rule);

}  // namespace qocsim::viz
