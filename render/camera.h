#pragma once
// Camera matrices (no GL): what the backends draw with and what overlays place labels with.
#include <Eigen/Dense>

#include "core/geometry.h"
#include "render/render_scene.h"

namespace qocsim::render {

// Clip-space transform of world points for a width x height image.
Eigen::Matrix4f ViewProjection(const Camera& camera, int width, int height);

// The pixel (origin top-left) a world point lands on; false when behind the camera.
bool ProjectToPixel(const Eigen::Matrix4f& view_proj, int width, int height, double x, double y,
                    double z, float& px, float& py);

// The world position of a point given in a body's frame.
core::Pose3 InBodyFrame(const core::Pose3& body, double x, double y, double z);

// How many metres one pixel spans on the floor at the target.
double MetresPerPixel(const Camera& camera, int height);

}  // namespace qocsim::render
