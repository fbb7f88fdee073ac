#pragma once
// JSON has no NaN or infinity: a non-finite number (a diverged AUC, a metric with no mean) is
// written as null, everywhere qocsim writes JSON.
#include <cmath>
#include <nlohmann/json.hpp>

namespace qocsim::core {

inline nlohmann::ordered_json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace qocsim::core
