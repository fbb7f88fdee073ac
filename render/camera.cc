#include "render/camera.h"

#include <algorithm>
#include <cmath>

namespace qocsim::render {
namespace {

constexpr float kFovY = 0.8f;  // [rad], 46 deg

Eigen::Matrix4f LookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                       const Eigen::Vector3f& up) {
  const Eigen::Vector3f f = (target - eye).normalized();
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4f Perspective(float fovy, float aspect, float near, float far) {
  const float t = 1.0f / std::tan(fovy / 2);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

Eigen::Matrix4f Ortho(float l, float r, float b, float t, float n, float f) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m(0, 0) = 2 / (r - l);
  m(1, 1) = 2 / (t - b);
  m(2, 2) = -2 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

Eigen::Matrix3d Rotation(const core::Pose3& p) {
  return (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

Eigen::Matrix4f ViewProjection(const Camera& c, int width, int height) {
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const Eigen::Vector3f target(static_cast<float>(c.target_x), static_cast<float>(c.target_y),
                               static_cast<float>(c.target_z));
  if (c.orthographic) {  // straight down, +y up the image
    const float e = static_cast<float>(std::max(c.half_height, 0.1));
    const Eigen::Vector3f eye = target + Eigen::Vector3f(0, 0, 100);
    return Ortho(-e * aspect, e * aspect, -e, e, 1, 300) * LookAt(eye, target, {0, 1, 0});
  }
  const float d = static_cast<float>(std::max(c.distance, 0.5));
  const float az = static_cast<float>(c.azimuth_deg * M_PI / 180);
  const float el = static_cast<float>(std::clamp(c.elevation_deg, 1.0, 89.0) * M_PI / 180);
  const Eigen::Vector3f eye =
      target +
      d * Eigen::Vector3f(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  return Perspective(kFovY, aspect, 0.05f * d, 20 * d) * LookAt(eye, target, {0, 0, 1});
}

bool ProjectToPixel(const Eigen::Matrix4f& vp, int width, int height, double x, double y, double z,
                    float& px, float& py) {
  const Eigen::Vector4f clip =
      vp * Eigen::Vector4f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), 1);
  if (clip.w() <= 0) return false;
  px = (clip.x() / clip.w() * 0.5f + 0.5f) * static_cast<float>(width);
  py = (0.5f - clip.y() / clip.w() * 0.5f) * static_cast<float>(height);
  return true;
}

core::Pose3 InBodyFrame(const core::Pose3& body, double x, double y, double z) {
  const Eigen::Vector3d p = Rotation(body) * Eigen::Vector3d(x, y, z);
  core::Pose3 out = body;
  out.x += p.x(), out.y += p.y(), out.z += p.z();
  return out;
}

double MetresPerPixel(const Camera& c, int height) {
  const double visible =
      c.orthographic ? 2 * c.half_height : 2 * c.distance * std::tan(kFovY / 2.0);
  return visible / height;
}

}  // namespace qocsim::render
