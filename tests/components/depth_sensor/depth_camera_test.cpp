// The simulated depth camera against analytic scenes: a wall at a known distance seen at the
// right range in every pixel, points that land on the surfaces they hit once moved to the base
// frame, the arm seen where its capsule is and gone when it moves, range limits, and the noise's
// statistics; and the culled cast against MuJoCo's mj_ray pixel by pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "depth_camera.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace {

using namespace selfmotion;
using Eigen::Vector3d;
using Q = Eigen::Matrix<double, 7, 1>;

const std::string kHitArm = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";

std::shared_ptr<const sim::SimModel> world(const std::string& scene_text) {
  const scene::Scene s = scene::load_scene_string(scene_text);
  return sim::build_model(sim::load_robot(kHitArm, s, "none"), s, {});
}

// A wall whose face is the plane x = 1.9 of the base frame, well above the hanging arm.
const char* kWall = R"(
obstacles:
  - {name: wall, type: box, size: [0.2, 4, 4], position: [2.0, 0, 0.5]}
)";

sim::CameraConfig facing_the_wall() {
  sim::CameraConfig c;
  c.position_B = Vector3d(0, 0, 0.5);
  c.look_at_B = Vector3d(1, 0, 0.5);
  c.width = 64;
  c.height = 48;
  return c;
}

std::vector<Vector3d> points_in_base(const sim::DepthCamera& cam, const std::vector<float>& xyz, int n) {
  std::vector<Vector3d> out;
  for (int i = 0; i < n; ++i) out.push_back(cam.X_BS() * Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
  return out;
}

TEST(DepthCamera, LookAtGivesTheOpticalFrame) {
  const Eigen::Isometry3d X = sim::look_at(Vector3d(0, 0, 0.5), Vector3d(1, 0, 0.5), Vector3d::UnitZ());
  EXPECT_NEAR((X.linear().col(2) - Vector3d::UnitX()).norm(), 0, 1e-12);   // z forward
  EXPECT_NEAR((X.linear().col(1) + Vector3d::UnitZ()).norm(), 0, 1e-12);   // y down
  EXPECT_NEAR((X.linear().col(0) + Vector3d::UnitY()).norm(), 0, 1e-12);   // x right of +x is -y
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
}

TEST(DepthCamera, EveryPixelSeesTheWallAtItsAnalyticRange) {
  sim::DepthCamera cam(world(kWall), facing_the_wall());
  std::vector<float> xyz(cam.pixels() * 3);
  const int n = cam.render(Q::Zero(), xyz.data());
  ASSERT_EQ(n, cam.pixels());
  int i = 0;
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u, ++i) {
      const Vector3d ray_B = cam.X_BS().linear() * cam.ray_S(u, v);
      const double expected = 1.9 / ray_B.x();  // the ray from x = 0 meets the plane x = 1.9
      const Vector3d p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      ASSERT_NEAR(p.norm(), expected, 1e-5) << u << "," << v;  // float storage: ~1e-7 relative
    }
  }
  // The centre pixels look straight at the wall, 1.9 m away, along the optical z.
  const int centre = 24 * 64 + 32;
  EXPECT_NEAR(xyz[3 * centre + 2], 1.9, 2e-3);
}

TEST(DepthCamera, PointsInTheBaseFrameLieOnTheSurfaces) {
  sim::DepthCamera wall(world(kWall), facing_the_wall());
  std::vector<float> xyz(wall.pixels() * 3);
  for (const Vector3d& p : points_in_base(wall, xyz, wall.render(Q::Zero(), xyz.data()))) {
    ASSERT_NEAR(p.x(), 1.9, 1e-5);
  }
  sim::DepthCamera ball(world("obstacles:\n  - {name: ball, type: sphere, radius: 0.3, position: [1.5, 0.2, 0.6]}\n"),
                        facing_the_wall());
  const int n = ball.render(Q::Zero(), xyz.data());
  ASSERT_GT(n, 100);
  for (const Vector3d& p : points_in_base(ball, xyz, n)) {
    ASSERT_NEAR((p - Vector3d(1.5, 0.2, 0.6)).norm(), 0.3, 1e-5);
    ASSERT_LT(p.x(), 1.5);  // the near side only
  }
}

double segment_distance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

