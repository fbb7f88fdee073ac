#pragma once
// design.svg: per late-command policy, the fleet AUC over (period, kappa N tau), the mean-square
// (or Monte-Carlo) stable cells outlined, the best point and the scene's named in the title.
#include <string>

#include "render/plot.h"
#include "studies/design.h"

namespace qocsim::viz {

render::Figure DesignFigure(const studies::Design& design, const studies::DesignConfig& config,
                            const std::string& title);

}  // namespace qocsim::viz
