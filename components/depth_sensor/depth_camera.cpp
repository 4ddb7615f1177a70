#include "depth_camera.hpp"

#include <cmath>
#include <stdexcept>

namespace selfmotion::sim {

Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d axis = target - position;
  if (axis.norm() < 1e-9) throw std::invalid_argument("look_at: expected a target away from the sensor position");
  const Eigen::Vector3d z = axis.normalized();
  Eigen::Vector3d u = up.normalized();
  if ((u - u.dot(z) * z).norm() < 1e-6) {  // looking along `up`: any image orientation will do
    u = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  }
  const Eigen::Vector3d y = -(u - u.dot(z) * z).normalized();  // image y points down
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = y.cross(z);
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = position;
  return X;
}

DepthCamera::DepthCamera(std::shared_ptr<const SimModel> model, const CameraConfig& config)
    : sim_(std::move(model)), config_(config), rng_(config.seed) {
  if (config.width < 1 || config.height < 1) throw std::invalid_argument("depth camera: expected at least 1 x 1 pixels");
  if (!(config.fov_deg > 0 && config.fov_deg < 180)) {
    throw std::invalid_argument("depth camera: expected a field of view in (0, 180) deg");
  }
  X_BS_ = look_at(config.position_B, config.look_at_B, config.up_B);
  X_WS_ = sim_->scene().robot.X_WB * X_BS_;
  data_ = mj_makeData(sim_->model());
  if (!data_) throw std::runtime_error("MuJoCo could not allocate the depth camera's data");
  rays_S_.resize(static_cast<std::size_t>(pixels()));
  rays_W_.resize(static_cast<std::size_t>(pixels()));
  for (int v = 0; v < config.height; ++v) {
    for (int u = 0; u < config.width; ++u) {
      rays_S_[v * config.width + u] = ray_S(u, v);
      rays_W_[v * config.width + u] = X_WS_.linear() * ray_S(u, v);
    }
  }
  for (int g = 0; g < mjNGROUP; ++g) groups_[g] = 1;
  groups_[1] = config.see_arm ? 1 : 0;  // group 1: the arm's capsules (framework/sim/sim_model.cpp)
}

DepthCamera::~DepthCamera() {
  if (data_) mj_deleteData(data_);
}

Eigen::Vector3d DepthCamera::ray_S(int u, int v) const {
  const double f = 0.5 * config_.width / std::tan(0.5 * config_.fov_deg * M_PI / 180.0);
  return Eigen::Vector3d((u + 0.5 - 0.5 * config_.width) / f, (v + 0.5 - 0.5 * config_.height) / f, 1.0).normalized();
}

int DepthCamera::render(const Eigen::Matrix<double, kArmJoints, 1>& q, float* xyz, double t, float* clear_xyz) noexcept {
  const mjModel* m = sim_->model();
  for (int j = 0; j < kArmJoints; ++j) data_->qpos[sim_->qpos_address()[j]] = q[j];
  pose_obstacles(*sim_, data_, t);
  mj_kinematics(m, data_);
  const Eigen::Vector3d origin = X_WS_.translation();
  int hits = 0;
  clears_ = 0;
  const bool clear = clear_xyz && config_.clear_range > 0.0;
  for (int v = 0; v < config_.height; ++v) {
    for (int u = 0; u < config_.width; ++u) {
      const int pixel = v * config_.width + u;
      const Eigen::Vector3d& ray = rays_W_[pixel];
      int geom = -1;
      const double range = mj_ray(m, data_, origin.data(), ray.data(), groups_, 1, -1, &geom);
      if (range < 0 || range > config_.max_range) {
        if (clear) {
          const Eigen::Vector3d p = rays_S_[pixel] * config_.clear_range;
          for (int i = 0; i < 3; ++i) clear_xyz[3 * clears_ + i] = static_cast<float>(p[i]);
          ++clears_;
        }
        continue;
      }
      const double measured = range + (config_.noise_sigma > 0 ? config_.noise_sigma * noise_(rng_) : 0.0);
      if (measured < config_.min_range || measured > config_.max_range) continue;
      const Eigen::Vector3d p = rays_S_[pixel] * measured;
      xyz[3 * hits] = static_cast<float>(p.x());
      xyz[3 * hits + 1] = static_cast<float>(p.y());
      xyz[3 * hits + 2] = static_cast<float>(p.z());
      ++hits;
    }
  }
  return hits;
}

}  // namespace selfmotion::sim