TEST(DepthCamera, SeesTheArmWhereItsCapsuleIs) {
  sim::CameraConfig c;
  c.position_B = Vector3d(1.0, 0, -0.4);
  c.look_at_B = Vector3d(0, 0, -0.4);
  c.width = 33;
  c.height = 33;
  const auto w = world("obstacles: []\n");
  sim::DepthCamera cam(w, c);
  std::vector<float> xyz(cam.pixels() * 3);
  // Straight down at q = 0 the capsules line up into one around the z axis, base to flange.
  int n = cam.render(Q::Zero(), xyz.data());
  ASSERT_GT(n, 20);
  double nearest = 1e9;
  for (const Vector3d& p : points_in_base(cam, xyz, n)) {
    EXPECT_NEAR(segment_distance(p, Vector3d(0, 0, 0), Vector3d(0, 0, -0.92)), 0.04, 1e-5);
    nearest = std::min(nearest, (p - c.position_B).norm());
  }
  EXPECT_NEAR(nearest, 0.96, 1e-3);  // the capsule's surface in front of the camera
  // Joint 2 (+y at the shoulder S) at 90 deg: the arm below S now points along -x at S's height.
  Q q = Q::Zero();
  q[1] = M_PI / 2;
  n = cam.render(q, xyz.data());
  ASSERT_GT(n, 0);
  for (const Vector3d& p : points_in_base(cam, xyz, n)) {
    const double d = std::min(segment_distance(p, Vector3d(0, 0, 0), Vector3d(0, 0, -0.1)),
                              segment_distance(p, Vector3d(0, 0, -0.1), Vector3d(-0.82, 0, -0.1)));
    EXPECT_NEAR(d, 0.04, 1e-5);
  }
  // Told not to see the arm, it sees nothing.
  c.see_arm = false;
  sim::DepthCamera blind(w, c);
  EXPECT_EQ(blind.render(Q::Zero(), xyz.data()), 0);
}

TEST(DepthCamera, RangeLimitsDropPoints) {
  sim::CameraConfig c = facing_the_wall();
  c.max_range = 1.8;
  sim::DepthCamera cam(world(kWall), c);
  std::vector<float> xyz(cam.pixels() * 3);
  EXPECT_EQ(cam.render(Q::Zero(), xyz.data()), 0);
  c.max_range = 4.0;
  c.min_range = 2.5;
  sim::DepthCamera near_blind(world(kWall), c);
  EXPECT_EQ(near_blind.render(Q::Zero(), xyz.data()), 0);
}

TEST(DepthCamera, NoiseIsGaussianWithTheGivenSigmaAndSeed) {
  sim::CameraConfig c = facing_the_wall();
  c.width = 160;
  c.height = 120;
  c.noise_sigma = 0.01;
  c.seed = 3;
  sim::DepthCamera cam(world(kWall), c);
  std::vector<float> xyz(cam.pixels() * 3);
  const int n = cam.render(Q::Zero(), xyz.data());
  ASSERT_EQ(n, cam.pixels());
  double sum = 0, sum2 = 0, beyond3 = 0;
  int i = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u, ++i) {
      const double truth = 1.9 / (cam.X_BS().linear() * cam.ray_S(u, v)).x();
      const double e = Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]).norm() - truth;
      sum += e;
      sum2 += e * e;
      beyond3 += std::abs(e) > 0.03;
    }
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 4 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(sigma, 0.01, 0.01 * 4 / std::sqrt(2.0 * n));  // standard error of sigma: sigma / sqrt(2n)
  EXPECT_NEAR(beyond3 / n, 0.0027, 0.0015);                  // Gaussian tails, not uniform ones
  // The same seed repeats the scan exactly; another seed does not.
  sim::DepthCamera again(world(kWall), c);
  std::vector<float> xyz2(again.pixels() * 3);
  again.render(Q::Zero(), xyz2.data());
  EXPECT_EQ(xyz, xyz2);
  c.seed = 4;
  sim::DepthCamera other(world(kWall), c);
  other.render(Q::Zero(), xyz2.data());
  EXPECT_NE(xyz, xyz2);
}

