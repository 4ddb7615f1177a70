// The per-cycle path of the distance monitor (pose the arm, run the query) allocates nothing.
#include <gtest/gtest.h>

#include "support/malloc_counter.h"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/distance_query.hpp"

namespace sg = selfmotion::geometry;
namespace sa = selfmotion::arm;

TEST(DistanceQuery, RunAllocatesNothing) {
  const sa::ArmModel model = sa::ArmModel::from_urdf_file(SELFMOTION_SOURCE_DIR "/configs/robots/hit_arm.urdf");
  const sg::ArmGeometry geometry = sg::parse_arm_geometry(R"(
capsules:
  - {name: upper_arm, from: S, to: E, radius: 0.04}
  - {name: forearm, from: E, to: W, radius: 0.04}
  - {name: wrist, from: W, to: tip, radius: 0.04}
)", "inline", model);
  std::vector<sg::VoxelKey> wall;
  for (int y = -40; y < 40; ++y)
    for (int z = -90; z < 0; ++z) wall.push_back({12, y, z});
  for (int i = 0; i < 30; ++i) wall.push_back({-10 - 3 * (i % 5), 3 * (i / 5), -40});
  auto voxels = std::make_shared<const sg::VoxelObstacles>(0.01, wall);
  sg::KnownObstacle floor;
  floor.shape = sg::KnownObstacle::Shape::kPlane;
  floor.X_BO.translation() = Eigen::Vector3d(0, 0, -1.0);
  sg::DistanceQuery query(voxels, {floor});
  sa::ArmData data(model);
  sg::ArmPose pose;
  sg::DistanceResult result;
  sa::Vector7 q = sa::Vector7::Constant(0.3);
  long calls = 0;
  int reported = 0;
  for (int i = 0; i < 200; ++i) {
    q[1] = -1.0 + 0.01 * i;
    q[3] = 0.5 + 0.005 * i;
    malloc_counter_start();
    sa::forward_kinematics(model, data, q);
    sg::pose_arm(geometry, data, pose);
    // Every other cycle with the witness band (the monitor's default), which walks the blocks again.
    sg::DistanceOptions options{0.3, 8};
    options.witness_band_voxels = (i % 2) ? 2.0 : 0.0;
    query.run(pose, options, result);
    calls += malloc_counter_stop();
    reported += result.count;
  }
  EXPECT_EQ(calls, 0);
  EXPECT_GT(reported, 200);
}
