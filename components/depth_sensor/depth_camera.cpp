#include "depth_camera.hpp"

#include <algorithm>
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
  focal_px_ = 0.5 * config.width / std::tan(0.5 * config.fov_deg * M_PI / 180.0);
  rays_S_.resize(static_cast<std::size_t>(pixels()));
  rays_W_.resize(static_cast<std::size_t>(pixels()));
  ranges_.resize(static_cast<std::size_t>(pixels()));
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

void DepthCamera::pose(const Eigen::Matrix<double, kArmJoints, 1>& q, double t) noexcept {
  for (int j = 0; j < kArmJoints; ++j) data_->qpos[sim_->qpos_address()[j]] = q[j];
  pose_obstacles(*sim_, data_, t);
  mj_kinematics(sim_->model(), data_);
}

namespace {

// The tangents of the angles, from the optical axis within one image axis, of the rays that can
// meet a disk (the sphere seen along the other image axis): centre (c, z) in that plane,
// radius r. False when none of the image's rays (z > 0) can; lo/hi infinite where unbounded.
bool tangent_range(double c, double z, double r, double& lo, double& hi) {
  const double rho = std::hypot(c, z);
  if (rho <= r) {  // the sensor inside the disk: every direction
    lo = -INFINITY;
    hi = INFINITY;
    return true;
  }
  const double centre = std::atan2(c, z);
  const double half = std::asin(r / rho);
  const double a = centre - half, b = centre + half;
  if (b <= -M_PI_2 || a >= M_PI_2) return false;  // behind the sensor
  lo = a <= -M_PI_2 ? -INFINITY : std::tan(a);
  hi = b >= M_PI_2 ? INFINITY : std::tan(b);
  return true;
}

// Pixels p (0..n-1) whose ray tangent (p + 0.5 - n/2) / f lies in [lo, hi], widened by one.
bool pixel_range(double lo, double hi, double f, int n, int& p0, int& p1) {
  const double a = std::isinf(lo) ? -1.0 : std::floor(f * lo + 0.5 * n - 0.5) - 1.0;
  const double b = std::isinf(hi) ? n : std::ceil(f * hi + 0.5 * n - 0.5) + 1.0;
  p0 = static_cast<int>(std::max(0.0, a));
  p1 = static_cast<int>(std::min(static_cast<double>(n - 1), b));
  return p0 <= p1;
}

// The half extents of a box around a geom of this type in its own frame (size as MuJoCo's
// geom_size); false for the types without one used here (sphere: its sphere is tight; plane,
// mesh, height field).
bool box_half_extents(int type, const double* size, Eigen::Vector3d& half) {
  switch (type) {
    case mjGEOM_BOX:
    case mjGEOM_ELLIPSOID: half = Eigen::Vector3d(size[0], size[1], size[2]); return true;
    case mjGEOM_CAPSULE: half = Eigen::Vector3d(size[0], size[0], size[1] + size[0]); return true;
    case mjGEOM_CYLINDER: half = Eigen::Vector3d(size[0], size[0], size[1]); return true;
    default: return false;
  }
}

}  // namespace

bool DepthCamera::covered_pixels(const Eigen::Vector3d& c_S, double r, int& u0, int& u1, int& v0,
                                 int& v1) const noexcept {
  double xlo, xhi, ylo, yhi;
  if (!tangent_range(c_S.x(), c_S.z(), r, xlo, xhi) || !tangent_range(c_S.y(), c_S.z(), r, ylo, yhi)) return false;
  return pixel_range(xlo, xhi, focal_px_, config_.width, u0, u1) &&
         pixel_range(ylo, yhi, focal_px_, config_.height, v0, v1);
}

int DepthCamera::box_covered_pixels(const Eigen::Vector3d& c_S, const Eigen::Matrix3d& R_SG, const Eigen::Vector3d& half,
                                    int& u0, int& u1, int& v0, int& v1) const noexcept {
  // Over a box wholly in front of the sensor, x/z and y/z are least and greatest at corners.
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(), k & 4 ? half.z() : -half.z());
    const Eigen::Vector3d p = c_S + R_SG * corner;
    if (!(p.z() > 1e-9)) return -1;  // a corner beside or behind the sensor: no bound from the box
    xlo = std::min(xlo, p.x() / p.z()), xhi = std::max(xhi, p.x() / p.z());
    ylo = std::min(ylo, p.y() / p.z()), yhi = std::max(yhi, p.y() / p.z());
  }
  return pixel_range(xlo, xhi, focal_px_, config_.width, u0, u1) && pixel_range(ylo, yhi, focal_px_, config_.height, v0, v1)
             ? 1
             : 0;
}

