// The distance_monitor plugin through the real loader, in-process on DDS (domain 31): reports
// against brute force (every voxel of the map as an FCL box against each capsule, the arm plane
// by Minkowski enumeration), one report per joint state with its cycle, map updates full and
// incremental, the scene's known obstacles, wait_for_map, configuration errors, and a step that
// allocates nothing.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "selfmotion/testing/malloc_counter.h"
#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"
#include "support/source_tree_dut.hpp"
#include "framework/geometry/fcl_oracle.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/geometry/distance_query.hpp"
#include <octomap/OcTree.h>

namespace {

using namespace selfmotion;
using selfmotion::testing::TestContextOptions;
using selfmotion::testing::TestNode;
using selfmotion::testing::wait_matched;
namespace sg = selfmotion::geometry;
namespace sa = selfmotion::arm;

constexpr double kRes = 0.01;
const std::string kGeometry = "configs/robots/hit_arm.geometry.yaml";

dds::Participant& participant() {
  static dds::Participant p(31, dds::loopback_config_xml());
  return p;
}

using Dut = selfmotion::testing::SourceTreeDut;
template <class T>
using Endpoint = selfmotion::testing::DeepEndpoint<T>;

const sa::ArmModel& model() {
  static const sa::ArmModel m = sa::ArmModel::from_urdf_file(SELFMOTION_SOURCE_DIR "/configs/robots/hit_arm.urdf");
  return m;
}

sa::Vector7 paper_q0() {
  sa::Vector7 q;
  q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  return q * M_PI / 180.0;
}

// The monitor with the test's ends of its ports.
struct Monitor {
  explicit Monitor(std::map<std::string, ParamValue> set, bool with_map = true, bool wired = true,
                   ClockMode clock = ClockMode::kRealtime)
      : dut("distance_monitor", set, participant(),
            with_map ? std::vector<std::string>{"joint_state", "map"} : std::vector<std::string>{"joint_state"},
            clock, wired ? std::vector<std::string>{} : std::vector<std::string>{"distance"}),
        joints_out(participant(), "sm/src/joint_state", true),
        map_out(participant(), "sm/src/map", true),
        report_in(participant(), "sm/dut/distance", false) {
    start = dut.start();
    EXPECT_TRUE(wait_matched(joints_out.get(), true));
    if (wired) {
      EXPECT_TRUE(wait_matched(report_in.get(), false));
    }
    if (with_map) {
      EXPECT_TRUE(wait_matched(map_out.get(), true));
    }
  }

  void send_map(const octomap::OcTree& tree, bool full, std::uint64_t map_cycle, std::int64_t stamp_ns = 0,
                std::int64_t watermark_ns = 0) {
    std::ostringstream s(std::ios::binary);
    tree.writeBinaryConst(s);
    bytes = s.str();
    msg::MapUpdate m{};
    m.stamp.cycle = map_cycle;
    m.stamp.time_ns = stamp_ns;
    m.watermark_ns = watermark_ns;
    m.resolution = tree.getResolution();
    m.full = full;
    m.octree._buffer = reinterpret_cast<std::uint8_t*>(bytes.data());
    m.octree._length = static_cast<std::uint32_t>(bytes.size());
    m.octree._maximum = m.octree._length;
    m.octree._release = false;
    ASSERT_TRUE(map_out.write(m));
  }

