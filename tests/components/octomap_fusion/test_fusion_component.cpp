// The octomap_fusion plugin through the real loader, in-process on DDS (domain 30), fed with
// synthetic clouds (sphere tracing of exact distance functions): the self-filter removes the arm
// and keeps an obstacle two voxels away; a moved obstacle's old voxels are free again within 3
// frames; a saved .bt loads in octomap-tools and equals OctoMap's own insertion of the same
// clouds; incremental updates rebuild the full map; a prior map is loaded.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"
#include "components/octomap_fusion/synthetic_scene.hpp"
#include "map_state.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "support/process.hpp"
#include "support/source_tree_dut.hpp"

namespace {

using namespace perception_test;
using namespace selfmotion;
using selfmotion::testing::TestContextOptions;
using selfmotion::testing::TestNode;
using selfmotion::testing::wait_matched;
namespace sg = selfmotion::geometry;
namespace sa = selfmotion::arm;
namespace sp = selfmotion::perception;

constexpr double kRes = 0.01;
const std::string kGeometry = "configs/robots/hit_arm.geometry.yaml";

dds::Participant& participant() {
  static dds::Participant p(30, dds::loopback_config_xml());
  return p;
}

using Dut = selfmotion::testing::SourceTreeDut;
template <class T>
using Endpoint = selfmotion::testing::DeepEndpoint<T>;

std::string temp_dir() {
  const std::string d = std::filesystem::temp_directory_path() / ("selfmotion_fusion_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(d);
  return d;
}

// One fusion instance with the test's ends of its ports.
struct Fusion {
  explicit Fusion(std::map<std::string, ParamValue> set)
      : dut("octomap_fusion", set, participant(), {"cloud", "joint_state"}),
        cloud_out(participant(), "sm/src/cloud", true),
        joints_out(participant(), "sm/src/joint_state", true),
        map_in(participant(), "sm/dut/map", false) {
    const Status s = dut.start();
    EXPECT_TRUE(s.ok()) << s.reason();
    EXPECT_TRUE(wait_matched(cloud_out.get(), true));
    EXPECT_TRUE(wait_matched(joints_out.get(), true));
    EXPECT_TRUE(wait_matched(map_in.get(), false));
  }

  void send_joints(const sa::Vector7& q, std::int64_t time_ns = 0) {
    msg::JointState js{};
    js.stamp.time_ns = time_ns;
    for (int i = 0; i < 7; ++i) js.q[i] = q[i];
    joints_out.write(js);
  }

  // Sends one cloud, steps the plugin until it has published the map, applies every map update.
  int fuse(std::vector<float>& xyz, const Camera& cam, std::int64_t time_ns = -1, std::vector<float>* clear = nullptr) {
    ++frame;
    msg::PointCloud c = cloud_message(xyz, cam, frame, time_ns >= 0 ? time_ns : frame * 100000000);
    if (clear) {
      c.clear_xyz._buffer = clear->data();
      c.clear_xyz._length = c.clear_xyz._maximum = static_cast<std::uint32_t>(clear->size());
      c.clear_xyz._release = false;
    }
    cloud_out.write(c);
    int got = 0;
    for (int i = 0; i < 4000 && got == 0; ++i) {
      dut.step(frame);
      got += map_in.take_each([&](const msg::MapUpdate& u) {
        const Status s = map.apply(u);
        EXPECT_TRUE(s.ok()) << s.reason();
        fulls += u.full;
      });
      if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    EXPECT_EQ(got, 1) << "frame " << frame;
    return got;
  }

  Dut dut;
  Endpoint<msg::PointCloud> cloud_out;
  Endpoint<msg::JointState> joints_out;
  Endpoint<msg::MapUpdate> map_in;
  sp::MapState map;
  std::uint64_t frame = 0;
  int fulls = 0;
};

// -1 unknown, 0 free, 1 occupied.
int state_at(const octomap::OcTree& t, const Eigen::Vector3d& p) {
  const octomap::OcTreeNode* n = t.search(p.x(), p.y(), p.z());
  return n ? int(t.isNodeOccupied(n)) : -1;
}

std::vector<Eigen::Vector3d> occupied_centres(const octomap::OcTree& t) {
  std::vector<sg::VoxelKey> keys;
  sp::occupied_voxels(t, keys);
  std::vector<Eigen::Vector3d> c;
  for (const auto& k : keys) c.push_back((Eigen::Vector3d(k.x, k.y, k.z) + Eigen::Vector3d::Constant(0.5)) * t.getResolution());
  return c;
}

struct ArmScene {
  sa::ArmModel model = sa::ArmModel::from_urdf_file(SELFMOTION_SOURCE_DIR "/configs/robots/hit_arm.urdf");
  sg::ArmGeometry geometry = sg::load_arm_geometry(SELFMOTION_SOURCE_DIR "/" + kGeometry, model);
  sg::ArmPose pose;
  sa::Vector7 q;
  SdfScene scene;
  Eigen::Vector3d sphere_centre;
  double sphere_radius = 0.06;

  // The arm at the paper's start pose, turned by `joint1_offset` about joint 1.
  explicit ArmScene(double joint1_offset = 0.0) {
    q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;  // the paper's start pose
    q *= M_PI / 180.0;
    q[0] += joint1_offset;
    sa::ArmData data(model);
    sa::forward_kinematics(model, data, q);
    sg::pose_arm(geometry, data, pose);
    for (int i = 0; i < pose.capsule_count; ++i) {
      SdfShape s;
      s.kind = SdfShape::kCapsule;
      s.a = pose.capsules[i].axis.a;
      s.b = pose.capsules[i].axis.b;
      s.radius = pose.capsules[i].radius;
      scene.shapes.push_back(s);
    }
    // A ball two voxels (0.02 m) from the forearm's surface, on the camera's side of it.
    const auto& fore = pose.capsules[2];
    const Eigen::Vector3d mid = 0.5 * (fore.axis.a + fore.axis.b);
    const Eigen::Vector3d axis = (fore.axis.b - fore.axis.a).normalized();
    Eigen::Vector3d out = (camera().p_B - mid);
    out = (out - out.dot(axis) * axis).normalized().cross(axis);  // beside the forearm as seen from the camera
    sphere_centre = mid + (fore.radius + 0.02 + sphere_radius) * out;
    SdfShape ball;
    ball.kind = SdfShape::kSphere;
    ball.a = sphere_centre;
    ball.radius = sphere_radius;
    scene.shapes.push_back(ball);
  }
  Camera camera() const {
    Camera c = Camera::looking({0.9, -0.3, -0.2}, {0.0, 0.15, -0.4}, {0, 0, 1});
    c.width = 320;
    c.height = 240;
    return c;
  }
};

// Filtered at a pose far from the one the camera saw, the arm would enter the map as an obstacle:
// such a cloud is dropped, and the next one with its pose is fused.
TEST(OctomapFusion, ACloudWithoutAJointStateNearItsStampIsDropped) {
  ArmScene s;
  std::vector<float> xyz = render(s.scene, s.camera());
  Fusion f({{"resolution", kRes}, {"geometry", kGeometry}, {"self_filter_wait_ms", 0.0}});
  f.send_joints(s.q, 0);
  ASSERT_TRUE(f.dut.wait_for_input("joint_state"));
  msg::PointCloud c = cloud_message(xyz, s.camera(), 1, 1000000000);  // 1 s after the only state
  f.cloud_out.write(c);
  ASSERT_TRUE(f.dut.wait_for_input("cloud"));  // in before the steps that must drop it
  int maps = 0;
  for (int i = 0; i < 200; ++i) {
    f.dut.step(1);
    maps += f.map_in.take_each([](const msg::MapUpdate&) {});
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(maps, 0) << "a cloud without its arm pose was fused";
  f.frame = 1;
  f.send_joints(s.q, 1100000000);
  // self_filter_wait_ms is 0 here, so the state must be in before the cloud: wait for it.
  ASSERT_TRUE(f.dut.wait_for_input("joint_state"));
  ASSERT_EQ(f.fuse(xyz, s.camera(), 1100000000), 1);
  EXPECT_FALSE(occupied_centres(*f.map.tree()).empty());
}

TEST(OctomapFusion, SelfFilterRemovesTheArmAndKeepsAnObstacleTwoVoxelsAway) {
  ArmScene s;
  ASSERT_EQ(s.pose.capsules[2].part, sg::ArmPart::kForearm);
  std::vector<float> xyz = render(s.scene, s.camera());
  ASSERT_GT(xyz.size(), 3000u);
  for (const bool filter : {false, true}) {
    std::map<std::string, ParamValue> set{{"resolution", kRes}};
    if (filter) set["geometry"] = kGeometry;
    Fusion f(set);
    for (int i = 0; i < 3; ++i) {
      f.send_joints(s.q, (f.frame + 1) * 100000000);  // the arm's state at the cloud's stamp
      ASSERT_TRUE(f.dut.wait_for_input("joint_state"));
      f.fuse(xyz, s.camera());
    }
    ASSERT_TRUE(f.map.has_map());
    int inside_arm = 0, ball_near_arm = 0, ball = 0;
    for (const Eigen::Vector3d& c : occupied_centres(*f.map.tree())) {
      const double to_arm = sg::distance_to_capsules(s.pose, c);
      inside_arm += to_arm < 0.0;
      const bool on_ball = std::abs((c - s.sphere_centre).norm() - s.sphere_radius) < kRes;
      ball += on_ball;
      ball_near_arm += on_ball && to_arm < 0.03;
    }
    if (filter) {
      EXPECT_EQ(inside_arm, 0) << "occupied voxels inside the arm's capsules";
      EXPECT_GT(ball_near_arm, 3) << "the ball's voxels next to the arm were filtered away";
    } else {
      EXPECT_GT(inside_arm, 50) << "without the filter the camera should see the arm";
    }
    EXPECT_GT(ball, 100);
  }
}

int voxels_inside(const octomap::OcTree& t, const sg::ArmPose& pose) {
  int n = 0;
  for (const Eigen::Vector3d& c : occupied_centres(t)) n += sg::distance_to_capsules(pose, c) < 0.0;
  return n;
}

TEST(OctomapFusion, SelfFilterUsesTheJointStateOfTheCloudsTime) {
  // A moving arm: the cloud shows the arm where it was at the cloud's stamp, not where the newest
  // joint state puts it.
  const ArmScene then(0.0), now(0.25), later(0.5);
  Fusion f({{"resolution", kRes}, {"geometry", kGeometry}});
  f.send_joints(then.q, 1000000000);
  f.send_joints(now.q, 1500000000);
  ASSERT_TRUE(f.dut.wait_for_input("joint_state", 2));
  std::vector<float> xyz = render(then.scene, then.camera());
  f.fuse(xyz, then.camera(), 1000000000);
  EXPECT_EQ(voxels_inside(*f.map.tree(), then.pose), 0) << "filtered at the newest pose, not the cloud's";
  // A cloud newer than every joint state waits for its own.
  std::vector<float> xyz_later = render(later.scene, later.camera());
  std::thread late([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    f.send_joints(later.q, 2000000000);
  });
  f.fuse(xyz_later, later.camera(), 2000000000);
  late.join();
  EXPECT_EQ(voxels_inside(*f.map.tree(), later.pose), 0) << "did not wait for the cloud's joint state";
}

SdfScene wall_and_box(const Eigen::Vector3d& box_centre) {
  SdfScene scene;
  SdfShape wall;
  wall.kind = SdfShape::kBox;
  wall.X_BO.translation() = Eigen::Vector3d(1.6, 0, 0);
  wall.half = Eigen::Vector3d(0.05, 1.5, 1.5);
  SdfShape box;
  box.kind = SdfShape::kBox;
  box.X_BO.translation() = box_centre;
  box.half = Eigen::Vector3d(0.05, 0.08, 0.08);
  scene.shapes = {wall, box};
  return scene;
}

Camera wall_camera() {
  Camera c = Camera::looking({0, 0, 0}, {1, 0, 0}, {0, 0, 1});
  c.width = 240;
  c.height = 180;
  c.fov_deg = 50;
  return c;
}

TEST(OctomapFusion, MovedObstacleIsFreeAgainWithinThreeFrames) {
  Fusion f({{"resolution", kRes}});
  const Eigen::Vector3d a(0.9, 0.0, 0.0), b(0.9, 0.3, 0.05);
  std::vector<float> at_a = render(wall_and_box(a), wall_camera());
  for (int i = 0; i < 6; ++i) f.fuse(at_a, wall_camera());  // long enough to saturate at the clamp
  std::vector<Eigen::Vector3d> old;
  for (const Eigen::Vector3d& c : occupied_centres(*f.map.tree()))
    if ((c - a).cwiseAbs().maxCoeff() < 0.1) old.push_back(c);
  ASSERT_GT(old.size(), 150u);
  std::vector<float> at_b = render(wall_and_box(b), wall_camera());
  int frames_to_clear = 0;
  for (int frame = 1; frame <= 5 && frames_to_clear == 0; ++frame) {
    f.fuse(at_b, wall_camera());
    int still = 0, seen_free = 0;
    for (const Eigen::Vector3d& c : old) {
      still += state_at(*f.map.tree(), c) == 1;
      seen_free += state_at(*f.map.tree(), c) == 0;
    }
    std::printf("frame %d after the move: %d of %zu old voxels occupied, %d free\n", frame, still, old.size(), seen_free);
    if (still == 0) {
      EXPECT_EQ(seen_free, static_cast<int>(old.size())) << "old voxels should be seen free, not unknown";
      frames_to_clear = frame;
    }
  }
  EXPECT_GE(frames_to_clear, 1);
  EXPECT_LE(frames_to_clear, 3);
  // And the box is mapped where it went.
  int at_new = 0;
  for (const Eigen::Vector3d& c : occupied_centres(*f.map.tree())) at_new += (c - b).cwiseAbs().maxCoeff() < 0.1;
  EXPECT_GT(at_new, 150);
}

// A box that leaves into open space (no wall behind it) leaves its voxels in the map: nothing is
// seen where it was. Rays without a return, sent as free up to 1.5 m (depth_sensor clear_range),
// clear them within 3 frames, as a box moved in front of a wall is.
TEST(OctomapFusion, WhatLeavesIntoOpenSpaceIsClearedByRaysWithoutAReturn) {
  Fusion f({{"resolution", kRes}});
  const Eigen::Vector3d a(0.9, 0.0, 0.0);
  SdfScene box_only = wall_and_box(a);
  box_only.shapes.erase(box_only.shapes.begin());  // no wall
  std::vector<float> seen = render(box_only, wall_camera());
  for (int i = 0; i < 6; ++i) f.fuse(seen, wall_camera());
  std::vector<Eigen::Vector3d> old;
  for (const Eigen::Vector3d& c : occupied_centres(*f.map.tree()))
    if ((c - a).cwiseAbs().maxCoeff() < 0.1) old.push_back(c);
  ASSERT_GT(old.size(), 150u);
  const auto occupied = [&] {
    int n = 0;
    for (const Eigen::Vector3d& c : old) n += state_at(*f.map.tree(), c) == 1;
    return n;
  };
  // The box gone: an empty cloud changes nothing.
  std::vector<float> nothing;
  for (int i = 0; i < 5; ++i) f.fuse(nothing, wall_camera());
  EXPECT_EQ(occupied(), static_cast<int>(old.size()));
  // Every ray as a clear point 1.5 m out.
  const Camera cam = wall_camera();
  const double fpx = 0.5 * cam.width / std::tan(0.5 * cam.fov_deg * M_PI / 180.0);
  std::vector<float> clear;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d p = 1.5 * Eigen::Vector3d(u + 0.5 - 0.5 * cam.width, v + 0.5 - 0.5 * cam.height, fpx).normalized();
      clear.insert(clear.end(), {float(p.x()), float(p.y()), float(p.z())});
    }
  int frames_to_clear = 0;
  for (int frame = 1; frame <= 5 && frames_to_clear == 0; ++frame) {
    f.fuse(nothing, cam, -1, &clear);
    if (occupied() == 0) frames_to_clear = frame;
  }
  EXPECT_GE(frames_to_clear, 1);
  EXPECT_LE(frames_to_clear, 3);
  // And nothing at 1.5 m became an obstacle.
  for (const Eigen::Vector3d& c : occupied_centres(*f.map.tree())) EXPECT_LT(c.norm(), 1.4) << c.transpose();
}

// Rays 13 mrad apart (an 80 x 60 camera) are 12 mm apart where a box 0.9 m out was, more than a
// 1 cm voxel: when the box has gone, ray casting leaves some of its voxels between the rays for
// good. The seen-through test (seen_through_bin_mrad) clears every one the scans see through
// within 3 frames and keeps those a nearer ball hides from the camera: what is hidden is kept.
// So does the test alone, with no ray cast (cast_rays false), and it then learns no free space.
// Oracle: the segment from the camera to each old voxel against the ball, exactly.
TEST(OctomapFusion, SeenThroughClearsWhatSparseRaysMissAndKeepsWhatIsHidden) {
  const Eigen::Vector3d a(0.9, 0.0, 0.0), ball(0.45, 0.04, 0.0);
  const double ball_r = 0.03;
  SdfScene box_only = wall_and_box(a);
  box_only.shapes.erase(box_only.shapes.begin());  // no wall
  SdfScene ball_only;
  SdfShape b;
  b.kind = SdfShape::kSphere;
  b.a = ball;
  b.radius = ball_r;
  ball_only.shapes = {b};
  Camera coarse = wall_camera();
  coarse.width = 80;
  coarse.height = 60;
  coarse.fov_deg = 60;
  std::vector<float> ball_hits, ball_clear;
  ball_hits = render(ball_only, coarse, 4.0, &ball_clear, 1.5);
  // Where the segment from the camera (at the origin) to c passes the ball's centre.
  const auto miss_distance = [&](const Eigen::Vector3d& c) {
    const double t = std::clamp(ball.dot(c) / c.squaredNorm(), 0.0, 1.0);
    return (t * c - ball).norm();
  };
  enum Mode { kRaysOnly, kSeenThrough, kSeenThroughOnly };
  for (const Mode mode : {kRaysOnly, kSeenThrough, kSeenThroughOnly}) {
    const bool seen_through = mode != kRaysOnly;
    const char* name = mode == kRaysOnly ? "rays only" : mode == kSeenThrough ? "seen-through" : "seen-through, no rays";
    SCOPED_TRACE(name);
    Fusion f({{"resolution", kRes}, {"seen_through_bin_mrad", seen_through ? 20.0 : 0.0},
              {"cast_rays", mode != kSeenThroughOnly}});
    std::vector<float> dense = render(box_only, wall_camera());
    for (int i = 0; i < 6; ++i) f.fuse(dense, wall_camera());
    int free_leaves = 0;
    for (auto it = f.map.tree()->begin_leafs(); it != f.map.tree()->end_leafs(); ++it)
      free_leaves += !f.map.tree()->isNodeOccupied(*it);
    if (mode == kSeenThroughOnly) EXPECT_EQ(free_leaves, 0) << "no ray cast, no free space learnt";
    else EXPECT_GT(free_leaves, 1000);
    std::vector<Eigen::Vector3d> hidden, visible;
    for (const Eigen::Vector3d& c : occupied_centres(*f.map.tree())) {
      if ((c - a).cwiseAbs().maxCoeff() > 0.1) continue;
      const double m = miss_distance(c);
      if (m < ball_r - 0.005) hidden.push_back(c);
      else if (m > ball_r + 0.03) visible.push_back(c);
    }
    ASSERT_GT(hidden.size(), 20u);
    ASSERT_GT(visible.size(), 60u);
    for (int frame = 1; frame <= 3; ++frame) {
      std::vector<float> hits = ball_hits, clear = ball_clear;
      f.fuse(hits, coarse, -1, &clear);
    }
    int visible_left = 0, hidden_left = 0;
    for (const Eigen::Vector3d& c : visible) visible_left += state_at(*f.map.tree(), c) == 1;
    for (const Eigen::Vector3d& c : hidden) hidden_left += state_at(*f.map.tree(), c) == 1;
    std::printf("%s: %d of %zu seen-through voxels still occupied, %d of %zu hidden ones\n",
                name, visible_left, visible.size(), hidden_left, hidden.size());
    EXPECT_EQ(hidden_left, static_cast<int>(hidden.size()));
    if (seen_through) EXPECT_EQ(visible_left, 0);
    else EXPECT_GT(visible_left, 0);  // what the test is for: sparse rays miss voxels
  }
}

TEST(OctomapFusion, SavedMapLoadsInOctomapToolsAndEqualsOctomapsOwnInsertion) {
  const std::string dir = temp_dir();
  const std::string on_request = dir + "/requested.bt", at_cleanup = dir + "/cleanup.bt", ref = dir + "/reference.bt";
  std::vector<std::vector<float>> clouds;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0.9, 0, 0), Eigen::Vector3d(0.8, 0.1, -0.1)})
    clouds.push_back(render(wall_and_box(c), wall_camera()));
  {
    Fusion f({{"resolution", kRes}, {"save_path", at_cleanup}});
    for (auto& xyz : clouds) f.fuse(xyz, wall_camera());
    const Status s = f.dut.component().on_request("save", on_request);
    ASSERT_TRUE(s.ok()) << s.reason();
    EXPECT_FALSE(f.dut.component().on_request("load", "").ok());
  }
  ASSERT_TRUE(std::filesystem::exists(at_cleanup)) << "no map saved at cleanup";
  // OctoMap's own discretised insertion of the same clouds, written by OctoMap's own writer.
  octomap::OcTree reference(kRes);
  reference.setProbHit(0.7);
  reference.setProbMiss(0.35);
  reference.setClampingThresMin(0.12);
  reference.setClampingThresMax(0.8);
  const Camera cam = wall_camera();
  for (const auto& xyz : clouds) {
    octomap::Pointcloud pc;
    for (std::size_t i = 0; i < xyz.size(); i += 3) {
      const Eigen::Vector3d p = cam.R_BS * Eigen::Vector3d(xyz[i], xyz[i + 1], xyz[i + 2]) + cam.p_B;
      pc.push_back(float(p.x()), float(p.y()), float(p.z()));
    }
    reference.insertPointCloud(pc, octomap::point3d(0, 0, 0), 3.0, false, true);
  }
  ASSERT_TRUE(reference.writeBinary(ref));
  using selfmotion::testing::run_process;
  for (const std::string& bt : {on_request, at_cleanup, ref}) {
    const auto r = run_process("convert_octree " + bt + " " + bt + ".ot", 60);
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  for (const std::string& bt : {on_request, at_cleanup}) {
    const auto cmp = run_process("compare_octrees " + bt + ".ot " + ref + ".ot", 60);
    ASSERT_EQ(cmp.exit_code, 0) << cmp.out;
    EXPECT_NE(cmp.out.find("KLD: 0\n"), std::string::npos) << cmp.out;
  }
  const auto vrml = run_process("bt2vrml " + on_request, 60);
  ASSERT_EQ(vrml.exit_code, 0) << vrml.out;
  std::size_t occupied = 0;
  for (auto it = reference.begin_leafs(); it != reference.end_leafs(); ++it) occupied += reference.isNodeOccupied(*it);
  EXPECT_NE(vrml.out.find("Finished writing " + std::to_string(occupied) + " voxels"), std::string::npos) << vrml.out;
  std::filesystem::remove_all(dir);
}

TEST(OctomapFusion, IncrementalUpdatesRebuildTheFullMapAndAPriorMapLoads) {
  const std::string dir = temp_dir();
  const std::string saved = dir + "/full.bt";
  {
    Fusion f({{"resolution", kRes}, {"incremental", true}, {"full_every", int64_t{4}}, {"save_path", saved}});
    for (const Eigen::Vector3d& c : {Eigen::Vector3d(0.9, 0, 0), Eigen::Vector3d(0.9, 0.2, 0), Eigen::Vector3d(0.7, -0.2, 0.1),
                                     Eigen::Vector3d(0.9, 0, 0.2), Eigen::Vector3d(1.0, 0.1, 0), Eigen::Vector3d(0.6, 0, 0)}) {
      std::vector<float> xyz = render(wall_and_box(c), wall_camera());
      f.fuse(xyz, wall_camera());
    }
    EXPECT_EQ(f.fulls, 2);  // updates 1 and 5
    f.dut.stop();
    octomap::OcTree full(kRes);
    ASSERT_TRUE(full.readBinary(saved));
    // Same occupancy, voxel by voxel, in the rebuilt map as in the fusion's own.
    std::vector<sg::VoxelKey> a, b;
    sp::occupied_voxels(full, a);
    sp::occupied_voxels(*f.map.tree(), b);
    auto key_less = [](const sg::VoxelKey& x, const sg::VoxelKey& y) {
      return std::tie(x.x, x.y, x.z) < std::tie(y.x, y.y, y.z);
    };
    std::sort(a.begin(), a.end(), key_less);
    std::sort(b.begin(), b.end(), key_less);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), [](auto& x, auto& y) { return x.x == y.x && x.y == y.y && x.z == y.z; }));
    EXPECT_GT(a.size(), 200u);
  }
  {
    Fusion g({{"resolution", kRes}, {"prior_map", saved}});
    std::vector<float> xyz = {0.0f, 0.0f, -0.5f};  // one point behind the camera, away from the prior's voxels
    g.fuse(xyz, wall_camera());
    octomap::OcTree prior(kRes);
    ASSERT_TRUE(prior.readBinary(saved));
    std::vector<sg::VoxelKey> a, b;
    sp::occupied_voxels(prior, a);
    sp::occupied_voxels(*g.map.tree(), b);
    EXPECT_EQ(b.size(), a.size() + 1);  // the prior's voxels and the new point's
  }
  {
    Dut bad("octomap_fusion", {{"prior_map", std::string("/nonexistent/map.bt")}}, participant(), {});
    const Status s = bad.start();
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.reason().find("prior_map"), std::string::npos) << s.reason();
  }
  {
    // No rays and no seen-through test would never clear anything: refused, naming both.
    Dut bad("octomap_fusion", {{"cast_rays", false}}, participant(), {});
    const Status s = bad.start();
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.reason().find("cast_rays"), std::string::npos) << s.reason();
    EXPECT_NE(s.reason().find("seen_through_bin_mrad"), std::string::npos) << s.reason();
  }
  {
    // Seen-through bins finer than the direction bins can number: refused with the value.
    Dut bad("octomap_fusion", {{"seen_through_bin_mrad", 0.01}}, participant(), {});
    const Status s = bad.start();
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.reason().find("seen_through_bin_mrad"), std::string::npos) << s.reason();
    EXPECT_NE(s.reason().find("at least 0.1 mrad"), std::string::npos) << s.reason();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
