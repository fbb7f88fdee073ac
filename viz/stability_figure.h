#pragma once
// stability.svg: the mean-square stable region in the (delay, reliability) plane per gain.
#include <string>
#include <vector>

#include "control/stability.h"
#include "render/plot.h"

namespace qocsim::viz {

// Stable above each gain's curve, with the reliability the backhaul law `law` gives overlaid.
render::Figure StabilityFigure(const std::vector<control::StabilityRow>& rows,
                               const control::StabilityConfig& c, const std::string& law);

}  // namespace qocsim::viz