void DepthCamera::cast_culled() noexcept {
  const mjModel* m = sim_->model();
  const Eigen::Vector3d origin = X_WS_.translation();
  const Eigen::Matrix3d R_SW = X_WS_.linear().transpose();
  std::fill(ranges_.begin(), ranges_.end(), -1.0);
  const int w = config_.width;
  for (int g = 0; g < m->ngeom; ++g) {
    // The geoms mj_ray tests (groups_ as its geomgroup, static geoms included, none excluded):
    // visible ones (rgba or material alpha above zero) of an enabled group.
    const int mat = m->geom_matid[g];
    if ((mat < 0 ? m->geom_rgba[4 * g + 3] : m->mat_rgba[4 * mat + 3]) == 0) continue;
    if (!groups_[std::clamp(m->geom_group[g], 0, mjNGROUP - 1)]) continue;
    int u0 = 0, u1 = w - 1, v0 = 0, v1 = config_.height - 1;
    const double rbound = m->geom_rbound[g];
    const Eigen::Map<const Eigen::Vector3d> centre(data_->geom_xpos + 3 * g);
    // A plane (rbound 0) may cover any pixel; any other geom only those of its bounding sphere,
    // and of its bounding box where it has one.
    if (rbound > 0 && !covered_pixels(R_SW * (centre - origin), rbound, u0, u1, v0, v1)) continue;
    const int type = m->geom_type[g];
    if (Eigen::Vector3d half; box_half_extents(type, m->geom_size + 3 * g, half)) {
      int bu0, bu1, bv0, bv1;
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WG(data_->geom_xmat + 9 * g);
      const int covered = box_covered_pixels(R_SW * (centre - origin), R_SW * R_WG, half, bu0, bu1, bv0, bv1);
      if (covered == 0) continue;
      if (covered > 0) {
        u0 = std::max(u0, bu0), u1 = std::min(u1, bu1), v0 = std::max(v0, bv0), v1 = std::min(v1, bv1);
        if (u0 > u1 || v0 > v1) continue;
      }
    }
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const int pixel = v * w + u;
        const double* ray = rays_W_[pixel].data();
        double range;
        if (type == mjGEOM_MESH) {
          range = mj_rayMesh(m, data_, g, origin.data(), ray);
        } else if (type == mjGEOM_HFIELD) {
          range = mj_rayHfield(m, data_, g, origin.data(), ray);
        } else {
          range = mju_rayGeom(data_->geom_xpos + 3 * g, data_->geom_xmat + 9 * g, m->geom_size + 3 * g, origin.data(),
                              ray, type);
        }
        double& best = ranges_[pixel];
        if (range >= 0 && (best < 0 || range < best)) best = range;
      }
    }
  }
}

int DepthCamera::emit(float* xyz, float* clear_xyz) noexcept {
  int hits = 0;
  clears_ = 0;
  const bool clear = clear_xyz && config_.clear_range > 0.0;
  for (int pixel = 0; pixel < pixels(); ++pixel) {
    const double range = ranges_[pixel];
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
  return hits;
}

int DepthCamera::render(const Eigen::Matrix<double, kArmJoints, 1>& q, float* xyz, double t, float* clear_xyz) noexcept {
  pose(q, t);
  cast_culled();
  return emit(xyz, clear_xyz);
}

int DepthCamera::render_mj_ray(const Eigen::Matrix<double, kArmJoints, 1>& q, float* xyz, double t,
                               float* clear_xyz) noexcept {
  pose(q, t);
  const Eigen::Vector3d origin = X_WS_.translation();
  for (int pixel = 0; pixel < pixels(); ++pixel) {
    int geom = -1;
    ranges_[pixel] = mj_ray(sim_->model(), data_, origin.data(), rays_W_[pixel].data(), groups_, 1, -1, &geom);
  }
  return emit(xyz, clear_xyz);
}

}  // namespace selfmotion::sim
