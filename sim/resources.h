#pragma once
// What the commands' work costs, estimated from their parameters before any of it is done
// (core/resources.h): the closed loop of a scene, repeated `runs` times, and a QoC table.
#include <cstddef>

#include "control/qoc_table.h"
#include "core/resources.h"
#include "sim/scene.h"

namespace qocsim::sim {

// `runs` closed loops of the scene (a run and its perfect-network twin: 2), the first recording
// frames every `frame_interval_ns` (0: none).
core::WorkEstimate EstimateClosedLoops(const SceneConfig& scene, std::size_t runs,
                                       core::TimeNs frame_interval_ns);
// A QoC table of `points` points.
core::WorkEstimate EstimateTable(const control::QocTableConfig& config, std::size_t points);
// Drawing `frames` frames of `robots` AGVs at width x height.
core::WorkEstimate EstimateRender(std::size_t frames, int robots, int width, int height);

}  // namespace qocsim::sim
