#pragma once
// ablation.svg: what the network costs at each effect level of the physical-effects ablation.
#include "render/plot.h"
#include "studies/ablation.h"

namespace qocsim::viz {

// Per level, the fleet AUC with a perfect network and with the scene's, with their 95% CIs over
// seeds; and Q_net.
render::Figure AblationNetworkFigure(const studies::AblationResult& r);

}  // namespace qocsim::viz
