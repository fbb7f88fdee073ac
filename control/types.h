#pragma once
// Small value types shared by the consensus model, its metrics and the QoC table.
#include <cstdint>

namespace qocsim::control {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

}  // namespace qocsim::control