// A ball that moves and then leaves: every hit lies on the ball where scene::pose_at puts it at
// the render's time, and once it has left nothing is hit.
TEST(DepthCamera, SeesAMovingBallWhereItIsAtTheScansTime) {
  sim::DepthCamera cam(world(R"(
obstacles:
  - name: ball
    type: sphere
    radius: 0.3
    position: [1.5, -0.4, 0.5]
    motion:
      waypoints:
        - {t: 0.0, position: [1.5, -0.4, 0.5]}
        - {t: 2.0, position: [1.5, 0.4, 0.5]}
      disappear_s: 3.0
)"), facing_the_wall());
  std::vector<float> xyz(cam.pixels() * 3);
  for (double t : {0.0, 0.7, 1.0, 2.5}) {
    const double s = t >= 2.0 ? 1.0 : t / 2.0;
    const double law = s * s * s * (10 - 15 * s + 6 * s * s);
    const Vector3d centre(1.5, -0.4 + 0.8 * law, 0.5);
    const int n = cam.render(Q::Zero(), xyz.data(), t);
    ASSERT_GT(n, 50) << t;
    for (const Vector3d& p : points_in_base(cam, xyz, n)) ASSERT_NEAR((p - centre).norm(), 0.3, 1e-5) << "t = " << t;
  }
  EXPECT_EQ(cam.render(Q::Zero(), xyz.data(), 3.0), 0);
}

// clear_range: every ray that hits nothing within max_range comes out as a point at clear_range
// along it; the hits are as without.
TEST(DepthCamera, RaysWithoutAReturnAreFreeUpToTheClearRange) {
  sim::CameraConfig c = facing_the_wall();
  c.clear_range = 1.2;
  sim::DepthCamera cam(world("obstacles:\n  - {name: ball, type: sphere, radius: 0.3, position: [1.5, 0.2, 0.6]}\n"), c);
  sim::DepthCamera plain(world("obstacles:\n  - {name: ball, type: sphere, radius: 0.3, position: [1.5, 0.2, 0.6]}\n"),
                         facing_the_wall());
  std::vector<float> xyz(cam.pixels() * 3), clear(cam.pixels() * 3), xyz_plain(cam.pixels() * 3);
  const int hits = cam.render(Q::Zero(), xyz.data(), 0.0, clear.data());
  EXPECT_EQ(hits, plain.render(Q::Zero(), xyz_plain.data()));
  EXPECT_EQ(hits + cam.clears(), cam.pixels());
  ASSERT_GT(cam.clears(), 100);
  for (int i = 0; i < cam.clears(); ++i)
    ASSERT_NEAR(Vector3d(clear[3 * i], clear[3 * i + 1], clear[3 * i + 2]).norm(), 1.2, 1e-6);
}

// render() tests a geom only on the pixels its bounding sphere covers; mj_ray, one call per
// pixel over every geom, is the oracle. Every shape the scenes have (and a plane, unbounded),
// geoms partly out of view, behind the sensor, and one whose bounding sphere holds the sensor,
// the arm in random poses, a moving ball: the two give the same points, bit for bit, and the
// same clears.
TEST(DepthCamera, TheCulledCastGivesMjRaysPicturePixelByPixel) {
  const auto w = world(R"(
obstacles:
  - {name: floor, type: plane, position: [0, 0, -1.2]}
  - {name: panel, type: box, size: [0.4, 0.01, 0.3], position: [-0.14, 0.25, -0.2], rpy_deg: [10, 0, 30]}
  - {name: ball, type: sphere, radius: 0.05, position: [0.3, -0.2, -0.4]}
  - {name: post, type: capsule, radius: 0.03, length: 0.5, position: [0.2, 0.3, -0.6], rpy_deg: [60, 20, 0]}
  - {name: drum, type: cylinder, radius: 0.06, length: 0.2, position: [-0.3, -0.3, -0.5], rpy_deg: [0, 90, 0]}
  - {name: behind, type: sphere, radius: 0.2, position: [1.2, -1.2, 0.3]}
  - {name: around, type: box, size: [0.1, 0.1, 1.6], position: [0.55, -0.55, 0.05]}
  - name: mover
    type: sphere
    radius: 0.04
    position: [0.4, 0.4, -0.5]
    motion:
      waypoints:
        - {t: 0.0, position: [0.4, 0.4, -0.5]}
        - {t: 1.0, position: [-0.4, 0.1, -0.3]}
)");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (const bool see_arm : {true, false}) {
    sim::CameraConfig c;
    c.position_B = Vector3d(0.45, -0.55, 0.05);  // inside `around`'s bounding sphere
    c.look_at_B = Vector3d(-0.12, 0.22, -0.30);
    c.width = 97;  // odd sizes: no symmetry to hide an off-by-one
    c.height = 61;
    c.clear_range = 1.5;
    c.see_arm = see_arm;
    sim::DepthCamera culled(w, c), reference(w, c);
    const int n = culled.pixels() * 3;
    std::vector<float> a(n), b(n), ca(n), cb(n);
    int arm_points = 0;
    for (int k = 0; k < 25; ++k) {
      Q q;
      for (int j = 0; j < 7; ++j) q[j] = angle(rng);
      const double t = 0.05 * k;
      const int ha = culled.render(q, a.data(), t, ca.data());
      const int hb = reference.render_mj_ray(q, b.data(), t, cb.data());
      ASSERT_EQ(ha, hb) << "pose " << k;
      ASSERT_EQ(culled.clears(), reference.clears()) << "pose " << k;
      ASSERT_EQ(std::memcmp(a.data(), b.data(), sizeof(float) * 3 * ha), 0) << "pose " << k;
      ASSERT_EQ(std::memcmp(ca.data(), cb.data(), sizeof(float) * 3 * culled.clears()), 0) << "pose " << k;
      ASSERT_GT(ha, 100) << "pose " << k;  // the floor at least
      ASSERT_GT(culled.clears(), 100) << "pose " << k;  // and sky beside it
      arm_points += ha;
    }
    EXPECT_GT(arm_points, 0);
  }
}

}  // namespace

