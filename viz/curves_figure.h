#pragma once
// The disagreement curves of runs (mean, and p50 / p90 / max for a single run) as a figure: what
// run, ablation and compare draw.
#include <string>
#include <utility>
#include <vector>

#include "render/plot.h"
#include "sim/run_io.h"

namespace qocsim::viz {

render::Figure CurvesFigure(
    const std::vector<std::pair<std::string, sim::DisagreementCurve>>& curves,
    const std::string& title);

}  // namespace qocsim::viz
