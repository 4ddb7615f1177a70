// Synthetic depth clouds for the perception tests: a scene of capsules, spheres and boxes given
// by exact signed distance functions, rendered by sphere tracing from a pinhole camera. The
// camera frame S has z forward, x right, y down (as components/depth_sensor); rays that hit
// nothing within max_range give no point.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

#include "selfmotion/runtime/messages.hpp"

namespace perception_test {

struct SdfShape {
  enum Kind { kCapsule, kSphere, kBox } kind = kSphere;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // capsule ends / centre
  double radius = 0.0;
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();  // box pose
  Eigen::Vector3d half = Eigen::Vector3d::Zero();           // box half size

  double distance(const Eigen::Vector3d& p) const {
    switch (kind) {
      case kCapsule: {
        const Eigen::Vector3d d = b - a;
        const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        return (a + t * d - p).norm() - radius;
      }
      case kSphere: return (p - a).norm() - radius;
      case kBox: {
        const Eigen::Vector3d q = (X_BO.inverse() * p).cwiseAbs() - half;
        return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
      }
    }
    return 1e9;
  }
};

struct SdfScene {
  std::vector<SdfShape> shapes;
  double distance(const Eigen::Vector3d& p) const {
    double d = 1e9;
    for (const SdfShape& s : shapes) d = std::min(d, s.distance(p));
    return d;
  }
};

struct Camera {
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_BS = Eigen::Matrix3d::Identity();
  int width = 200, height = 150;
  double fov_deg = 60.0;

  static Camera looking(const Eigen::Vector3d& from, const Eigen::Vector3d& at, const Eigen::Vector3d& up) {
    Camera c;
    c.p_B = from;
    const Eigen::Vector3d z = (at - from).normalized();
    const Eigen::Vector3d x = z.cross(up).normalized();  // right
    const Eigen::Vector3d y = z.cross(x);                // down
    c.R_BS.col(0) = x;
    c.R_BS.col(1) = y;
    c.R_BS.col(2) = z;
    return c;
  }
};

// Points in the camera frame, x0 y0 z0 x1 ... With `clear`, a ray without a return within
// max_range adds its point at clear_range there (depth_sensor's clear_xyz).
inline std::vector<float> render(const SdfScene& scene, const Camera& cam, double max_range = 4.0,
                                 std::vector<float>* clear = nullptr, double clear_range = 1.5) {
  std::vector<float> xyz;
  const double f = 0.5 * cam.width / std::tan(0.5 * cam.fov_deg * M_PI / 180.0);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d dir_S = Eigen::Vector3d(u + 0.5 - 0.5 * cam.width, v + 0.5 - 0.5 * cam.height, f).normalized();
      const Eigen::Vector3d dir_B = cam.R_BS * dir_S;
      double t = 0.01;
      bool hit = false;
      for (int i = 0; i < 2000 && t < max_range; ++i) {
        const double d = scene.distance(cam.p_B + t * dir_B);
        if (d < 1e-6) {
          const Eigen::Vector3d p_S = t * dir_S;
          xyz.insert(xyz.end(), {float(p_S.x()), float(p_S.y()), float(p_S.z())});
          hit = true;
          break;
        }
        t += d;
      }
      if (!hit && clear) {
        const Eigen::Vector3d p_S = clear_range * dir_S;
        clear->insert(clear->end(), {float(p_S.x()), float(p_S.y()), float(p_S.z())});
      }
    }
  return xyz;
}

// A PointCloud over `xyz` (not copied: keep it alive while the sample is used).
inline selfmotion::msg::PointCloud cloud_message(std::vector<float>& xyz, const Camera& cam, std::uint64_t cycle,
                                                 std::int64_t time_ns) {
  selfmotion::msg::PointCloud c{};
  c.stamp.cycle = cycle;
  c.stamp.time_ns = time_ns;
  for (int i = 0; i < 3; ++i) c.p_B_sensor[i] = cam.p_B[i];
  const Eigen::Quaterniond q(cam.R_BS);
  c.quat_B_sensor[0] = q.w();
  c.quat_B_sensor[1] = q.x();
  c.quat_B_sensor[2] = q.y();
  c.quat_B_sensor[3] = q.z();
  c.xyz._buffer = xyz.data();
  c.xyz._length = static_cast<std::uint32_t>(xyz.size());
  c.xyz._maximum = c.xyz._length;
  c.xyz._release = false;
  return c;
}

}  // namespace perception_test