  // One joint state in, stepped until its report is out (false: none came).
  bool query(const sa::Vector7& q, msg::DistanceReport& out, int tries = 2000, std::int64_t time_ns = 0) {
    ++cycle;
    msg::JointState js{};
    js.stamp.cycle = cycle;
    js.stamp.time_ns = time_ns;
    for (int i = 0; i < 7; ++i) js.q[i] = q[i];
    joints_out.write(js);
    for (int i = 0; i < tries; ++i) {
      dut.step(cycle);
      bool got = false;
      report_in.take_each([&](const msg::DistanceReport& r) {
        out = r;
        got = true;
      });
      if (got) return true;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return false;
  }

  // Queries until the report's minimum changes from `before` (the map thread swapped a map in).
  // An event wait: the limit (tens of seconds) only ends one that will never succeed.
  bool wait_for_change(const sa::Vector7& q, double before, msg::DistanceReport& out) {
    for (int i = 0; i < 10000; ++i) {
      if (query(q, out) && std::abs(out.min_distance - before) > 1e-9) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }

  Dut dut;
  Status start = Status::Ok();
  Endpoint<msg::JointState> joints_out;
  Endpoint<msg::MapUpdate> map_out;
  Endpoint<msg::DistanceReport> report_in;
  std::string bytes;
  std::uint64_t cycle = 100;
};

// The paper's panel (0.4 x 0.4 x 0.01 at (-0.1425, 0.2468, -0.2), normal (-0.5, 0.866, 0)) as voxels.
octomap::OcTree panel_map(std::vector<sg::VoxelKey>& keys) {
  octomap::OcTree tree(kRes);
  const Eigen::Vector3d c(-0.1425, 0.2468, -0.2), n(-0.5, 0.866, 0);
  const Eigen::Vector3d e1 = n.cross(Eigen::Vector3d::UnitZ()).normalized();
  for (double a = -0.2; a <= 0.2; a += 0.004)
    for (double b = -0.2; b <= 0.2; b += 0.004) {
      const Eigen::Vector3d p = c + a * e1 + b * Eigen::Vector3d::UnitZ();
      tree.updateNode(octomap::point3d(p.x(), p.y(), p.z()), true);
    }
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const octomap::OcTreeKey k = it.getKey();
    keys.push_back({int(k[0]) - 32768, int(k[1]) - 32768, int(k[2]) - 32768});
  }
  return tree;
}

// Brute force over every voxel and every part of the arm at q.
double brute_force(const std::vector<sg::VoxelKey>& keys, const sa::Vector7& q, const sg::ArmGeometry& g) {
  sa::ArmData data(model());
  sa::forward_kinematics(model(), data, q);
  sg::ArmPose pose;
  sg::pose_arm(g, data, pose);
  double best = 1e9;
  for (const auto& k : keys) {
    const Eigen::Vector3d lo = Eigen::Vector3d(k.x, k.y, k.z) * kRes, hi = lo + Eigen::Vector3d::Constant(kRes);
    for (int i = 0; i < pose.capsule_count; ++i)
      best = std::min(best, oracle::box_capsule(lo, hi, pose.capsules[i].axis.a, pose.capsules[i].axis.b,
                                                 pose.capsules[i].radius));
    if (pose.has_plane && (0.5 * (lo + hi) - pose.plane.b).norm() < 0.6)
      best = std::min(best, std::max(0.0, oracle::triangle_box_minkowski(lo, hi, pose.plane.a, pose.plane.b, pose.plane.c) -
                                              pose.plane_radius));
  }
  return best;
}

TEST(DistanceMonitor, ReportsMatchBruteForceOnePerJointState) {
  std::vector<sg::VoxelKey> keys;
  const octomap::OcTree tree = panel_map(keys);
  const sg::ArmGeometry g = sg::load_arm_geometry(SELFMOTION_SOURCE_DIR "/" + kGeometry, model());
  // The nearest voxel's own witness pair, whose supporting plane is checked below (the band's
  // direction is checked against an analytic plane in tests/framework/geometry).
  Monitor m({{"geometry", kGeometry}, {"d_max", 0.3}, {"witness_band", 0.0}});
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  msg::DistanceReport r{};
  ASSERT_TRUE(m.query(paper_q0(), r));
  EXPECT_EQ(r.count, 0u);  // no map yet: nothing known
  EXPECT_DOUBLE_EQ(r.min_distance, 0.3);
  m.send_map(tree, true, 1);
  ASSERT_TRUE(m.wait_for_change(paper_q0(), 0.3, r));
  std::mt19937_64 gen(2);
  std::normal_distribution<double> jitter(0.0, 0.15);
  int compared = 0;
  for (int i = 0; i < 15; ++i) {
    sa::Vector7 q = paper_q0();
    if (i > 0)
      for (int j = 0; j < 7; ++j) q[j] += jitter(gen);
    ASSERT_TRUE(m.query(q, r));
    EXPECT_EQ(r.state_cycle, m.cycle);
    const double truth = brute_force(keys, q, g);
    if (truth < 0.3) {
      ASSERT_GE(r.count, 1u);
      EXPECT_NEAR(r.min_distance, truth, 2e-6) << "pose " << i;
      const auto& w = r.witnesses[0];
      EXPECT_NEAR(w.distance, r.min_distance, 1e-12);
      EXPECT_GE(w.obstacle_id, sg::kVoxelObstacleId);
      if (w.distance > 0) {
        // p_obstacle is the nearest point of the map to p_arm, and its voxel lies behind the
        // plane through it normal to c = (p_arm - p_obstacle) / d: c points away.
        const Eigen::Vector3d p_arm(w.p_B_arm), p_obs(w.p_B_obstacle);
        const Eigen::Vector3d c = (p_arm - p_obs) / w.distance;
        bool supporting = false;
        for (const auto& k : keys) {
          const Eigen::Vector3d lo = Eigen::Vector3d(k.x, k.y, k.z) * kRes, hi = lo + Eigen::Vector3d::Constant(kRes);
          ASSERT_GE((p_arm - p_arm.cwiseMax(lo).cwiseMin(hi)).norm(), w.distance - 1e-9);
          if ((p_obs - p_obs.cwiseMax(lo).cwiseMin(hi)).norm() > 1e-12) continue;
          bool behind = true;
          for (int corner = 0; corner < 8; ++corner) {
            const Eigen::Vector3d x((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(), (corner & 4) ? hi.z() : lo.z());
            behind = behind && c.dot(x - p_obs) <= 1e-9;
          }
          supporting = supporting || behind;
        }
        EXPECT_TRUE(supporting) << "pose " << i;
      }
      ++compared;
    } else {
      EXPECT_EQ(r.count, 0u);
    }
  }
  EXPECT_GT(compared, 8);
}

TEST(DistanceMonitor, IncrementalUpdatesAddAndRemoveObstacles) {
  std::vector<sg::VoxelKey> keys;
  const octomap::OcTree tree = panel_map(keys);
  Monitor m({{"geometry", kGeometry}, {"d_max", 0.3}});
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  m.send_map(tree, true, 1);
  msg::DistanceReport r{};
  ASSERT_TRUE(m.wait_for_change(paper_q0(), 0.3, r));
  const double panel = r.min_distance;
  // A block of voxels right next to the elbow, as an incremental update, then freed again.
  sa::ArmData data(model());
  sa::forward_kinematics(model(), data, paper_q0());
  const Eigen::Vector3d elbow = data.X_BL[4].translation();
  octomap::OcTree delta(kRes);
  const Eigen::Vector3d block = elbow + Eigen::Vector3d(0.0, 0.0, -0.07);
  for (int dx = -2; dx <= 2; ++dx)
    for (int dy = -2; dy <= 2; ++dy)
      delta.updateNode(octomap::point3d(block.x() + dx * kRes, block.y() + dy * kRes, block.z()), true);
  m.send_map(delta, false, 2);
  ASSERT_TRUE(m.wait_for_change(paper_q0(), panel, r));
  EXPECT_LT(r.min_distance, panel);
  EXPECT_GE(r.count, 2u);  // the block and the panel
  for (auto it = delta.begin_leafs(); it != delta.end_leafs(); ++it) it->setLogOdds(delta.getClampingThresMinLog());
  m.send_map(delta, false, 3);
  const double with_block = r.min_distance;
  ASSERT_TRUE(m.wait_for_change(paper_q0(), with_block, r));
  EXPECT_NEAR(r.min_distance, panel, 1e-12);
  EXPECT_EQ(r.count, 1u);
}

TEST(DistanceMonitor, DeclaredFixturesAreExact) {
  Monitor m({{"geometry", kGeometry}, {"d_max", 0.5}, {"fixtures", std::string("configs/known/solar_panel.yaml")}},
            false);
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  const sg::ArmGeometry g = sg::load_arm_geometry(SELFMOTION_SOURCE_DIR "/" + kGeometry, model());
  // The panel as an FCL box, against every capsule and the arm plane.
  const Eigen::Vector3d c(-0.1425, 0.2468, -0.2), n = Eigen::Vector3d(-0.5, 0.866, 0).normalized();
  for (int i = 0; i < 5; ++i) {
    sa::Vector7 q = paper_q0();
    q[0] += 0.05 * i;
    msg::DistanceReport r{};
    ASSERT_TRUE(m.query(q, r));
    sa::ArmData data(model());
    sa::forward_kinematics(model(), data, q);
    sg::ArmPose pose;
    sg::pose_arm(g, data, pose);
    // Panel frame: z along the normal, y as close to world up as the normal allows.
    Eigen::Matrix3d R;
    R.col(2) = n;
    R.col(1) = (Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(n) * n).normalized();
    R.col(0) = R.col(1).cross(R.col(2));
    Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
    X_BO.linear() = R;
    X_BO.translation() = c;
    const fcl::Boxd box(0.4, 0.4, 0.01);
    double truth = 1e9;
    for (int k = 0; k < pose.capsule_count; ++k) {
      const auto& cap = pose.capsules[k];
      const double length = (cap.axis.b - cap.axis.a).norm();
      fcl::Transform3d tc = fcl::Transform3d::Identity();
      tc.translation() = 0.5 * (cap.axis.a + cap.axis.b);
      tc.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (cap.axis.b - cap.axis.a) / length).toRotationMatrix();
      truth = std::min(truth, oracle::fcl_distance(box, fcl::Transform3d(X_BO.matrix()), fcl::Capsuled(cap.radius, length), tc));
    }
    const Eigen::Isometry3d X_OB = X_BO.inverse();
    truth = std::min(truth, oracle::triangle_box_minkowski(Eigen::Vector3d(-0.2, -0.2, -0.005), Eigen::Vector3d(0.2, 0.2, 0.005),
                                                           X_OB * pose.plane.a, X_OB * pose.plane.b, X_OB * pose.plane.c) -
                                pose.plane_radius);
    ASSERT_EQ(r.count, 1u);
    EXPECT_EQ(r.witnesses[0].obstacle_id, 1u);  // the scene's id of the panel
    EXPECT_NEAR(r.min_distance, truth, 2e-6) << "pose " << i;
  }
}

TEST(DistanceMonitor, MapVoxelsOfAKnownObstacleGiveWayToIt) {
  // The panel both in the scene and in the map: one witness, the exact one; a block elsewhere in
  // the map stays an obstacle of its own.
  std::vector<sg::VoxelKey> keys;
  octomap::OcTree tree = panel_map(keys);
  sa::ArmData data(model());
  sa::forward_kinematics(model(), data, paper_q0());
  const Eigen::Vector3d block = data.X_BL[4].translation() + Eigen::Vector3d(0.0, -0.02, -0.12);
  for (int dx = -2; dx <= 2; ++dx)
    for (int dy = -2; dy <= 2; ++dy) tree.updateNode(octomap::point3d(block.x() + dx * kRes, block.y() + dy * kRes, block.z()), true);
  Monitor m({{"geometry", kGeometry}, {"d_max", 0.5}, {"fixtures", std::string("configs/known/solar_panel.yaml")}});
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  msg::DistanceReport before{}, after{};
  ASSERT_TRUE(m.query(paper_q0(), before));
  ASSERT_EQ(before.count, 1u);
  m.send_map(tree, true, 1);
  for (int i = 0; i < 10000 && after.count != 2; ++i) {  // until the map is in (an event)
    ASSERT_TRUE(m.query(paper_q0(), after));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(after.count, 2u) << "the map's block should join the scene's panel";
  int panels = 0, blocks = 0;
  for (std::uint32_t i = 0; i < after.count; ++i) {
    panels += after.witnesses[i].obstacle_id == 1u;
    blocks += after.witnesses[i].obstacle_id >= sg::kVoxelObstacleId;
  }
  EXPECT_EQ(panels, 1);
  EXPECT_EQ(blocks, 1);
}

TEST(DistanceMonitor, WaitForMapPublishesNothingBeforeTheFirstMap) {
  std::vector<sg::VoxelKey> keys;
  const octomap::OcTree tree = panel_map(keys);
  Monitor m({{"geometry", kGeometry}, {"wait_for_map", true}});
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  msg::DistanceReport r{};
  EXPECT_FALSE(m.query(paper_q0(), r, 50));
  m.send_map(tree, true, 1);
  bool got = false;
  for (int i = 0; i < 10000 && !got; ++i) got = m.query(paper_q0(), r, 20);  // until the map is in
  EXPECT_TRUE(got);
  EXPECT_GE(r.count, 1u);
}

// Lockstep: the step of time t uses the map of every cloud taken up to t - L and of none after,
// whatever has arrived, and waits when it cannot yet know that map complete.
TEST(DistanceMonitor, LockstepUsesTheMapOfTMinusLatencyAndWaitsForIt) {
  constexpr std::int64_t ms = 1000000;
  std::vector<sg::VoxelKey> keys;
  const octomap::OcTree panel = panel_map(keys);
  // The panel and a block of voxels 7 cm below the elbow: the nearer obstacle.
  octomap::OcTree panel_and_block = panel;
  sa::ArmData data(model());
  sa::forward_kinematics(model(), data, paper_q0());
  const Eigen::Vector3d block = data.X_BL[4].translation() + Eigen::Vector3d(0.0, 0.0, -0.07);
  for (int dx = -2; dx <= 2; ++dx)
    for (int dy = -2; dy <= 2; ++dy)
      panel_and_block.updateNode(octomap::point3d(block.x() + dx * kRes, block.y() + dy * kRes, block.z()), true);
  const double d_panel = brute_force(keys, paper_q0(), sg::load_arm_geometry(SELFMOTION_SOURCE_DIR "/" + kGeometry, model()));

  Monitor m({{"geometry", kGeometry}, {"d_max", 0.3}, {"map_latency_ms", 10.0}}, true, true, ClockMode::kLockstep);
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  // Both maps at once: the first holds the scans up to 50 ms (the next comes at 60), the second
  // those up to 60 ms (the next at 70).
  m.send_map(panel, true, 1, 50 * ms, 60 * ms);
  m.send_map(panel_and_block, true, 2, 60 * ms, 70 * ms);
  msg::DistanceReport r{};
  // t = 55 ms: t - L = 45 ms is before every scan, whatever has arrived: no obstacle.
  ASSERT_TRUE(m.query(paper_q0(), r, 2000, 55 * ms));
  EXPECT_EQ(r.count, 0u);
  EXPECT_DOUBLE_EQ(r.min_distance, 0.3);
  // t = 65 ms: the scans up to 55 ms, the panel alone (the second map is already in, and newer).
  ASSERT_TRUE(m.query(paper_q0(), r, 2000, 65 * ms));
  ASSERT_EQ(r.count, 1u);
  EXPECT_NEAR(r.min_distance, d_panel, 2e-6);
  // t = 75 ms: the second map.
  ASSERT_TRUE(m.query(paper_q0(), r, 2000, 75 * ms));
  EXPECT_EQ(r.count, 2u);
  const double d_block = r.min_distance;
  EXPECT_LT(d_block, d_panel);

  // t = 85 ms: the scans up to 75 ms, and only the scans up to 70 are known to be in. The step
  // waits; a map of a scan at 80 ms tells it that none came between, and is not used.
  msg::JointState js{};
  js.stamp.cycle = ++m.cycle;
  js.stamp.time_ns = 85 * ms;
  for (int i = 0; i < 7; ++i) js.q[i] = paper_q0()[i];
  ASSERT_TRUE(m.joints_out.write(js));
  ASSERT_TRUE(m.dut.wait_for_input("joint_state"));
  std::thread step([&] { m.dut.step(m.cycle); });
  m.send_map(panel, true, 3, 80 * ms, 90 * ms);
  step.join();
  bool got = false;
  for (int i = 0; i < 10000 && !got; ++i) {  // the report the step wrote (an event)
    m.report_in.take_each([&](const msg::DistanceReport& d) {
      r = d;
      got = true;
    });
    if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(r.count, 2u);
  EXPECT_NEAR(r.min_distance, d_block, 1e-12);
  // t = 95 ms: the third map, the block gone.
  ASSERT_TRUE(m.query(paper_q0(), r, 2000, 95 * ms));
  EXPECT_EQ(r.count, 1u);
  EXPECT_NEAR(r.min_distance, d_panel, 2e-6);

  // t = 105 ms needs the scans up to 95 ms, and none has come: a stopping graph ends the wait
  // without a report.
  m.dut.context().set_stopping(true);
  EXPECT_FALSE(m.query(paper_q0(), r, 5, 105 * ms));
  EXPECT_TRUE(m.dut.context().faults().empty());
}

TEST(DistanceMonitor, LockstepFaultsWhenTheMapNeverComes) {
  Monitor m({{"geometry", kGeometry}, {"map_latency_ms", 10.0}, {"map_wait_ms", 50.0}}, true, true,
            ClockMode::kLockstep);
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  msg::DistanceReport r{};
  EXPECT_FALSE(m.query(paper_q0(), r, 5, 500 * 1000000LL));  // the scans up to 490 ms: none comes
  const auto faults = m.dut.context().faults();
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_NE(faults[0].find("lockstep: no map with the clouds taken up to t = 0.49"), std::string::npos) << faults[0];
}

TEST(DistanceMonitor, ConfigurationErrorsSayWhat) {
  Monitor missing({{"geometry", std::string("configs/robots/nope.geometry.yaml")}});
  EXPECT_FALSE(missing.start.ok());
  EXPECT_NE(missing.start.reason().find("nope.geometry.yaml"), std::string::npos) << missing.start.reason();
  Monitor no_fixtures({{"geometry", kGeometry}, {"fixtures", std::string("configs/known/nope.yaml")}});
  EXPECT_FALSE(no_fixtures.start.ok());
  EXPECT_NE(no_fixtures.start.reason().find("nope.yaml"), std::string::npos) << no_fixtures.start.reason();
  Monitor bad_block({{"geometry", kGeometry}, {"block_size", int64_t{6}}});
  EXPECT_FALSE(bad_block.start.ok());
  EXPECT_NE(bad_block.start.reason().find("power of two"), std::string::npos) << bad_block.start.reason();
}

TEST(DistanceMonitor, StepAllocatesNothing) {
  // The report output unwired: Cyclone's dds_write allocates its serialised copy of every sample
  // (2-3 blocks, measured), which is the runtime's business; the monitor's own work is measured.
  // Its write still counts as a failed one: the event that a step did the whole query. With
  // wait_for_map the step writes nothing before it has adopted the map's snapshot, so the test
  // waits on events, not on wall-clock time.
  std::vector<sg::VoxelKey> keys;
  const octomap::OcTree tree = panel_map(keys);
  Monitor m({{"geometry", kGeometry}, {"d_max", 0.3}, {"wait_for_map", true}}, true, false);
  ASSERT_TRUE(m.start.ok()) << m.start.reason();
  const OutputPortBase& report = m.dut.context().output_port("distance");
  auto send = [&](std::uint64_t cycle, int i) {
    msg::JointState js{};
    js.stamp.cycle = cycle;
    sa::Vector7 q = paper_q0();
    q[1] += 0.002 * i;
    for (int j = 0; j < 7; ++j) js.q[j] = q[j];
    m.joints_out.write(js);
  };
  m.send_map(tree, true, 1);
  std::uint64_t cycle = 999;
  // The map thread builds its snapshot; the first step that reports has adopted it.
  for (int i = 0; i < 30000 && report.failed() == 0; ++i) {
    send(++cycle, 0);
    m.dut.step(cycle);
    if (report.failed() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(report.failed(), 1u) << "the monitor never reported with the map";
  long calls = 0;
  for (int i = 0; i < 100; ++i) {
    send(++cycle, i);
    const std::uint64_t before = report.failed();
    // Every step is counted, also one that finds the joint state not yet delivered.
    for (int tries = 0; tries < 50000 && report.failed() == before; ++tries) {
      malloc_counter_start();
      m.dut.step(cycle);
      calls += malloc_counter_stop();
      if (report.failed() == before) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ASSERT_EQ(report.failed(), before + 1) << "step " << i << " never queried";
  }
  EXPECT_EQ(calls, 0);
}

}  // namespace
