// distance_monitor: the arm's distance to every distinct obstacle, once per joint state, for the
// controller's repulsion (AVOIDANCE.md §5).
//
// Ports:   joint_state (JointState)     in, required; triggers the step
//          map         (MapUpdate)      in, optional: the fused OctoMap, full or incremental
//          distance    (DistanceReport) out: state_cycle = joint_state.stamp.cycle, the minimum
//                                       and up to max_witnesses witness pairs, nearest first;
//                                       map_stamp_ns = the newest frame in the map measured
// Params:  geometry (arm capsules), urdf (empty: the geometry file's urdf:), arm_plane,
//          d_max, max_witnesses, witness_band, fixtures (known:), block_size, cluster_reach,
//          wait_for_map, map_poll_ms, map_latency_ms and map_wait_ms (lockstep).
// Trigger: `trigger: [joint_state]`, dispatch inline or thread.
// Threading: the step is the real-time path (no allocation, no locks, no exceptions): forward
//          kinematics, the capsules and the arm plane, one DistanceQuery over the newest obstacle
//          snapshot. A map thread (started in activate) takes map updates (read into voxels by
//          geometry::OccupiedMap, no OcTree built), rebuilds the
//          VoxelObstacles (blocks, obstacles as connected components) and hands a new snapshot to
//          the step through a lock-free queue; the step hands old ones back through another.
// Lockstep: the step of simulated time t uses the map of every cloud stamped at or before
//          t - map_latency_ms and of none after (the maps' stamps and watermarks tell which),
//          and waits for it as the loop waits for the bus: the same run gives the same numbers
//          on an idle and on a loaded machine (docs/PERCEPTION.md, "Lockstep").
//
// Obstacle ids: a scene obstacle reports its scene id, a map obstacle kVoxelObstacleId + its
// component number (renumbered with every map). With known obstacles, the map's voxels within a
// voxel diagonal of one are dropped: they are that obstacle, seen.
#include <array>
#include <atomic>
#include <limits>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/distance_query.hpp"
#include "selfmotion/geometry/known_obstacles.hpp"
#include "selfmotion/geometry/occupied_map.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/clock.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/wakeup.hpp"
#include "selfmotion/scene/scene.hpp"

namespace selfmotion::components {
namespace {

static_assert(static_cast<int>(geometry::ArmPart::kUpperArm) == selfmotion_msgs_kArmPartUpperArm);
static_assert(static_cast<int>(geometry::ArmPart::kForearm) == selfmotion_msgs_kArmPartForearm);
static_assert(static_cast<int>(geometry::ArmPart::kArmPlane) == selfmotion_msgs_kArmPartArmPlane);
static_assert(static_cast<int>(geometry::ArmPart::kWrist) == selfmotion_msgs_kArmPartWrist);
static_assert(static_cast<int>(geometry::ArmPart::kOther) == selfmotion_msgs_kArmPartOther);
static_assert(geometry::kMaxWitnesses == sizeof(msg::DistanceReport{}.witnesses) / sizeof(msg::Witness));


void copy3(double (&dst)[3], const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) dst[i] = v[i];
}

}  // namespace

