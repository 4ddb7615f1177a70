// octomap_fusion: fuses depth-sensor point clouds into an OctoMap occupancy map and publishes it.
//
// Ports:   cloud       (PointCloud)  in, required: points in the sensor frame and the sensor pose
//                                    in base frame B; every waiting cloud is fused, oldest first
//          joint_state (JointState)  in, optional: the arm's poses for the self-filter; give the
//                                    connection a deep queue (qos depth >= joint rate / cloud rate)
//          map         (MapUpdate)   out: OcTree::writeBinaryConst bytes, full or incremental
// Params:  resolution, max_range, prob_hit, prob_miss, clamping_min, clamping_max,
//          occupancy_threshold: the OcTree's sensor model;
//          publish_rate (0: after every fused cloud; realtime: after every scan of a rig, its
//          clouds sharing a stamp),
//          incremental, full_every; cast_rays (false: seen-through clearing only);
//          prior_map (.bt or .ot loaded at configure), save_path (.bt written on the request
//          "save [PATH]" and at cleanup);
//          urdf, geometry, self_filter_padding, self_filter_wait_ms, self_filter_max_offset_ms:
//          the self-filter (off when geometry is empty).
// Trigger: `trigger: [cloud]` (or a rate; each step fuses whatever clouds wait).
// Threading: the step and on_request("save") share the tree under a mutex. Not real-time: OctoMap
//          allocates, and one cloud costs milliseconds.
// Lockstep: every map carries the watermark of the newest cloud in it (every cloud stamped
//          before it is in the map), so a lockstep distance monitor can wait for the map of a
//          simulated time (docs/PERCEPTION.md, "Lockstep"); every cloud is published
//          (publish_rate must be 0), and a cloud waits for its joint state as long as the loop does.
//          Clouds missing from the serial numbers (a queue too shallow) are counted: <node>.clouds_lost.
//
// Seen-through clearing (seen_through_bin_mrad > 0): every occupied voxel that a scan saw through
// (its direction's nearest range farther than the voxel) is missed once; the rays without a
// return are then not cast (scan_inserter.hpp).
// Self-filter: a point within self_filter_padding of an arm capsule, posed at the joint state
// whose stamp is nearest the cloud's (the camera saw the arm there, not where it is now), is no
// hit; its ray still clears the space up to it. A cloud newer than every joint state waits up to
// self_filter_wait_ms for its own. A cloud with no joint state within self_filter_max_offset_ms
// of its stamp (the states around it were lost, or never came) is dropped, not fused: filtered at
// a wrong pose, the arm would enter the map as an obstacle. Insertion: ScanInserter (OctoMap's
// discretised insertPointCloud semantics, batched).
#include <octomap/OcTree.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <filesystem>
#include <thread>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "map_codec.hpp"
#include "scan_inserter.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/component.hpp"

