#pragma once
// validity.svg: where the QoC table predicts the physical AGVs, and what the network costs them.
#include "render/plot.h"
#include "studies/validity.h"

namespace qocsim::viz {

// Two heatmaps over (spread, gain): physical / ideal fleet AUC with the validity region
// outlined, and the physical fleet's Q_net.
render::Figure ValidityFigure(const studies::ValidityMap& m);

}  // namespace qocsim::viz
