#pragma once
// sweep.svg of a sweep that runs closed loops.
#include "batch/sweep.h"
#include "render/plot.h"

namespace qocsim::viz {

// sweep.svg (compute: run): the first two metrics against the first axis, one series per value
// of the other axes, with their 95% CIs.
render::Figure SweepFigure(const batch::SweepSpec& spec, const batch::SweepSummary& summary);

}  // namespace qocsim::viz