namespace selfmotion::components {

class OctomapFusion final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("octomap_fusion", PluginKind::kComponent,
                           "fuses point clouds into an OctoMap with ray casting and a self-filter")
        .input<msg::PointCloud>("cloud", "points in the sensor frame, with the sensor pose")
        .input<msg::JointState>("joint_state", "arm pose for the self-filter", false)
        .output<msg::MapUpdate>("map", "the octree, full or the changed leaves")
        .param_double("resolution", 0.01, 1e-3, 1.0, "m", "voxel edge")
        .param_double("max_range", 3.0, 0.0, 100.0, "m",
                      "a point farther away clears its ray up to here and hits nothing (0: no limit)")
        .param_double("prob_hit", 0.7, 0.5, 1.0, "", "occupancy probability of a hit")
        .param_double("prob_miss", 0.35, 0.0, 0.5, "", "occupancy probability of a miss")
        .param_double("clamping_min", 0.12, 0.0, 0.5, "", "lower probability clamp")
        .param_double("clamping_max", 0.8, 0.5, 1.0, "",
                      "upper probability clamp; with prob_miss 0.35 a voxel seen free in 3 frames is free again")
        .param_double("occupancy_threshold", 0.5, 0.0, 1.0, "", "occupied above this probability")
        .param_double("publish_rate", 0.0, 0.0, 1000.0, "Hz",
                      "map publications per second of the clouds' time stamps (0: after every cloud; realtime: "
                      "after every scan of a camera rig, the clouds that share a stamp and wait together)")
        .param_bool("incremental", false, "publish only the changed leaves between full maps")
        .param_int("full_every", 10, 1, 1000000,
                   "with incremental: every Nth publication is a full map (the first is)")
        .param_string("prior_map", std::string(), {},
                      ".bt or .ot file to start from, relative to the graph file; its resolution must be resolution "
                      "(empty: none)")
        .param_string("save_path", std::string(), {},
                      ".bt written at cleanup (and by 'save' without an argument; empty: none)")
        .param_string("urdf", std::string(), {},
                      "robot description (empty: the geometry file's urdf:); validate opens and parses it")
        .from_section("robot.urdf")
        .param_string("geometry", std::string(), {},
                      "the arm's capsules for the self-filter (configs/robots/NAME.geometry.yaml); empty: no "
                      "self-filter; validate opens and parses it")
        .from_section("robot.geometry")
        .param_double("seen_through_bin_mrad", 0.0, 0.0, 100.0, "mrad",
                      "clear the occupied voxels a scan saw through, its rays binned by direction this finely "
                      "(about 1.5 pixels; 0: off); the rays without a return are then not cast")
        .param_bool("cast_rays", true,
                    "clear the space every ray crosses; false: only the occupied voxels a scan saw through (needs "
                    "seen_through_bin_mrad > 0, else configure fails); the map then holds occupied space, not free "
                    "space")
        .param_double("self_filter_padding", 0.015, 0.0, 1.0, "m",
                      "points closer than this to a capsule's surface are the arm")
        .param_double("self_filter_wait_ms", 200.0, 0.0, 10000.0, "ms",
                      "how long a cloud newer than every joint state waits for the joint state of its stamp")
        .param_double("self_filter_max_offset_ms", 5.0, 0.0, 10000.0, "ms",
                      "a cloud with no joint state this close to its stamp is dropped (its arm pose is unknown)")
        .rule(file_rules::urdf_file_rule("urdf"))
        .rule(file_rules::geometry_file_rule("geometry", "urdf"))
        .build();
  }

  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    log_ = ctx.logger();
    lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    cloud_in_ = ctx.input<msg::PointCloud>("cloud");
    joint_in_ = ctx.input<msg::JointState>("joint_state");
    map_out_ = ctx.output<msg::MapUpdate>("map");
    const Parameters& p = ctx.params();
    if (p.get_double("clamping_min") >= p.get_double("clamping_max"))
      return Status::Error("parameters clamping_min, clamping_max: expected min < max, got " +
                           std::to_string(p.get_double("clamping_min")) + " >= " +
                           std::to_string(p.get_double("clamping_max")));
    tree_ = std::make_unique<octomap::OcTree>(p.get_double("resolution"));
    if (Status s = load_prior(ctx.resolve_path(p.get_string("prior_map")), p.get_double("resolution")); !s) return s;
    tree_->setProbHit(p.get_double("prob_hit"));
    tree_->setProbMiss(p.get_double("prob_miss"));
    tree_->setClampingThresMin(p.get_double("clamping_min"));
    tree_->setClampingThresMax(p.get_double("clamping_max"));
    tree_->setOccupancyThres(p.get_double("occupancy_threshold"));
    max_range_ = p.get_double("max_range");
    seen_through_rad_ = p.get_double("seen_through_bin_mrad") * 1e-3;
    // The direction bins number at most 2^16 a side (perception::DirectionBins): 0.05 mrad.
    if (seen_through_rad_ > 0.0 && seen_through_rad_ < 1e-4)
      return Status::Error("parameter 'seen_through_bin_mrad': expected 0 (off) or at least 0.1 mrad (a camera's pixel "
                           "is some 6 mrad), got " + std::to_string(seen_through_rad_ * 1e3));
    cast_rays_ = p.get_bool("cast_rays");
    if (!cast_rays_ && seen_through_rad_ <= 0.0)
      return Status::Error("parameter 'cast_rays': false clears only what a scan saw through, so it needs "
                           "seen_through_bin_mrad > 0 (got 0: nothing would ever be cleared)");
    const double rate = p.get_double("publish_rate");
    publish_period_ns_ = rate > 0.0 ? static_cast<std::int64_t>(1e9 / rate) : 0;
    if (lockstep_ && rate > 0.0)
      return Status::Error("parameter 'publish_rate': clock lockstep: expected 0 (a map after every cloud, so the monitor "
                           "knows when its map is complete), got " + std::to_string(rate));
    incremental_ = p.get_bool("incremental");
    full_every_ = p.get_int("full_every");
    inserter_.track_changes(incremental_);
    const std::string save = p.get_string("save_path");
    save_path_ = save.empty() ? std::string() : ctx.resolve_path(save);
    padding_ = p.get_double("self_filter_padding");
    joint_wait_ = std::chrono::milliseconds(static_cast<std::int64_t>(p.get_double("self_filter_wait_ms")));
    // Lockstep: the joint state of a cloud's stamp was published before the cloud was taken; it
    // is late only on a stalled machine, and dropping the cloud then would change the run.
    if (lockstep_) joint_wait_ = std::max(joint_wait_, std::chrono::milliseconds(10000));
    max_pose_offset_ns_ = static_cast<std::int64_t>(p.get_double("self_filter_max_offset_ms") * 1e6);
    return configure_self_filter(ctx, p);
  }

  Status activate() override {
    last_publish_ns_.reset();
    publications_ = 0;
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    take_joint_states();
    std::lock_guard<std::mutex> lock(tree_mutex_);
    cloud_in_->take_each(cloud_, [this](const msg::PointCloud& c) { fuse(c); });
    publish_unpublished();
    return StepResult::kOk;
  }

  Status deactivate() override {
    ctx_->report(ctx_->node_name() + ".clouds_fused", static_cast<std::int64_t>(fused_));
    ctx_->report(ctx_->node_name() + ".clouds_dropped_no_pose", static_cast<std::int64_t>(dropped_no_pose_));
    ctx_->report(ctx_->node_name() + ".clouds_lost", static_cast<std::int64_t>(lost_));
    if (lost_ > 0) log_->warn("{} clouds lost before fusion (gaps in their serial numbers): deepen the cloud connection's queue", lost_);
    if (dropped_no_pose_ > 0) log_->warn("{} of {} clouds dropped: no joint state near their stamp", dropped_no_pose_, fused_ + dropped_no_pose_);
    return Status::Ok();
  }

  Status cleanup() override {
    Status s = Status::Ok();
    if (!save_path_.empty()) s = save(save_path_);
    dds_sample_free(&cloud_, &selfmotion_msgs_PointCloud_desc, DDS_FREE_CONTENTS);
    cloud_ = {};
    return s;
  }

  ~OctomapFusion() override { dds_sample_free(&cloud_, &selfmotion_msgs_PointCloud_desc, DDS_FREE_CONTENTS); }

  Status on_request(const std::string& verb, const std::string& argument) override {
    if (verb != "save") return Status::Error("octomap_fusion takes 'save [PATH]', not '" + verb + "'");
    const std::string path = argument.empty() ? save_path_ : argument;
    if (path.empty()) return Status::Error("save: expected a path (argument or parameter save_path), got none");
    return save(path);
  }

 private:
  Status load_prior(const std::string& path, double resolution) {
    if (path.empty()) return Status::Ok();
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".bt") {
      if (!tree_->readBinary(path)) return Status::Error("parameter 'prior_map' (" + path + "): expected a readable .bt file");
    } else if (ext == ".ot") {
      std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(path));
      auto* ot = dynamic_cast<octomap::OcTree*>(any.get());
      if (!ot) return Status::Error("parameter 'prior_map' (" + path + "): expected an OcTree .ot file");
      any.release();
      tree_.reset(ot);
    } else {
      return Status::Error("parameter 'prior_map': expected a .bt or .ot file, got '" + path + "'");
    }
    if (std::abs(tree_->getResolution() - resolution) > 1e-9)
      return Status::Error("parameter 'prior_map' (" + path + "): expected resolution " + std::to_string(resolution) +
                           ", got " + std::to_string(tree_->getResolution()));
    log_->info("prior map {}: {} leaves", path, tree_->getNumLeafNodes());
    return Status::Ok();
  }

  Status configure_self_filter(Context& ctx, const Parameters& p) {
    const std::string geometry = p.get_string("geometry");
    if (geometry.empty()) return Status::Ok();
    const std::string geometry_path = ctx.resolve_path(geometry);
    std::string urdf = p.get_string("urdf").empty() ? std::string() : ctx.resolve_path(p.get_string("urdf"));
    try {
      if (urdf.empty()) urdf = geometry::geometry_urdf_path(geometry_path);
      if (urdf.empty()) return Status::Error("parameter 'urdf': expected a path (the geometry file names none), got none");
      model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(urdf));
      geometry_ = geometry::load_arm_geometry(geometry_path, *model_);
    } catch (const std::exception& e) {
      return Status::Error(std::string("self-filter: ") + e.what());
    }
    data_ = std::make_unique<arm::ArmData>(*model_);
    have_model_ = true;
    return Status::Ok();
  }

  // Realtime: the map of a rig's scan goes out before the first cloud of the next scan is fused,
  // or when no cloud waits.
  void publish_unpublished() {
    if (unpublished_) publish(*unpublished_);
    unpublished_.reset();
  }

  void fuse(const msg::PointCloud& c) {
    if (unpublished_ && unpublished_->time_ns != c.stamp.time_ns) publish_unpublished();
    if (c.serial > next_serial_) lost_ += c.serial - next_serial_;
    next_serial_ = c.serial + 1;
    watermark_ns_ = std::max(watermark_ns_, c.watermark_ns);
    const std::size_t n = c.xyz._length / 3;
    const Eigen::Quaterniond quat(c.quat_B_sensor[0], c.quat_B_sensor[1], c.quat_B_sensor[2], c.quat_B_sensor[3]);
    const Eigen::Vector3d origin(c.p_B_sensor[0], c.p_B_sensor[1], c.p_B_sensor[2]);
    if (!origin.allFinite() || !(quat.norm() > 0.5)) {
      log_->warn("cloud {}: expected a finite sensor pose with a unit quaternion, got none; dropped", c.stamp.cycle);
      if (lockstep_) publish(c.stamp);  // the map is unchanged, its watermark moves on
      return;
    }
    const Eigen::Matrix3f R = quat.normalized().toRotationMatrix().cast<float>();
    const Eigen::Vector3f t = origin.cast<float>();
    // Hits, then the rays without a return (free up to their point, nothing hit).
    const std::size_t clears = c.clear_xyz._length / 3;
    points_.resize(n + clears);
    hit_.assign(n + clears, 1);
    for (std::size_t i = 0; i < n; ++i)
      points_[i] = R * Eigen::Vector3f(c.xyz._buffer[3 * i], c.xyz._buffer[3 * i + 1], c.xyz._buffer[3 * i + 2]) + t;
    for (std::size_t i = 0; i < clears; ++i) {
      const float* p = c.clear_xyz._buffer + 3 * i;
      points_[n + i] = R * Eigen::Vector3f(p[0], p[1], p[2]) + t;
      hit_[n + i] = 0;
    }
    std::size_t filtered = 0;
    if (have_model_ && joint_in_->connected()) {
      wait_for_joint_state(c.stamp);
      const msg::JointState* js = joint_count_ > 0 ? &joint_state_at(c.stamp) : nullptr;
      if (!js || std::llabs(js->stamp.time_ns - c.stamp.time_ns) > max_pose_offset_ns_) {
        if (dropped_no_pose_++ % 100 == 0)
          log_->warn("cloud {}: no joint state within {:.1f} ms of its stamp (nearest {:.1f} ms off); dropped, as the "
                     "arm's pose in it is unknown ({} so far; deepen the joint_state connection's queue)",
                     c.stamp.cycle, 1e-6 * static_cast<double>(max_pose_offset_ns_),
                     js ? 1e-6 * static_cast<double>(std::llabs(js->stamp.time_ns - c.stamp.time_ns)) : -1.0,
                     dropped_no_pose_);
        if (lockstep_) publish(c.stamp);
        return;
      }
      filtered = self_filter(*js);
    }
    perception::InsertStats stats;
    if (seen_through_rad_ > 0.0) {
      // The rays without a return only count as ranges of the seen-through test, not cast.
      perception::SeenThrough st;
      st.R_SB = R.transpose();
      st.bin_rad = seen_through_rad_;
      st.margin = std::sqrt(3.0) * tree_->getResolution();
      st.clear_points = std::span<const Eigen::Vector3f>(points_.data() + n, clears);
      st.cast_rays = cast_rays_;
      stats = inserter_.insert(*tree_, origin, std::span<const Eigen::Vector3f>(points_.data(), n),
                               std::span<const std::uint8_t>(hit_.data(), n), max_range_, &st);
    } else {
      stats = inserter_.insert(*tree_, origin, points_, hit_, max_range_);
    }
    ++fused_;
    log_->debug("cloud {}: {} points, {} self-filtered, {} rays, {} hit, {} missed, {} seen through", c.stamp.cycle,
                stats.points, filtered, stats.rays, stats.hit_voxels, stats.missed_voxels, stats.seen_through);
    const std::int64_t t_ns = c.stamp.time_ns;
    if (!last_publish_ns_ || publish_period_ns_ == 0 || t_ns - *last_publish_ns_ >= publish_period_ns_) {
      // Lockstep: a map per cloud, for the watermarks. Realtime: one map per scan of the rig (the
      // clouds sharing a stamp) when they wait together: an encode per cloud would only delay
      // the next cloud.
      if (lockstep_) publish(c.stamp);
      else unpublished_ = c.stamp;
      last_publish_ns_ = t_ns;
    }
  }

  void take_joint_states() {
    if (!have_model_) return;
    joint_in_->take_each(joint_scratch_, [this](const msg::JointState& js) {
      joint_history_[joint_count_++ % joint_history_.size()] = js;
      newest_joint_ns_ = std::max(newest_joint_ns_, js.stamp.time_ns);
    });
  }

  // Joint states can arrive after the cloud that was taken at them: wait (bounded) for the
  // arm's pose at the cloud's time before filtering.
  void wait_for_joint_state(const msg::Stamp& stamp) {
    const auto deadline = std::chrono::steady_clock::now() + joint_wait_;
    while ((joint_count_ == 0 || newest_joint_ns_ < stamp.time_ns) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      take_joint_states();
    }
  }

  // The joint state nearest in time to `stamp`.
  const msg::JointState& joint_state_at(const msg::Stamp& stamp) {
    const std::size_t n = std::min<std::size_t>(joint_count_, joint_history_.size());
    const msg::JointState* best = &joint_history_[0];
    for (std::size_t i = 0; i < n; ++i) {
      const msg::JointState& js = joint_history_[i];
      if (std::llabs(js.stamp.time_ns - stamp.time_ns) < std::llabs(best->stamp.time_ns - stamp.time_ns)) best = &js;
    }
    return *best;
  }

  std::size_t self_filter(const msg::JointState& js) {
    arm::Vector7 q;
    for (int i = 0; i < arm::kDof; ++i) q[i] = js.q[i];
    arm::forward_kinematics(*model_, *data_, q);
    geometry::pose_arm(geometry_, *data_, pose_);
    // A box around the capsules rejects most points with three comparisons.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (int i = 0; i < pose_.capsule_count; ++i) {
      const auto& cap = pose_.capsules[i];
      const double r = cap.radius + padding_;
      lo = lo.cwiseMin(cap.axis.a.cwiseMin(cap.axis.b) - Eigen::Vector3d::Constant(r));
      hi = hi.cwiseMax(cap.axis.a.cwiseMax(cap.axis.b) + Eigen::Vector3d::Constant(r));
    }
    const Eigen::Vector3f lo_f = lo.cast<float>(), hi_f = hi.cast<float>();
    // Then each capsule's own box (a nanometre wider than the capsule and the padding: a point
    // outside it is farther than the padding, rounding included) before its distance; the first
    // capsule within the padding settles the point.
    std::array<Eigen::AlignedBox3d, geometry::kMaxCapsules> boxes;
    for (int c = 0; c < pose_.capsule_count; ++c) {
      const auto& cap = pose_.capsules[c];
      const Eigen::Vector3d r = Eigen::Vector3d::Constant(cap.radius + padding_ + 1e-9);
      boxes[c] = Eigen::AlignedBox3d(cap.axis.a.cwiseMin(cap.axis.b) - r, cap.axis.a.cwiseMax(cap.axis.b) + r);
    }
    std::size_t filtered = 0;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector3f& p = points_[i];
      if ((p.array() < lo_f.array()).any() || (p.array() > hi_f.array()).any()) continue;
      const Eigen::Vector3d x = p.cast<double>();
      for (int c = 0; c < pose_.capsule_count; ++c) {
        if (!boxes[c].contains(x)) continue;
        const auto& cap = pose_.capsules[c];
        if (geometry::segment_point(cap.axis, x).distance - cap.radius < padding_) {
          hit_[i] = 0;
          ++filtered;
          break;
        }
      }
    }
    return filtered;
  }

  void publish(const msg::Stamp& stamp) {
    const bool full = !incremental_ || publications_ % full_every_ == 0;
    if (incremental_) inserter_.take_changes(changed_);
    if (full) perception::encode_full(*tree_, bytes_);
    else perception::encode_changes(*tree_, changed_, bytes_);
    ++publications_;
    msg::MapUpdate m{};
    m.stamp = stamp;
    m.resolution = tree_->getResolution();
    m.full = full;
    m.watermark_ns = watermark_ns_;
    m.octree._buffer = bytes_.data();
    m.octree._length = static_cast<std::uint32_t>(bytes_.size());
    m.octree._maximum = m.octree._length;
    m.octree._release = false;
    if (!map_out_->write(m)) log_->warn("map {}: DDS refused the sample ({} bytes)", stamp.cycle, bytes_.size());
  }

  Status save(const std::string& path) {
    std::lock_guard<std::mutex> lock(tree_mutex_);
    if (!tree_->writeBinaryConst(path)) return Status::Error("save: cannot write '" + path + "'");
    log_->info("map saved to {} ({} leaves)", path, tree_->getNumLeafNodes());
    return Status::Ok();
  }

  std::shared_ptr<spdlog::logger> log_;
  InputPort<msg::PointCloud>* cloud_in_ = nullptr;
  InputPort<msg::JointState>* joint_in_ = nullptr;
  OutputPort<msg::MapUpdate>* map_out_ = nullptr;

  std::mutex tree_mutex_;
  std::unique_ptr<octomap::OcTree> tree_;
  perception::ScanInserter inserter_;
  double max_range_ = 0.0;
  double seen_through_rad_ = 0.0;  // 0: no seen-through clearing
  bool cast_rays_ = true;           // false: only seen-through clearing (needs seen_through_rad_)
  std::int64_t publish_period_ns_ = 0;
  std::optional<std::int64_t> last_publish_ns_;
  std::optional<msg::Stamp> unpublished_;  // realtime: the newest fused cloud not in a published map
  bool incremental_ = false;
  std::int64_t full_every_ = 10;
  std::int64_t publications_ = 0;
  std::string save_path_;
  std::vector<std::uint8_t> bytes_;
  std::vector<octomap::OcTreeKey> changed_;

  msg::PointCloud cloud_{};
  std::vector<Eigen::Vector3f> points_;
  std::vector<std::uint8_t> hit_;

  bool have_model_ = false;
  double padding_ = 0.0;
  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::ArmData> data_;
  geometry::ArmGeometry geometry_;
  geometry::ArmPose pose_;
  msg::JointState joint_scratch_{};
  std::vector<msg::JointState> joint_history_ = std::vector<msg::JointState>(4096);  // 4 s at 1 kHz
  std::uint64_t joint_count_ = 0;
  std::int64_t newest_joint_ns_ = 0;
  std::chrono::milliseconds joint_wait_{200};
  std::int64_t max_pose_offset_ns_ = 5'000'000;
  std::uint64_t dropped_no_pose_ = 0, fused_ = 0, lost_ = 0, next_serial_ = 0;
  std::int64_t watermark_ns_ = 0;  // of the newest cloud taken (fused or dropped)
  bool lockstep_ = false;
  Context* ctx_ = nullptr;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::OctomapFusion);
