// DepthCamera: a pinhole depth camera ray-casting the simulated world (sim::SimModel: the robot's
// link capsules and the scene's obstacles) with MuJoCo's ray-geom tests, the arm posed at the
// joint state it is given (mj_kinematics on its own mjData).
//
// Sensor frame S (optical convention): z along the viewing direction, x to the right of the
// image, y down it. Pixel (u, v), u = 0..width-1 left to right, v = 0..height-1 top to bottom,
// looks along ((u + 0.5 - width/2) / f, (v + 0.5 - height/2) / f, 1) with the focal length
// f = (width/2) / tan(fov/2) in pixels (square pixels; fov is horizontal). A pixel's range is
// the distance along its ray to the first surface, plus Gaussian noise; pixels without a
// surface within [min_range, max_range] give no point.
//
// render() allocates nothing (the output buffer is the caller's); not thread-safe. It gives the
// picture mj_ray would give pixel by pixel (the same geoms, the same ray-geom function, the
// nearest hit), but tests a geom only on the pixels its bounding sphere and box cover: the cost goes
// with the geoms' area in the image, not with width x height x geoms (bench_sim times both).
// render_mj_ray() is that pixel-by-pixel reference.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "selfmotion/sim/sim_model.hpp"

namespace selfmotion::sim {

struct CameraConfig {
  Eigen::Vector3d position_B = Eigen::Vector3d(1.5, 0.0, 0.0);  // [m] sensor origin, base frame
  Eigen::Vector3d look_at_B = Eigen::Vector3d(0.0, 0.0, -0.4);   // [m] a point on the optical axis
  Eigen::Vector3d up_B = Eigen::Vector3d::UnitZ();                // image up, as far as the axis allows
  int width = 160;
  int height = 120;
  double fov_deg = 60.0;     // horizontal field of view
  double min_range = 0.05;   // [m]
  double max_range = 4.0;    // [m]
  double noise_sigma = 0.0;  // [m] Gaussian range noise
  std::uint64_t seed = 1;
  bool see_arm = true;       // the arm's capsules block rays
  // [m] > 0: a ray that hits nothing within max_range is reported free up to this range
  // (render's clear output), so that what has left the view is cleared from the map.
  double clear_range = 0.0;
};

class DepthCamera {
 public:
  // Throws std::invalid_argument for a degenerate pose (look_at at the position) or sizes.
  DepthCamera(std::shared_ptr<const SimModel> model, const CameraConfig& config);
  ~DepthCamera();
  DepthCamera(const DepthCamera&) = delete;
  DepthCamera& operator=(const DepthCamera&) = delete;

  // Poses the arm at q (rad, chain order) and the scene's moving obstacles at time t [s]
  // (scene::pose_at), and casts every ray. Writes x, y, z of each hit in the sensor frame to
  // xyz (which needs width x height x 3 floats) and returns the hit count.
  // With clear_range > 0 and `clear_xyz` given (width x height x 3 floats), the rays that hit
  // nothing go there as points at clear_range; clears() says how many.
  int render(const Eigen::Matrix<double, kArmJoints, 1>& q, float* xyz, double t = 0.0,
             float* clear_xyz = nullptr) noexcept;
  // The same picture by one mj_ray per pixel over every geom: the reference render() is checked
  // and timed against (tests, bench_sim).
  int render_mj_ray(const Eigen::Matrix<double, kArmJoints, 1>& q, float* xyz, double t = 0.0,
                    float* clear_xyz = nullptr) noexcept;
  int clears() const { return clears_; }

  const Eigen::Isometry3d& X_BS() const { return X_BS_; }
  int pixels() const { return config_.width * config_.height; }
  const CameraConfig& config() const { return config_; }
  // Unit ray direction of pixel (u, v) in the sensor frame.
  Eigen::Vector3d ray_S(int u, int v) const;

 private:
  void pose(const Eigen::Matrix<double, kArmJoints, 1>& q, double t) noexcept;
  // Each pixel's range to its nearest surface (-1: none) by the bounding-sphere culled cast.
  void cast_culled() noexcept;
  // The points and clears from ranges_ (noise drawn pixel by pixel, in pixel order).
  int emit(float* xyz, float* clear_xyz) noexcept;
  // The pixel rectangle [u0, u1] x [v0, v1] that a sphere (centre c_S in the sensor frame,
  // radius r) covers, widened by a pixel; false when it covers none.
  bool covered_pixels(const Eigen::Vector3d& c_S, double r, int& u0, int& u1, int& v0, int& v1) const noexcept;
  // The same for a box (centre c_S, orientation R_SG, half extents): 1 with the rectangle, 0
  // when it covers no pixel, -1 when a corner is not in front of the sensor (no bound).
  int box_covered_pixels(const Eigen::Vector3d& c_S, const Eigen::Matrix3d& R_SG, const Eigen::Vector3d& half, int& u0,
                         int& u1, int& v0, int& v1) const noexcept;

  int clears_ = 0;
  double focal_px_ = 1.0;
  std::vector<double> ranges_;  // per pixel, the last cast
  std::shared_ptr<const SimModel> sim_;
  mjData* data_ = nullptr;
  CameraConfig config_;
  Eigen::Isometry3d X_BS_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WS_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> rays_S_;  // per pixel, precomputed
  std::vector<Eigen::Vector3d> rays_W_;
  mjtByte groups_[mjNGROUP] = {};
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

// The sensor pose in the base frame for a look-at description (see DepthCamera).
Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

}  // namespace selfmotion::sim
