#pragma once
// Small value types shared by the consensus model, its metrics and the QoC table.
#include "core/geometry.h"

namespace qocsim::control {

using core::Point2;

}  // namespace qocsim::control
