// depth_sensor: a simulated depth camera looking at the simulated world (docs/components/
// depth_sensor.md): the scene's obstacles and the arm, posed from the joint states it receives,
// ray-cast with MuJoCo in the same model the arm simulator builds.
//
// Ports:   joint_state (JointState, optional)  poses the arm; until one arrives the arm is at q0_deg
//          points      (PointCloud)            hits in the sensor frame S (z forward, x right,
//                                              y down) and the sensor pose p_B_sensor, quat_B_sensor;
//                                              one cloud per camera per scan
// Params:  urdf, scene, geometry (relative to the graph file's folder), link_radius (as the
//          arm simulator's), position, look_at, up (base frame; 3 values per camera: a rig of
//          N cameras takes 3N, `up` 3 for all or 3N), width, height, fov_deg, min_range,
//          max_range, clear_range, noise_sigma, seed, see_arm, rate_hz, q0_deg
// Activity: periodic (`rate:`, realtime graphs): one scan per step with the newest joint state,
//          stamped with the wall clock. Triggered (`trigger: [joint_state]`, lockstep graphs):
//          one scan whenever a joint state's stamp enters the next 1/rate_hz slot of simulated
//          time, stamped with that state's time and cycle, so lockstep runs repeat exactly.
//          Every cloud carries its serial number and a watermark (the earliest stamp of the
//          next cloud), from which a lockstep monitor knows when its map is complete.
// Threading: the executor's. Not real-time: a scan takes ~2 ms; it allocates only in
//          configure().
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "depth_camera.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace selfmotion::components {

namespace {

Eigen::Vector3d vec3(const std::vector<double>& v, std::size_t camera = 0) {
  return {v[3 * camera], v[3 * camera + 1], v[3 * camera + 2]};
}

// How many cameras the pose lists give, or an error naming the list that does not fit.
Status camera_count(const Parameters& p, std::size_t& n) {
  const std::size_t positions = p.get_doubles("position").size();
  const std::size_t looks = p.get_doubles("look_at").size();
  const std::size_t ups = p.get_doubles("up").size();
  if (positions == 0 || positions % 3 != 0) {
    return Status::Error("position: expected 3 values per camera, got " + std::to_string(positions));
  }
  n = positions / 3;
  if (looks != positions) {
    return Status::Error("look_at: expected " + std::to_string(positions) + " values (3 per camera, as position), got " +
                         std::to_string(looks));
  }
  if (ups != 3 && ups != positions) {
    return Status::Error("up: expected 3 values (all cameras) or " + std::to_string(positions) + ", got " +
                         std::to_string(ups));
  }
  return Status::Ok();
}

// A path parameter relative to the graph file's folder; empty stays empty.
std::string path_param(const Context& ctx, const char* name) {
  const std::string& v = ctx.params().get_string(name);
  return v.empty() ? v : ctx.resolve_path(v);
}

}  // namespace