class DistanceMonitor final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("distance_monitor", PluginKind::kComponent,
                           "distances from the arm's capsules and arm plane to the map's obstacles, every cycle")
        .input<msg::JointState>("joint_state", "arm pose; triggers the step")
        .input<msg::MapUpdate>("map", "occupancy map from octomap_fusion", false)
        .output<msg::DistanceReport>("distance", "minimum distance and one witness pair per obstacle")
        .param_string("geometry", std::nullopt, {},
                      "the arm's capsules, configs/robots/NAME.geometry.yaml; validate parses it against its robot")
        .from_section("robot.geometry")
        .param_string("urdf", std::string(), {},
                      "robot description (empty: the geometry file's urdf:); validate loads it")
        .from_section("robot.urdf")
        .param_bool("arm_plane", true,
                    "include the triangle S-E-W between upper arm and forearm, thickened by the thinner link's "
                    "radius")
        .param_double("d_max", 0.2, 1e-3, 10.0, "m", "report range: obstacles farther away are not reported")
        .param_int("max_witnesses", 8, 0, 8, "K: witness pairs per report, one per obstacle")
        .param_double("witness_band", 2.0, 0.0, 20.0, "voxels",
                      "a map obstacle's witness direction: the weighted mean over its voxels within this many voxel "
                      "edges of its nearest, which a voxel staircase does not tilt (0: the nearest voxel's own pair; "
                      "the distance is the exact minimum either way)")
        .param_string("fixtures", std::string(), {},
                      "the fixtures the deployment declares (a scene file of their own, docs/SCENES.md), measured "
                      "exactly, their voxels dropped from the map; poses go to the base frame through its "
                      "robot.base; validate loads it; empty: the map only. The graph's world: file is refused here "
                      "(the truth firewall, docs/ARCHITECTURE.md)")
        .from_section("known.fixtures")
        .param_int("block_size", 8, 1, 64, "voxels per edge of a broad-phase block; a power of two")
        .unit("voxels")
        .param_int("cluster_reach", 2, 1, 4,
                   "voxels whose keys differ by at most this in every axis are one obstacle (1: 26-neighbours; 2 "
                   "bridges one-voxel gaps)")
        .unit("voxels")
        .param_bool("wait_for_map", false, "publish nothing until the first map has arrived")
        .param_double("map_poll_ms", 2.0, 0.1, 1000.0, "ms", "how often the map thread looks for updates")
        .param_double("map_latency_ms", 100.0, 1.0, 10000.0, "ms",
                      "lockstep: the sensor chain's latency L; the step of simulated time t uses the map of every "
                      "cloud taken at or before t - L, and of none after")
        .param_double("map_wait_ms", 30000.0, 1.0, 600000.0, "ms",
                      "lockstep: how long (wall clock) a step waits for that map before the run faults")
        .rule(file_rules::urdf_file_rule("urdf"))
        .rule(file_rules::geometry_file_rule("geometry", "urdf", true))
        .rule(file_rules::scene_file_rule("fixtures"))
        .build();
  }

  Status configure(Context& ctx) override {
    log_ = ctx.logger();
    lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    joint_in_ = ctx.input<msg::JointState>("joint_state");
    map_in_ = ctx.input<msg::MapUpdate>("map");
    distance_out_ = ctx.output<msg::DistanceReport>("distance");
    const Parameters& p = ctx.params();
    options_.d_max = p.get_double("d_max");
    options_.max_witnesses = static_cast<int>(p.get_int("max_witnesses"));
    options_.witness_band_voxels = p.get_double("witness_band");
    const int block = static_cast<int>(p.get_int("block_size"));
    if ((block & (block - 1)) != 0) return Status::Error("parameter 'block_size': expected a power of two, got " + std::to_string(block));
    voxel_options_ = {block, static_cast<int>(p.get_int("cluster_reach"))};
    wait_for_map_ = p.get_bool("wait_for_map");
    poll_ = std::chrono::microseconds(static_cast<std::int64_t>(p.get_double("map_poll_ms") * 1e3));
    latency_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("map_latency_ms") * 1e6));
    map_wait_ns_ = static_cast<std::int64_t>(std::llround(p.get_double("map_wait_ms") * 1e6));
    ctx_ = &ctx;
    in_lockstep_ = lockstep_ && map_in_->connected();

    const std::string geometry_path = ctx.resolve_path(p.get_string("geometry"));
    std::string urdf = p.get_string("urdf").empty() ? std::string() : ctx.resolve_path(p.get_string("urdf"));
    try {
      if (urdf.empty()) urdf = geometry::geometry_urdf_path(geometry_path);
      if (urdf.empty()) return Status::Error("parameter 'urdf': expected a path (the geometry file names none), got none");
      model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(urdf));
      geometry_ = geometry::load_arm_geometry(geometry_path, *model_);
    } catch (const std::exception& e) {
      return Status::Error("arm geometry: " + std::string(e.what()));
    }
    if (!p.get_bool("arm_plane")) geometry_.arm_plane = false;
    data_ = std::make_unique<arm::ArmData>(*model_);

    if (const std::string fixtures = p.get_string("fixtures"); !fixtures.empty()) {
      try {
        known_ = geometry::known_obstacles(scene::load_scene_file(ctx.resolve_path(fixtures)));
      } catch (const std::exception& e) {
        return Status::Error("parameter 'fixtures': " + std::string(e.what()));
      }
      log_->info("{} declared fixtures (known obstacles)", known_.size());
    }
    current_ = new Snapshot{nullptr, geometry::DistanceQuery(nullptr, known_), 0, 0};
    return Status::Ok();
  }

  Status activate() override {
    stop_.store(false);
    map_thread_ = std::thread([this] { map_loop(); });
    return Status::Ok();
  }

  StepResult step(const StepInfo& info) override {
    msg::JointState js;
    if (!joint_in_->take(js)) return StepResult::kOk;
    if (in_lockstep_) {
      if (!adopt_map_of(js.stamp.time_ns - latency_ns_)) return StepResult::kOk;
    } else {
      adopt_map_of(std::numeric_limits<std::int64_t>::max());
    }
    if (wait_for_map_ && !current_->voxels) return StepResult::kOk;
    arm::Vector7 q;
    for (int i = 0; i < arm::kDof; ++i) q[i] = js.q[i];
    if (!q.allFinite()) {
      if (rejected_++ % 1000 == 0) log_->warn("joint state {}: expected finite q, got NaN or inf ({} so far)", js.stamp.cycle, rejected_);
      return StepResult::kOk;
    }
    arm::forward_kinematics(*model_, *data_, q);
    geometry::pose_arm(geometry_, *data_, pose_);
    current_->query.run(pose_, options_, result_);

    msg::DistanceReport r{};
    // Lockstep: the bus cycle, as every stage of the loop stamps it (the node's own step count
    // depends on how its triggers came together, i.e. on the machine).
    r.stamp.time_ns = lockstep_ ? js.stamp.time_ns : info.time_ns;
    r.stamp.cycle = lockstep_ ? js.stamp.cycle : info.cycle;
    r.state_cycle = js.stamp.cycle;
    r.map_stamp_ns = current_->voxels ? current_->stamp_ns : 0;
    r.min_distance = result_.min_distance;
    r.count = static_cast<std::uint32_t>(result_.count);
    for (int i = 0; i < result_.count; ++i) {
      const geometry::Witness& w = result_.witnesses[i];
      msg::Witness& o = r.witnesses[i];
      copy3(o.p_B_arm, w.p_arm);
      copy3(o.p_B_obstacle, w.p_obstacle);
      o.distance = w.distance;
      o.arm_part = static_cast<std::uint8_t>(w.part);
      o.obstacle_id = w.obstacle_id;
    }
    distance_out_->write(r);
    return StepResult::kOk;
  }

  Status deactivate() override {
    stop_.store(true);
    if (!map_thread_.joinable()) return Status::Ok();  // not active (the destructor's call)
    if (const dds_entity_t w = waitset_.load(); w > 0) dds_waitset_set_trigger(w, true);  // out of its wait now
    map_thread_.join();
    while (Snapshot* s = ready_.pop()) delete s;
    while (Snapshot* s = retired_.pop()) delete s;
    if (in_lockstep_) {
      ctx_->report(ctx_->node_name() + ".map_wait_max_ms", 1e-6 * static_cast<double>(wait_max_ns_));
      ctx_->report(ctx_->node_name() + ".map_wait_total_ms", 1e-6 * static_cast<double>(wait_total_ns_));
    }
    return Status::Ok();
  }

  Status cleanup() override {
    delete current_;
    current_ = nullptr;
    return Status::Ok();
  }

  ~DistanceMonitor() override {
    deactivate();
    cleanup();
  }

 private:
  // The obstacles of one map, with the map's newest cloud stamp and its watermark (every cloud
  // stamped before it is in the map).
  struct Snapshot {
    std::shared_ptr<const geometry::VoxelObstacles> voxels;
    geometry::DistanceQuery query;
    std::int64_t stamp_ns;
    std::int64_t watermark_ns;
  };

  // A single-producer single-consumer queue of snapshots, lock-free: the map thread pushes
  // ready ones and pops retired ones, the step the other way round.
  class SnapshotQueue {
   public:
    static constexpr std::size_t kCapacity = 64;
    bool push(Snapshot* s) {
      const std::size_t tail = tail_.load(std::memory_order_relaxed);
      if (tail - head_.load(std::memory_order_acquire) == kCapacity) return false;
      slots_[tail % kCapacity] = s;
      tail_.store(tail + 1, std::memory_order_release);
      return true;
    }
    Snapshot* front() const {
      const std::size_t head = head_.load(std::memory_order_relaxed);
      return head == tail_.load(std::memory_order_acquire) ? nullptr : slots_[head % kCapacity];
    }
    Snapshot* pop() {
      Snapshot* s = front();
      if (s) head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
      return s;
    }
    bool full() const {
      return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire) == kCapacity;
    }

   private:
    std::array<Snapshot*, kCapacity> slots_{};
    std::atomic<std::size_t> head_{0}, tail_{0};
  };

  // Real-time side of the hand-over: adopts, in order, every ready snapshot whose newest cloud
  // was taken at or before `until_ns`. In lockstep it then waits until the map is known to be
  // complete up to `until_ns`: its watermark is past it, or a newer map is ready. Returns false
  // when the graph stops (or the wait faults) first.
  bool adopt_map_of(std::int64_t until_ns) {
    const std::int64_t t0 = in_lockstep_ ? monotonic_ns() : 0;
    for (;;) {
      while (Snapshot* next = ready_.front()) {
        if (next->stamp_ns > until_ns || retired_.full()) break;
        ready_.pop();
        retired_.push(current_);
        current_ = next;
      }
      if (!in_lockstep_ || until_ns < 0) return true;
      const Snapshot* next = ready_.front();
      if (current_->watermark_ns > until_ns || (next && next->stamp_ns > until_ns)) break;
      if (ctx_->stopping()) return false;
      const std::int64_t waited = monotonic_ns() - t0;
      if (waited > map_wait_ns_) {
        if (!wait_faulted_) {
          wait_faulted_ = true;
          ctx_->fault("lockstep: no map with the clouds taken up to t = " + std::to_string(1e-9 * static_cast<double>(until_ns)) +
                      " s after waiting " + std::to_string(1e-6 * static_cast<double>(map_wait_ns_)) +
                      " ms (the camera or fusion stalled, or fusion drops its maps)");
        }
        return false;
      }
      // Until the map thread hands over a snapshot (or 1 ms, to look at stopping and the limit).
      map_ready_.wait_for(1'000'000);
    }
    const std::int64_t waited = monotonic_ns() - t0;
    wait_max_ns_ = std::max(wait_max_ns_, waited);
    wait_total_ns_ += waited;
    return true;
  }

  // Realtime: every waiting update is applied, then one snapshot of the result. Lockstep: one
  // snapshot per complete scan, so that the step can pick the map of each time exactly.
  void map_loop() {
    msg::MapUpdate update{};
    std::vector<geometry::VoxelKey> keys;
    // Lockstep: between maps the thread sleeps until one arrives (a read condition on the map
    // reader) instead of looking every 100 us; deactivate() triggers the waitset, and it still
    // looks every 10 ms for stop_.
    dds_entity_t waitset = 0, cond = 0;
    if (in_lockstep_ && map_in_->reader() > 0) {
      cond = dds_create_readcondition(map_in_->reader(), DDS_ANY_STATE);
      waitset = cond > 0 ? dds_create_waitset(dds_get_participant(map_in_->reader())) : 0;
      // Attached to itself, the waitset wakes on dds_waitset_set_trigger (deactivate()).
      if (waitset <= 0 || dds_waitset_attach(waitset, cond, cond) != DDS_RETCODE_OK ||
          dds_waitset_attach(waitset, waitset, waitset) != DDS_RETCODE_OK) {
        if (waitset > 0) dds_delete(waitset);
        if (cond > 0) dds_delete(cond);
        waitset = cond = 0;
      }
    }
    waitset_.store(waitset);
    while (!stop_.load()) {
      while (Snapshot* s = retired_.pop()) delete s;
      bool changed = false;
      std::int64_t stamp_ns = 0, watermark_ns = 0;
      const auto apply = [&](const msg::MapUpdate& u) {
        const std::string e = map_.apply({u.octree._buffer, u.octree._length}, u.resolution, u.full);
        if (!e.empty()) log_->warn("map {}: {}", u.stamp.cycle, e);
        changed = true;  // a refused update still moves the watermark on: the map is what it was
        stamp_ns = std::max(stamp_ns, u.stamp.time_ns);
        watermark_ns = std::max(watermark_ns, u.watermark_ns);
      };
      if (in_lockstep_) {
        // A map whose watermark is its own stamp has more clouds of that scan to come (a camera
        // rig): no step can use it alone, so it only goes into the map.
        while (!ready_.full() && map_in_->take_oldest(update)) {
          apply(update);
          if (update.watermark_ns != update.stamp.time_ns) break;
        }
      } else {
        map_in_->take_each(update, apply);
      }
      if (changed) publish_snapshot(keys, stamp_ns, watermark_ns);
      else if (waitset > 0 && !ready_.full()) dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(10));
      else std::this_thread::sleep_for(in_lockstep_ ? std::chrono::microseconds(100) : poll_);
    }
    waitset_.store(0);
    if (waitset > 0) {
      dds_delete(waitset);
      dds_delete(cond);
    }
    dds_sample_free(&update, &selfmotion_msgs_MapUpdate_desc, DDS_FREE_CONTENTS);
  }

  void publish_snapshot(std::vector<geometry::VoxelKey>& keys, std::int64_t stamp_ns, std::int64_t watermark_ns) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      // The same voxels as the last snapshot's (most scans of a still world): its obstacles again.
      std::shared_ptr<const geometry::VoxelObstacles> voxels;
      if (last_voxels_ && map_.version() == last_version_) {
        voxels = last_voxels_;
      } else {
        // In one order, (z, y, x), whatever the map's history (full maps or changes): the same
        // voxels give the same obstacles, numbered alike, and the same sums.
        map_.sorted_keys(keys, key_scratch_);
        geometry::drop_voxels_of_known(keys, map_.resolution(), known_);  // keeps the order
        voxels = std::make_shared<const geometry::VoxelObstacles>(map_.resolution(), keys, voxel_options_);
        last_voxels_ = voxels;
        last_version_ = map_.version();
      }
      auto* s = new Snapshot{voxels, geometry::DistanceQuery(voxels, known_), stamp_ns, watermark_ns};
      while (!ready_.push(s)) {  // realtime: the step takes them all at its next cycle
        if (stop_.load()) {
          delete s;
          return;
        }
        std::this_thread::sleep_for(poll_);
      }
      map_ready_.notify();  // a lockstep step may be waiting for it
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      log_->debug("map {}: {} voxels, {} obstacles, {} blocks, built in {:.1f} ms", map_.updates(),
                  voxels->voxel_count(), voxels->cluster_count(), voxels->block_count(), ms);
    } catch (const std::exception& e) {
      log_->warn("map {}: {}", map_.updates(), e.what());
    }
  }

  std::shared_ptr<spdlog::logger> log_;
  bool lockstep_ = false;
  InputPort<msg::JointState>* joint_in_ = nullptr;
  InputPort<msg::MapUpdate>* map_in_ = nullptr;
  OutputPort<msg::DistanceReport>* distance_out_ = nullptr;

  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::ArmData> data_;
  geometry::ArmGeometry geometry_;
  geometry::ArmPose pose_;
  geometry::DistanceOptions options_;
  geometry::DistanceResult result_;
  geometry::VoxelObstaclesOptions voxel_options_;
  std::shared_ptr<const geometry::VoxelObstacles> last_voxels_;  // map thread: the last snapshot's
  std::uint64_t last_version_ = 0;                                // and the map's version then
  std::vector<geometry::KnownObstacle> known_;
  bool wait_for_map_ = false;
  std::uint64_t rejected_ = 0;

  // Snapshot hand-over: the map thread pushes to ready_, the step moves them to current_ and the
  // previous one to retired_, the map thread deletes the retired ones.
  Snapshot* current_ = nullptr;
  SnapshotQueue ready_, retired_;
  Context* ctx_ = nullptr;
  bool in_lockstep_ = false, wait_faulted_ = false;
  std::int64_t latency_ns_ = 100'000'000, map_wait_ns_ = 30'000'000'000, wait_max_ns_ = 0;
  std::int64_t wait_total_ns_ = 0;  // lockstep: the loop's time waiting for maps
  std::vector<std::uint64_t> key_scratch_;  // map thread
  detail::Wakeup map_ready_;                 // map thread to step: a snapshot is ready
  std::atomic<bool> stop_{false};
  std::atomic<dds_entity_t> waitset_{0};  // the map thread's, while it runs (lockstep)
  std::thread map_thread_;
  std::chrono::microseconds poll_{2000};
  geometry::OccupiedMap map_;  // the map's occupied voxels, read from its stream without an OcTree
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::DistanceMonitor);
