#pragma once
// The QoC table as a figure like the paper's "AUC variation vs delay and reliability".
#include "control/qoc_table.h"
#include "render/plot.h"

namespace qocsim::viz {

render::Figure TableFigure(const control::QocTable& table, const control::QocTableConfig& config);

}  // namespace qocsim::viz
