#pragma once
// periods.svg: the fleet AUC against the period under both policies, and what became of the
// commands.
#include <string>
#include <vector>

#include "render/plot.h"
#include "studies/periods.h"

namespace qocsim::viz {

render::Figure PeriodsFigure(const std::vector<studies::PeriodRow>& rows, const std::string& title,
                             double unstable_auc);

}  // namespace qocsim::viz