class DepthSensor final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("depth_sensor", PluginKind::kComponent,
                           "simulated depth camera ray-casting the scene and the arm (MuJoCo)")
        .simulation()
        .input<msg::JointState>("joint_state", "arm pose; the arm is at q0_deg until one arrives", false)
        .output<msg::PointCloud>("points", "hits in the sensor frame, with the sensor pose")
        .param_string("urdf", "", {},
                      "robot description, as the arm simulator's, so the sensor sees the simulated arm (relative: "
                      "to the graph's folder); empty: the scene's robot.urdf; validate opens and parses it")
        .from_section("robot.urdf")
        .param_string("scene", "", {},
                      "scene file, docs/SCENES.md, as the arm simulator's, so the sensor sees the simulated world "
                      "(relative: to the graph's folder); empty: no obstacles; validate opens and parses it")
        .from_section("world.scene")
        .param_string("geometry", "", {},
                      "link capsules file, as the arm simulator's (relative: to the graph's folder); empty: <urdf "
                      "folder>/<robot>.geometry.yaml if it exists; 'none': never")
        .from_section("robot.geometry")
        .param_double("link_radius", 0.04, 0.001, 1.0, "m",
                      "capsule radius when there is no geometry file, as the arm simulator's")
        .param_doubles("position", std::vector<double>{1.5, 0.0, 0.0}, std::nullopt, -100, 100, "m",
                       "sensor origin, base frame; 3 values per camera (a rig of N cameras: 3N)")
        .param_doubles("look_at", std::vector<double>{0.0, 0.0, -0.4}, std::nullopt, -100, 100, "m",
                       "a point on the optical axis, base frame; 3 values per camera")
        .param_doubles("up", std::vector<double>{0.0, 0.0, 1.0}, std::nullopt, -1, 1, "",
                       "the image's up direction, base frame, as far as the optical axis allows (any, when "
                       "parallel); 3 values for every camera, or 3 per camera")
        .param_int("width", 160, 1, 4096, "image width")
        .unit("pixels")
        .param_int("height", 120, 1, 4096, "image height")
        .unit("pixels")
        .param_double("fov_deg", 60.0, 1.0, 179.0, "deg",
                      "horizontal field of view; square pixels, so the vertical one follows from the aspect ratio")
        .param_double("min_range", 0.05, 0.0, 100.0, "m", "nearer hits are dropped (after the noise)")
        .param_double("max_range", 4.0, 0.01, 100.0, "m", "farther hits are dropped (after the noise)")
        .param_double("clear_range", 0.0, 0.0, 100.0, "m",
                      "at most max_range: a ray that hits nothing within max_range goes out in the cloud's "
                      "clear_xyz as a point at this range, free up to it (0: dropped), so that what left the view "
                      "into open space is cleared from the map")
        .param_double("noise_sigma", 0.0, 0.0, 1.0, "m", "Gaussian noise on each pixel's range, along its ray")
        .param_int("seed", 1, 0, std::numeric_limits<std::int64_t>::max(),
                   "noise seed: the same seed and poses give the same clouds")
        .param_bool("see_arm", true, "false: rays pass through the arm (the obstacles alone)")
        .param_double("rate_hz", 10.0, 0.01, 1000.0, "Hz", "triggered activation: scans per second of simulated time")
        .param_doubles("q0_deg", std::vector<double>(7, 0.0), 7, -360, 360, "deg",
                       "the arm's pose before the first joint state")
        .from_section("robot.q0_deg")
        .rule(file_rules::urdf_file_rule("urdf"))
        .rule(file_rules::scene_file_rule("scene"))
        .build();
  }

  Status configure(Context& ctx) override {
    const Parameters& p = ctx.params();
    logger_ = ctx.logger();
    lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    joint_state_ = ctx.input<msg::JointState>("joint_state");
    points_ = ctx.output<msg::PointCloud>("points");
    period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / p.get_double("rate_hz")));
    const auto& q0 = p.get_doubles("q0_deg");
    for (int j = 0; j < sim::kArmJoints; ++j) q_[j] = q0[j] * M_PI / 180.0;
    try {
      const scene::Scene scene = sim::load_scene_or_empty(path_param(ctx, "scene"));
      const std::string geometry = p.get_string("geometry") == "none" ? "none" : path_param(ctx, "geometry");
      const sim::RobotDescription robot = sim::load_robot(path_param(ctx, "urdf"), scene, geometry);
      sim::ModelOptions mo;
      mo.link_radius = p.get_double("link_radius");
      mo.kinematics_only = true;  // posed and ray-cast, never stepped
      std::size_t cameras = 0;
      if (const Status s = camera_count(p, cameras); !s.ok()) return s;
      const std::shared_ptr<const sim::SimModel> model = sim::build_model(robot, scene, mo);
      for (std::size_t k = 0; k < cameras; ++k) {
        sim::CameraConfig c;
        c.position_B = vec3(p.get_doubles("position"), k);
        c.look_at_B = vec3(p.get_doubles("look_at"), k);
        c.up_B = vec3(p.get_doubles("up"), p.get_doubles("up").size() == 3 ? 0 : k);
        c.width = static_cast<int>(p.get_int("width"));
        c.height = static_cast<int>(p.get_int("height"));
        c.fov_deg = p.get_double("fov_deg");
        c.min_range = p.get_double("min_range");
        c.max_range = p.get_double("max_range");
        c.noise_sigma = p.get_double("noise_sigma");
        c.seed = static_cast<std::uint64_t>(p.get_int("seed")) + k;  // independent noise per camera
        c.see_arm = p.get_bool("see_arm");
        c.clear_range = p.get_double("clear_range");
        if (c.min_range >= c.max_range) return Status::Error("min_range: expected less than max_range");
        if (c.clear_range > c.max_range)
          return Status::Error("clear_range: expected at most max_range (" + std::to_string(c.max_range) + " m), got " +
                               std::to_string(c.clear_range));
        cameras_.push_back(std::make_unique<sim::DepthCamera>(model, c));
        logger_->info("camera {}: {} x {} at ({:.3f}, {:.3f}, {:.3f}) in scene '{}' ({} obstacles)", k, c.width,
                      c.height, c.position_B.x(), c.position_B.y(), c.position_B.z(), scene.name,
                      scene.obstacles.size());
      }
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    xyz_.assign(static_cast<std::size_t>(cameras_.front()->pixels()) * 3, 0.0f);
    if (p.get_double("clear_range") > 0.0) clear_xyz_.assign(xyz_.size(), 0.0f);
    return Status::Ok();
  }

  StepResult step(const StepInfo& info) override {
    if (info.period_ns > 0) {
      if (joint_state_->take(state_)) pose_from(state_);
      scan(info.time_ns, info.cycle, info.time_ns + info.period_ns);
      return StepResult::kOk;
    }
    joint_state_->take_each(state_, [this](const msg::JointState& s) {
      pose_from(s);
      const std::int64_t slot = s.stamp.time_ns / period_ns_;
      if (scanned_ && slot <= last_slot_) return;
      scanned_ = true;
      last_slot_ = slot;
      scan(s.stamp.time_ns, s.stamp.cycle, (slot + 1) * period_ns_);
    });
    return StepResult::kOk;
  }

  Status cleanup() override {
    logger_->info("published {} scans", points_ ? points_->sent() : 0);
    cameras_.clear();
    return Status::Ok();
  }

 private:
  // The time the scene's moving obstacles are posed at: simulated time in lockstep (the
  // stamps are the simulator's), else the time since this node's first scan.
  double world_time_s(std::int64_t stamp_ns) {
    if (!lockstep_) {
      if (!clock_started_) first_stamp_ns_ = stamp_ns;
      clock_started_ = true;
      stamp_ns -= first_stamp_ns_;
    }
    return 1e-9 * static_cast<double>(stamp_ns);
  }

  void pose_from(const msg::JointState& s) {
    for (int j = 0; j < sim::kArmJoints; ++j) q_[j] = s.q[j];
  }

  // One cloud per camera; the buffer is reused, as DDS has serialised each cloud in write().
  // Watermarks: the rig's other clouds of this scan share its stamp; after the last, the next
  // scan is stamped at `next_ns` at the earliest. Fusion passes them on, and a lockstep monitor
  // knows from them when its map holds every scan up to a time (docs/PERCEPTION.md, "Lockstep").
  void scan(std::int64_t time_ns, std::uint64_t cycle, std::int64_t next_ns) {
    for (std::size_t k = 0; k < cameras_.size(); ++k) {
      const int hits = cameras_[k]->render(q_, xyz_.data(), world_time_s(time_ns),
                                           clear_xyz_.empty() ? nullptr : clear_xyz_.data());
      msg::PointCloud cloud{};
      cloud.stamp.time_ns = time_ns;
      cloud.stamp.cycle = cycle;
      cloud.serial = serial_++;
      cloud.watermark_ns = k + 1 == cameras_.size() ? next_ns : time_ns;
      const auto& camera = cameras_[k];
      const Eigen::Isometry3d& X = camera->X_BS();
      const Eigen::Quaterniond quat(X.linear());
      for (int i = 0; i < 3; ++i) cloud.p_B_sensor[i] = X.translation()[i];
      cloud.quat_B_sensor[0] = quat.w();
      cloud.quat_B_sensor[1] = quat.x();
      cloud.quat_B_sensor[2] = quat.y();
      cloud.quat_B_sensor[3] = quat.z();
      cloud.xyz._buffer = xyz_.data();
      cloud.xyz._maximum = static_cast<std::uint32_t>(xyz_.size());
      cloud.xyz._length = static_cast<std::uint32_t>(3 * hits);
      cloud.xyz._release = false;  // the buffer is ours, DDS only reads it
      cloud.clear_xyz._buffer = clear_xyz_.data();
      cloud.clear_xyz._maximum = static_cast<std::uint32_t>(clear_xyz_.size());
      cloud.clear_xyz._length = static_cast<std::uint32_t>(3 * cameras_[k]->clears());
      cloud.clear_xyz._release = false;
      points_->write(cloud);
    }
  }

  std::shared_ptr<spdlog::logger> logger_;
  InputPort<msg::JointState>* joint_state_ = nullptr;
  OutputPort<msg::PointCloud>* points_ = nullptr;
  std::vector<std::unique_ptr<sim::DepthCamera>> cameras_;
  std::vector<float> xyz_, clear_xyz_;
  msg::JointState state_{};
  Eigen::Matrix<double, sim::kArmJoints, 1> q_ = Eigen::Matrix<double, sim::kArmJoints, 1>::Zero();
  std::int64_t period_ns_ = 100'000'000;
  bool scanned_ = false;
  std::int64_t last_slot_ = 0;
  std::uint64_t serial_ = 0;
  bool lockstep_ = false, clock_started_ = false;
  std::int64_t first_stamp_ns_ = 0;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::DepthSensor);
