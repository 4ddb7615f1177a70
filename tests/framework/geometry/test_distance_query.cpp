// DistanceQuery against brute force: every occupied voxel as an FCL box against each arm part
// (FCL capsules and triangles, GJK), on random maps of well-separated obstacles and random arm
// poses of the paper's arm; exact analytic cases; witness directions; one witness per obstacle.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "fcl_oracle.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/distance_query.hpp"
#include "selfmotion/geometry/known_obstacles.hpp"

namespace sg = selfmotion::geometry;
namespace sa = selfmotion::arm;
using sg::Vec3;

namespace {

constexpr double kRes = 0.01;

// The paper's arm with a capsule per link (as configs/robots/hit_arm.geometry.yaml has it).
const char* kGeometry = R"(
robot: hit_arm
capsules:
  - {name: base, from: base, to: S, radius: 0.04}
  - {name: upper_arm, from: S, to: E, radius: 0.04}
  - {name: forearm, from: E, to: W, radius: 0.04}
  - {name: wrist, from: W, to: tip, radius: 0.04}
)";

const sa::ArmModel& model() {
  static const sa::ArmModel m = sa::ArmModel::from_urdf_file(SELFMOTION_SOURCE_DIR "/configs/robots/hit_arm.urdf");
  return m;
}

Vec3 centre_of(const sg::VoxelKey& k) { return (Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * kRes; }
sg::Aabb cube_of(const sg::VoxelKey& k) {
  return {Vec3(k.x, k.y, k.z) * kRes, Vec3(k.x + 1, k.y + 1, k.z + 1) * kRes};
}

double point_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - x).norm();
}

// One arm part as the oracle sees it.
struct Part {
  bool triangle;
  Vec3 a, b, c;
  double radius;
  sg::ArmPart label;
};

std::vector<Part> parts_of(const sg::ArmPose& pose) {
  std::vector<Part> parts;
  for (int i = 0; i < pose.capsule_count; ++i) {
    const sg::PosedCapsule& c = pose.capsules[i];
    parts.push_back({false, c.axis.a, c.axis.b, Vec3::Zero(), c.radius, c.part});
  }
  if (pose.has_plane)
    parts.push_back({true, pose.plane.a, pose.plane.b, pose.plane.c, pose.plane_radius, sg::ArmPart::kArmPlane});
  return parts;
}

double oracle_distance(const Part& p, const sg::VoxelKey& k) {
  const sg::Aabb b = cube_of(k);
  if (p.triangle) return std::max(0.0, oracle::triangle_box_minkowski(b.lo, b.hi, p.a, p.b, p.c) - p.radius);
  if ((p.b - p.a).norm() < 1e-9) {  // a zero-length link: a sphere
    const fcl::Boxd box(b.hi - b.lo);
    fcl::Transform3d tb = fcl::Transform3d::Identity();
    tb.translation() = b.center();
    fcl::Transform3d ts = fcl::Transform3d::Identity();
    ts.translation() = p.a;
    return oracle::fcl_distance(box, tb, fcl::Sphered(p.radius), ts);
  }
  return oracle::box_capsule(b.lo, b.hi, p.a, p.b, p.radius);
}

// A lower bound (centre distance minus the half diagonal) that lets the oracle skip voxels that
// cannot be the nearest of their obstacle.
double rough_distance(const Part& p, const sg::VoxelKey& k) {
  const Vec3 x = centre_of(k);
  double d;
  if (p.triangle) {
    d = oracle::point_triangle_by_projection(x, p.a, p.b, p.c);
  } else {
    d = point_segment(x, p.a, p.b);
  }
  return d - p.radius - 0.5 * std::sqrt(3.0) * kRes;
}

struct Obstacle {
  std::vector<sg::VoxelKey> voxels;
};

// Random voxel shapes near the arm, each at least 3 voxels (Chebyshev) from every other.
std::vector<Obstacle> random_map(std::mt19937_64& gen, const Vec3& around, int count) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Obstacle> obstacles;
  std::map<std::tuple<int, int, int>, int> owner;
  for (int attempt = 0; attempt < 200 && static_cast<int>(obstacles.size()) < count; ++attempt) {
    const Vec3 c = around + 0.35 * Vec3(u(gen), u(gen), u(gen));
    const int kind = static_cast<int>((u(gen) + 1.0) * 1.5);  // box, sphere shell, scattered blob
    const double size = 0.02 + 0.05 * (u(gen) + 1.0);
    Obstacle o;
    const int n = static_cast<int>(size / kRes) + 1;
    const sg::VoxelKey ck = sg::VoxelObstacles::key_of(c, kRes);
    for (int dz = -n; dz <= n; ++dz)
      for (int dy = -n; dy <= n; ++dy)
        for (int dx = -n; dx <= n; ++dx) {
          const double r = kRes * std::sqrt(double(dx * dx + dy * dy + dz * dz));
          bool take = false;
          if (kind == 0) take = std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) <= n / 2;
          else if (kind == 1) take = std::abs(r - size) < 0.7 * kRes;
          else take = r < size && u(gen) > 0.3;
          if (take) o.voxels.push_back({ck.x + dx, ck.y + dy, ck.z + dz});
        }
    if (o.voxels.empty()) continue;
    bool clear = true;
    for (const sg::VoxelKey& k : o.voxels) {
      for (int dz = -3; dz <= 3 && clear; ++dz)
        for (int dy = -3; dy <= 3 && clear; ++dy)
          for (int dx = -3; dx <= 3 && clear; ++dx)
            if (owner.count({k.x + dx, k.y + dy, k.z + dz})) clear = false;
      if (!clear) break;
    }
    if (!clear) continue;
    for (const sg::VoxelKey& k : o.voxels) owner[{k.x, k.y, k.z}] = static_cast<int>(obstacles.size());
    obstacles.push_back(std::move(o));
  }
  return obstacles;
}

void random_q(std::mt19937_64& gen, sa::Vector7& q) {
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int i = 0; i < 7; ++i) q[i] = u(gen);
}

// The arm's parts at q.
sg::ArmPose posed_at(const sg::ArmGeometry& geometry, sa::ArmData& data, const sa::Vector7& q) {
  sa::forward_kinematics(model(), data, q);
  sg::ArmPose pose;
  sg::pose_arm(geometry, data, pose);
  return pose;
}

std::vector<sg::VoxelKey> voxels_of(const std::vector<Obstacle>& obstacles) {
  std::vector<sg::VoxelKey> all;
  for (const Obstacle& o : obstacles) all.insert(all.end(), o.voxels.begin(), o.voxels.end());
  return all;
}

}  // namespace

TEST(DistanceQuery, MatchesBruteForceOnRandomMapsAndPoses) {
  const sg::ArmGeometry geometry = sg::parse_arm_geometry(kGeometry, "test", model());
  ASSERT_TRUE(geometry.arm_plane);
  sa::ArmData data(model());
  std::mt19937_64 gen(7);
  const double d_max = 0.15;
  int compared = 0, witnesses_checked = 0, plane_witnesses = 0;
  for (int trial = 0; trial < 24; ++trial) {
    sa::Vector7 q;
    random_q(gen, q);
    const sg::ArmPose pose = posed_at(geometry, data, q);
    const Vec3 around = (pose.plane.a + pose.plane.b + pose.plane.c) / 3.0;
    const std::vector<Obstacle> obstacles = random_map(gen, around, 10);
    const std::vector<sg::VoxelKey> all = voxels_of(obstacles);
    auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, all);
    ASSERT_EQ(voxels->cluster_count(), obstacles.size());
    sg::DistanceQuery query(voxels, {});
    sg::DistanceResult result;
    query.run(pose, {d_max, 8}, result);

    // Oracle: per obstacle, the least distance over its voxels and the arm's parts.
    const std::vector<Part> parts = parts_of(pose);
    std::vector<double> truth(obstacles.size(), d_max);
    std::vector<std::vector<double>> per_part(obstacles.size(), std::vector<double>(parts.size(), 1e9));
    for (std::size_t o = 0; o < obstacles.size(); ++o)
      for (const sg::VoxelKey& k : obstacles[o].voxels)
        for (std::size_t p = 0; p < parts.size(); ++p) {
          if (rough_distance(parts[p], k) > std::min(d_max, per_part[o][p])) continue;
          const double d = oracle_distance(parts[p], k);
          per_part[o][p] = std::min(per_part[o][p], d);
          truth[o] = std::min(truth[o], d);
        }
    std::vector<std::size_t> near;
    for (std::size_t o = 0; o < obstacles.size(); ++o)
      if (truth[o] < d_max - 1e-5) near.push_back(o);
    const double min_truth = *std::min_element(truth.begin(), truth.end());
    ASSERT_NEAR(result.min_distance, min_truth, 2e-6) << "trial " << trial;
    ASSERT_EQ(result.count, static_cast<int>(std::min<std::size_t>(near.size(), 8))) << "trial " << trial;

    std::set<std::size_t> seen;
    for (int i = 0; i < result.count; ++i) {
      const sg::Witness& w = result.witnesses[i];
      if (i > 0) {
        EXPECT_GE(w.distance, result.witnesses[i - 1].distance);
      }
      // Which obstacle: the one whose voxels hold p_obstacle.
      std::size_t which = obstacles.size();
      double far = 1e9;
      for (std::size_t o = 0; o < obstacles.size(); ++o)
        for (const sg::VoxelKey& k : obstacles[o].voxels) {
          const sg::Aabb b = cube_of(k);
          const double d = (w.p_obstacle - w.p_obstacle.cwiseMax(b.lo).cwiseMin(b.hi)).norm();
          if (d < far) far = d, which = o;
        }
      ASSERT_LT(far, 1e-9) << "witness obstacle point off every voxel";
      EXPECT_TRUE(seen.insert(which).second) << "two witnesses for one obstacle";
      EXPECT_NEAR(w.distance, truth[which], 2e-6) << "trial " << trial << " witness " << i;
      EXPECT_GE(w.obstacle_id, sg::kVoxelObstacleId);
      // The part: the oracle's nearest, when it is clearly nearest.
      std::vector<double> sorted = per_part[which];
      std::size_t best_part = std::min_element(sorted.begin(), sorted.end()) - sorted.begin();
      std::sort(sorted.begin(), sorted.end());
      if (sorted.size() > 1 && sorted[1] - sorted[0] > 1e-5) {
        EXPECT_EQ(w.part, parts[best_part].label);
      }
      plane_witnesses += w.part == sg::ArmPart::kArmPlane;
      if (w.distance > 1e-9) {
        // p_arm on the surface of its part, the pair spanning the distance, and no voxel of the
        // obstacle nearer to p_arm: c = (p_arm - p_obstacle) / d points away from the obstacle.
        EXPECT_NEAR((w.p_arm - w.p_obstacle).norm(), w.distance, 1e-9);
        const Vec3 c = (w.p_arm - w.p_obstacle) / w.distance;
        bool supporting = false;  // the voxel holding p_obstacle lies behind the plane normal to c
        for (const sg::VoxelKey& k : obstacles[which].voxels) {
          const sg::Aabb b = cube_of(k);
          const Vec3 nearest = w.p_arm.cwiseMax(b.lo).cwiseMin(b.hi);
          ASSERT_GE((w.p_arm - nearest).norm(), w.distance - 1e-9);
          if ((w.p_obstacle - w.p_obstacle.cwiseMax(b.lo).cwiseMin(b.hi)).norm() > 1e-12) continue;
          bool behind = true;
          for (int corner = 0; corner < 8; ++corner) {
            const Vec3 x((corner & 1) ? b.hi.x() : b.lo.x(), (corner & 2) ? b.hi.y() : b.lo.y(),
                         (corner & 4) ? b.hi.z() : b.lo.z());
            behind = behind && c.dot(x - w.p_obstacle) <= 1e-9;
          }
          supporting = supporting || behind;
        }
        EXPECT_TRUE(supporting) << "c does not point away from the witness voxel";
        ++witnesses_checked;
      }
    }
    compared += static_cast<int>(near.size());
  }
  EXPECT_GT(compared, 60);
  EXPECT_GT(witnesses_checked, 40);
  EXPECT_GT(plane_witnesses, 0) << "the random set should have obstacles between the links";
}

TEST(DistanceQuery, AnalyticPlaneOfVoxels) {
  // A layer of voxels z in [0, 0.01] over 1 m x 1 m; a horizontal capsule 0.3 above.
  std::vector<sg::VoxelKey> layer;
  for (int x = -50; x < 50; ++x)
    for (int y = -50; y < 50; ++y) layer.push_back({x, y, 0});
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, layer);
  EXPECT_EQ(voxels->cluster_count(), 1u);
  sg::DistanceQuery query(voxels, {});
  sg::ArmPose pose;
  pose.capsule_count = 1;
  pose.capsules[0] = {{Vec3(-0.2, 0.1, 0.3), Vec3(0.25, -0.1, 0.3)}, 0.04, sg::ArmPart::kForearm};
  sg::DistanceResult r;
  query.run(pose, {0.5, 8}, r);
  ASSERT_EQ(r.count, 1);
  EXPECT_NEAR(r.min_distance, 0.3 - 0.04 - 0.01, 1e-12);
  EXPECT_EQ(r.witnesses[0].part, sg::ArmPart::kForearm);
  EXPECT_NEAR(r.witnesses[0].p_obstacle.z(), 0.01, 1e-12);
  EXPECT_NEAR(r.witnesses[0].p_arm.z(), 0.26, 1e-12);
  // Tilted: the lower end decides.
  pose.capsules[0].axis = {Vec3(0.0, 0.0, 0.12), Vec3(0.2, 0.1, 0.4)};
  query.run(pose, {0.5, 8}, r);
  EXPECT_NEAR(r.min_distance, 0.12 - 0.04 - 0.01, 1e-12);
  // The arm plane above the layer, tilted: its lowest corner decides.
  pose.capsule_count = 0;
  pose.has_plane = true;
  pose.plane = {Vec3(0, 0, 0.2), Vec3(0.3, 0, 0.35), Vec3(0, 0.3, 0.25)};
  pose.plane_radius = 0.03;
  query.run(pose, {0.5, 8}, r);
  EXPECT_NEAR(r.min_distance, 0.2 - 0.03 - 0.01, 1e-12);
  EXPECT_EQ(r.witnesses[0].part, sg::ArmPart::kArmPlane);
}

// The witness band (DistanceOptions::witness_band_voxels) ----------------------------------------

// A staircase: the voxels whose centres lie within 0.6 voxel of the plane n . x = 0, over a
// 0.6 m square; n tilted against every axis of the grid.
const Vec3 kStairNormal = Vec3(0.3, -0.45, 1.0).normalized();
std::vector<sg::VoxelKey> staircase() {
  std::vector<sg::VoxelKey> keys;
  for (int x = -30; x < 30; ++x)
    for (int y = -30; y < 30; ++y)
      for (int z = -30; z < 30; ++z) {
        const sg::VoxelKey k{x, y, z};
        if (std::abs(kStairNormal.dot(centre_of(k))) < 0.6 * kRes) keys.push_back(k);
      }
  return keys;
}

// A capsule parallel to the plane, its axis h above it, centred at in-plane point (s, t) and
// turned by phi in the plane.
sg::ArmPose capsule_over_stairs(double s, double t, double phi, double h) {
  const Vec3 e1 = kStairNormal.cross(Vec3::UnitX()).normalized(), e2 = kStairNormal.cross(e1);
  const Vec3 centre = s * e1 + t * e2 + h * kStairNormal;
  const Vec3 axis = std::cos(phi) * e1 + std::sin(phi) * e2;
  sg::ArmPose pose;
  pose.capsule_count = 1;
  pose.capsules[0] = {{centre - 0.12 * axis, centre + 0.12 * axis}, 0.04, sg::ArmPart::kUpperArm};
  return pose;
}

double degrees_between(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

Vec3 witness_direction(const sg::Witness& w) { return (w.p_arm - w.p_obstacle).normalized(); }

TEST(DistanceQueryWitnessBand, DirectionFollowsTheSurfaceNotTheStaircase) {
  // Oracle: the plane's own normal. The nearest cube's pair tilts with the steps; the band's
  // mean does not. The distance is the same exact minimum with and without the band.
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, staircase());
  ASSERT_EQ(voxels->cluster_count(), 1u);
  sg::DistanceQuery query(voxels, {});
  sg::DistanceOptions raw{0.3, 8}, band{0.3, 8};
  band.witness_band_voxels = 2.0;
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(-0.15, 0.15), angle(0.0, M_PI), height(0.06, 0.12);
  double worst_raw = 0.0, worst_band = 0.0;
  for (int i = 0; i < 200; ++i) {
    const sg::ArmPose pose = capsule_over_stairs(u(gen), u(gen), angle(gen), height(gen));
    sg::DistanceResult r0, r2;
    query.run(pose, raw, r0);
    query.run(pose, band, r2);
    ASSERT_EQ(r0.count, 1);
    ASSERT_EQ(r2.count, 1);
    EXPECT_EQ(r0.min_distance, r2.min_distance) << "pose " << i;
    const sg::Witness& w = r2.witnesses[0];
    EXPECT_EQ(w.distance, r0.witnesses[0].distance);
    EXPECT_EQ(w.part, sg::ArmPart::kUpperArm);
    EXPECT_NEAR((w.p_arm - w.p_obstacle).norm(), w.distance, 1e-12);
    // The smoothed arm point stays on (or just inside) the capsule's surface.
    const double from_axis = point_segment(w.p_arm, pose.capsules[0].axis.a, pose.capsules[0].axis.b);
    EXPECT_LE(from_axis, 0.04 + 1e-9);
    EXPECT_GE(from_axis, 0.035);
    worst_raw = std::max(worst_raw, degrees_between(witness_direction(r0.witnesses[0]), kStairNormal));
    worst_band = std::max(worst_band, degrees_between(witness_direction(w), kStairNormal));
  }
  RecordProperty("worst_raw_deg", std::to_string(worst_raw));
  RecordProperty("worst_band_deg", std::to_string(worst_band));
  // Seen here: 9.0 deg for the nearest cube's pair, 0.3 deg for the band's.
  EXPECT_GT(worst_raw, 5.0);  // the staircase, as the nearest cube sees it
  EXPECT_LT(worst_band, 2.0);
}

TEST(DistanceQueryWitnessBand, MatchesTheWeightedMeanByBruteForce) {
  // Oracle: every voxel of the map against the capsule with FCL's distance and a dense search
  // along the axis for the arm point, weighed by hand; no broad phase, no pruning.
  auto keys = staircase();
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, keys);
  sg::DistanceQuery query(voxels, {});
  sg::DistanceOptions band{0.3, 8};
  band.witness_band_voxels = 2.0;
  const double b = 2.0 * kRes;
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-0.1, 0.1), angle(0.0, M_PI), height(0.06, 0.1);
  for (int i = 0; i < 12; ++i) {
    const sg::ArmPose pose = capsule_over_stairs(u(gen), u(gen), angle(gen), height(gen));
    const sg::Segment& axis = pose.capsules[0].axis;
    sg::DistanceResult r;
    query.run(pose, band, r);
    ASSERT_EQ(r.count, 1);
    double d_min = 1e9;
    std::vector<double> d(keys.size());
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const sg::Aabb c = cube_of(keys[k]);
      d[k] = oracle::box_capsule(c.lo, c.hi, axis.a, axis.b, 0.04);
      d_min = std::min(d_min, d[k]);
    }
    EXPECT_NEAR(r.min_distance, d_min, 1e-7) << "pose " << i;
    Vec3 direction = Vec3::Zero(), arm = Vec3::Zero();
    double weight = 0.0;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      if (d[k] >= d_min + b) continue;
      // The axis point nearest the cube, by a dense search; the cube point nearest it.
      const sg::Aabb c = cube_of(keys[k]);
      Vec3 best_p = axis.a, best_q = axis.a;
      double best = 1e9;
      for (int j = 0; j <= 4000; ++j) {
        const Vec3 p = axis.a + (j / 4000.0) * (axis.b - axis.a);
        const Vec3 q = p.cwiseMax(c.lo).cwiseMin(c.hi);
        if ((p - q).norm() < best) best = (p - q).norm(), best_p = p, best_q = q;
      }
      const Vec3 c_k = (best_p - best_q).normalized();
      const double w = 1.0 - (d[k] - d_min) / b;
      direction += w * c_k;
      arm += w * (best_p - 0.04 * c_k);
      weight += w;
    }
    const sg::Witness& w = r.witnesses[0];
    EXPECT_LT(degrees_between(witness_direction(w), direction), 0.5) << "pose " << i;
    EXPECT_LT((w.p_arm - arm / weight).norm(), 2e-3) << "pose " << i;
  }
}

TEST(DistanceQueryWitnessBand, DirectionMovesSmoothlyAsTheArmSlides) {
  // The capsule slides 6 cm along the staircase in 0.2 mm steps: the nearest cube changes many
  // times and its pair jumps; the band's direction barely turns (oracle: the plane is flat).
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, staircase());
  sg::DistanceQuery query(voxels, {});
  sg::DistanceOptions raw{0.3, 8}, band{0.3, 8};
  band.witness_band_voxels = 2.0;
  Vec3 last_raw = Vec3::Zero(), last_band = Vec3::Zero();
  double jump_raw = 0.0, jump_band = 0.0;
  for (int i = 0; i <= 300; ++i) {
    const sg::ArmPose pose = capsule_over_stairs(-0.03 + 0.0002 * i, 0.01, 0.4, 0.08);
    sg::DistanceResult r0, r2;
    query.run(pose, raw, r0);
    query.run(pose, band, r2);
    const Vec3 c0 = witness_direction(r0.witnesses[0]), c2 = witness_direction(r2.witnesses[0]);
    if (i > 0) {
      jump_raw = std::max(jump_raw, degrees_between(c0, last_raw));
      jump_band = std::max(jump_band, degrees_between(c2, last_band));
    }
    last_raw = c0;
    last_band = c2;
  }
  RecordProperty("largest_step_raw_deg", std::to_string(jump_raw));
  RecordProperty("largest_step_band_deg", std::to_string(jump_band));
  // Seen here: 9.5 deg in one step for the nearest cube's pair, 0.007 deg for the band's.
  EXPECT_GT(jump_raw, 5.0);
  EXPECT_LT(jump_band, 0.5);
}

TEST(DistanceQuery, AnalyticBoxOfVoxels) {
  // A solid box [0, 0.1] x [0, 0.2] x [0, 0.05] of voxels; the capsule's end 0.1 beyond a corner.
  std::vector<sg::VoxelKey> box;
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 20; ++y)
      for (int z = 0; z < 5; ++z) box.push_back({x, y, z});
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, box);
  sg::DistanceQuery query(voxels, {});
  sg::ArmPose pose;
  pose.capsule_count = 1;
  const Vec3 corner(0.1, 0.2, 0.05);
  const Vec3 out = Vec3(1, 2, 2).normalized();
  pose.capsules[0] = {{corner + 0.15 * out, corner + 0.6 * out}, 0.05, sg::ArmPart::kUpperArm};
  sg::DistanceResult r;
  query.run(pose, {0.5, 8}, r);
  ASSERT_EQ(r.count, 1);
  EXPECT_NEAR(r.min_distance, 0.10, 1e-12);
  EXPECT_NEAR((r.witnesses[0].p_obstacle - corner).norm(), 0.0, 1e-12);
  // Face distance: capsule parallel to the +x face at 0.07.
  pose.capsules[0].axis = {Vec3(0.17, 0.05, 0.02), Vec3(0.17, 0.15, 0.03)};
  query.run(pose, {0.5, 8}, r);
  EXPECT_NEAR(r.min_distance, 0.07 - 0.05, 1e-12);
  // Inside the box: distance 0, and the pair still points out of the obstacle's centre side.
  pose.capsules[0].axis = {Vec3(0.05, 0.1, 0.025), Vec3(0.05, 0.1, 0.3)};
  query.run(pose, {0.5, 8}, r);
  EXPECT_EQ(r.min_distance, 0.0);
}

TEST(DistanceQuery, VoxelSphereNeverOverstatesAndStaysWithinADiagonal) {
  // Every voxel whose cube meets a sphere of radius 0.08: the union covers the true sphere.
  const Vec3 c(0.013, -0.021, 0.4);
  const double R = 0.08;
  std::vector<sg::VoxelKey> ball;
  for (int x = -12; x <= 12; ++x)
    for (int y = -12; y <= 12; ++y)
      for (int z = 20; z <= 60; ++z) {
        const sg::VoxelKey k{x, y, z};
        const sg::Aabb b = cube_of(k);
        if ((c - c.cwiseMax(b.lo).cwiseMin(b.hi)).norm() <= R) ball.push_back(k);
      }
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, ball);
  sg::KnownObstacle sphere;
  sphere.shape = sg::KnownObstacle::Shape::kSphere;
  sphere.id = 5;
  sphere.radius = R;
  sphere.X_BO.translation() = c;
  sg::DistanceQuery voxel_query(voxels, {});
  sg::DistanceQuery sphere_query(nullptr, {sphere});
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 200; ++i) {
    sg::ArmPose pose;
    pose.capsule_count = 1;
    const Vec3 dir = Vec3(u(gen), u(gen), u(gen)).normalized();
    const Vec3 a = c + (R + 0.04 + 0.1 * (u(gen) + 1.0)) * dir;
    const Vec3 along = dir.cross(Vec3(u(gen), u(gen), u(gen))).normalized();
    pose.capsules[0] = {{a, a + 0.2 * along}, 0.04, sg::ArmPart::kForearm};
    const double exact = point_segment(c, a, a + 0.2 * along) - R - 0.04;
    sg::DistanceResult rv, rs;
    voxel_query.run(pose, {0.5, 8}, rv);
    sphere_query.run(pose, {0.5, 8}, rs);
    ASSERT_NEAR(rs.min_distance, exact, 1e-12);
    ASSERT_EQ(rs.witnesses[0].obstacle_id, 5u);
    ASSERT_LE(rv.min_distance, exact + 1e-12) << "the voxel map overstated the distance";
    ASSERT_GE(rv.min_distance, exact - std::sqrt(3.0) * kRes) << "more than one voxel diagonal below";
  }
}

TEST(DistanceQuery, KnownPrimitivesMatchFcl) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 300; ++i) {
    sg::KnownObstacle box;
    box.shape = sg::KnownObstacle::Shape::kBox;
    box.id = 9;
    box.half_size = Vec3(0.05 + 0.04 * u(gen), 0.2, 0.005);
    box.X_BO.linear() = Eigen::Quaterniond(u(gen), u(gen), u(gen), u(gen)).normalized().toRotationMatrix();
    box.X_BO.translation() = 0.3 * Vec3(u(gen), u(gen), u(gen));
    sg::DistanceQuery query(nullptr, {box});
    sg::ArmPose pose;
    pose.capsule_count = 1;
    const Vec3 a = 0.5 * Vec3(u(gen), u(gen), u(gen)), b = 0.5 * Vec3(u(gen), u(gen), u(gen));
    pose.capsules[0] = {{a, b}, 0.03, sg::ArmPart::kUpperArm};
    pose.has_plane = true;
    pose.plane = {a, b, 0.5 * Vec3(u(gen), u(gen), u(gen))};
    pose.plane_radius = 0.02;
    sg::DistanceResult r;
    query.run(pose, {10.0, 8}, r);
    const fcl::Boxd fbox(2 * box.half_size);
    fcl::Transform3d tb(box.X_BO.matrix());
    const double length = (b - a).norm();
    fcl::Transform3d tc = fcl::Transform3d::Identity();
    tc.translation() = 0.5 * (a + b);
    tc.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), (b - a) / length).toRotationMatrix();
    const double d_capsule = oracle::fcl_distance(fbox, tb, fcl::Capsuled(0.03, length), tc);
    // The triangle in the box's frame, against the axis-aligned box there.
    const Eigen::Isometry3d X_OB = box.X_BO.inverse();
    const double d_plane = std::max(0.0, oracle::triangle_box_minkowski(-box.half_size, box.half_size, X_OB * pose.plane.a,
                                                                        X_OB * pose.plane.b, X_OB * pose.plane.c) - 0.02);
    ASSERT_NEAR(r.min_distance, std::min(d_capsule, d_plane), 2e-6) << "case " << i;
  }
}

TEST(DistanceQuery, KnownPlaneAndCapsuleAnalytic) {
  sg::KnownObstacle floor;
  floor.shape = sg::KnownObstacle::Shape::kPlane;
  floor.id = 1;
  floor.X_BO.translation() = Vec3(0, 0, -0.9);
  sg::KnownObstacle pole;
  pole.shape = sg::KnownObstacle::Shape::kCapsule;
  pole.id = 2;
  pole.radius = 0.05;
  pole.length = 1.0;
  pole.X_BO.translation() = Vec3(0.5, 0, -0.5);  // vertical, along z
  sg::DistanceQuery query(nullptr, {floor, pole});
  sg::ArmPose pose;
  pose.capsule_count = 1;
  pose.capsules[0] = {{Vec3(0.2, 0, -0.4), Vec3(0.2, 0, -0.7)}, 0.04, sg::ArmPart::kForearm};
  sg::DistanceResult r;
  query.run(pose, {1.0, 8}, r);
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.witnesses[0].obstacle_id, 1u);  // floor: 0.2 - 0.04
  EXPECT_NEAR(r.witnesses[0].distance, 0.16, 1e-12);
  EXPECT_EQ(r.witnesses[1].obstacle_id, 2u);  // pole: 0.3 - 0.05 - 0.04
  EXPECT_NEAR(r.witnesses[1].distance, 0.21, 1e-12);
  EXPECT_NEAR(r.witnesses[1].p_obstacle.x(), 0.45, 1e-12);
  // Through the floor: distance 0 and the pair points up, out of the floor.
  pose.capsules[0].axis.b = Vec3(0.2, 0, -1.0);
  query.run(pose, {1.0, 8}, r);
  EXPECT_EQ(r.witnesses[0].distance, 0.0);
  EXPECT_GT((r.witnesses[0].p_arm - r.witnesses[0].p_obstacle).z(), 0.0);
}

TEST(DistanceQuery, OneWitnessPerObstacleNearestFirstAtMostK) {
  // Twelve single voxels along x, 3 voxels apart: twelve obstacles at growing distance.
  std::vector<sg::VoxelKey> dots;
  for (int i = 0; i < 12; ++i) dots.push_back({3 * i, 0, 10});
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, dots);
  ASSERT_EQ(voxels->cluster_count(), 12u);
  sg::DistanceQuery query(voxels, {});
  sg::ArmPose pose;
  pose.capsule_count = 1;
  pose.capsules[0] = {{Vec3(-0.1, 0.005, 0.105), Vec3(-0.1, 0.005, 0.105)}, 0.02, sg::ArmPart::kWrist};
  sg::DistanceResult r;
  query.run(pose, {1.0, 8}, r);
  ASSERT_EQ(r.count, 8);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(r.witnesses[i].distance, 0.1 + 0.03 * i - 0.02, 1e-12);
  query.run(pose, {0.15, 3}, r);  // range and K both cut
  EXPECT_EQ(r.count, 3);
  query.run(pose, {0.05, 8}, r);
  EXPECT_EQ(r.count, 0);
  EXPECT_EQ(r.min_distance, 0.05);
}

// Where two parts are exactly as near (the upper arm and the forearm, both nearest at the
// elbow), the one listed first takes the witness, whatever the number of candidate blocks (here
// well over std::sort's small-range threshold) and whichever part is listed first.
TEST(DistanceQuery, AnExactTieGoesToThePartListedFirst) {
  std::vector<sg::VoxelKey> sheet;  // x = 0.45 m, y in [-0.5, 0), z in [-0.25, 0.25)
  for (int y = -50; y < 0; ++y)
    for (int z = -25; z < 25; ++z) sheet.push_back({45, y, z});
  auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, sheet);
  sg::DistanceQuery query(voxels, {});
  const Vec3 s(0, 0, 0), e(0.3, 0, 0), w(0.3, 0.3, 0);  // a right angle at the elbow
  for (const bool upper_first : {true, false}) {
    sg::ArmPose pose;
    pose.capsule_count = 2;
    const sg::PosedCapsule upper{{s, e}, 0.04, sg::ArmPart::kUpperArm}, fore{{e, w}, 0.04, sg::ArmPart::kForearm};
    pose.capsules[0] = upper_first ? upper : fore;
    pose.capsules[1] = upper_first ? fore : upper;
    sg::DistanceResult r;
    sg::DistanceOptions options{0.3, 8};
    options.witness_band_voxels = 2.0;
    query.run(pose, options, r);
    ASSERT_EQ(r.count, 1);
    EXPECT_NEAR(r.witnesses[0].distance, 0.15 - 0.04, 1e-12);
    EXPECT_EQ(r.witnesses[0].part, upper_first ? sg::ArmPart::kUpperArm : sg::ArmPart::kForearm);
  }
}

// One query run along an arm path keeps block lists from run to run (DistanceQuery::kSlack); a
// fresh query per pose has none. Along paths of steps below and above kSlack, near obstacles and
// with the witness band on and off, the two answer the same, bit for bit; and the nearest is
// brute force's.
TEST(DistanceQuery, ARunAlongAPathAnswersAsAFreshQueryAtEachPose) {
  const sg::ArmGeometry geometry = sg::parse_arm_geometry(kGeometry, "test", model());
  sa::ArmData data(model());
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double d_max = 0.15;
  int runs = 0, near_runs = 0, oracle_checks = 0;
  for (int trial = 0; trial < 6; ++trial) {
    sa::Vector7 q;
    random_q(gen, q);
    sg::ArmPose pose = posed_at(geometry, data, q);
    const Vec3 around = (pose.plane.a + pose.plane.b + pose.plane.c) / 3.0;
    const std::vector<sg::VoxelKey> all = voxels_of(random_map(gen, around, 10));
    auto voxels = std::make_shared<const sg::VoxelObstacles>(kRes, all);
    sg::DistanceQuery reused(voxels, {});
    sa::Vector7 dq;
    for (int i = 0; i < 7; ++i) dq[i] = u(gen);
    // Joint steps of 0.5 to 20 mrad: link ends move some 0.2 to 8 mm a step.
    const double step = trial % 2 ? 0.0005 : 0.004 * (1 + trial);
    for (int k = 0; k < 120; ++k) {
      q += step * dq;
      if (k == 60) q += 0.3 * dq;  // and a jump
      pose = posed_at(geometry, data, q);
      sg::DistanceOptions options{d_max, 8};
      options.witness_band_voxels = (k / 20) % 2 ? 0.0 : 2.0;
      sg::DistanceResult a, b;
      reused.run(pose, options, a);
      sg::DistanceQuery fresh(voxels, {});
      fresh.run(pose, options, b);
      ++runs;
      near_runs += a.count > 0;
      ASSERT_EQ(a.min_distance, b.min_distance) << "trial " << trial << " step " << k;
      ASSERT_EQ(a.count, b.count) << "trial " << trial << " step " << k;
      for (int i = 0; i < a.count; ++i) {
        const sg::Witness &x = a.witnesses[i], &y = b.witnesses[i];
        ASSERT_EQ(x.distance, y.distance) << "trial " << trial << " step " << k << " witness " << i;
        ASSERT_EQ(x.part, y.part);
        ASSERT_EQ(x.obstacle_id, y.obstacle_id);
        ASSERT_TRUE(x.p_arm == y.p_arm && x.p_obstacle == y.p_obstacle)
            << "trial " << trial << " step " << k << " witness " << i;
      }
      if (k % 15 == 0) {  // the nearest, by brute force
        double truth = d_max;
        for (const Part& part : parts_of(pose))
          for (const sg::VoxelKey& key : all)
            if (rough_distance(part, key) < truth) truth = std::min(truth, oracle_distance(part, key));
        ASSERT_NEAR(a.min_distance, truth, 2e-6) << "trial " << trial << " step " << k;
        ++oracle_checks;
      }
    }
  }
  EXPECT_EQ(runs, 720);
  EXPECT_GT(near_runs, 400) << "most poses should have obstacles in range";
  EXPECT_EQ(oracle_checks, 48);
}

TEST(VoxelObstacles, ClusterReachJoinsOrSplitsAcrossAGap) {
  std::vector<sg::VoxelKey> two;  // two bars with a one-voxel gap between them
  for (int x = 0; x < 5; ++x) two.push_back({x, 0, 0});
  for (int x = 6; x < 11; ++x) two.push_back({x, 1, 1});
  EXPECT_EQ(sg::VoxelObstacles(kRes, two, {8, 2}).cluster_count(), 1u);
  EXPECT_EQ(sg::VoxelObstacles(kRes, two, {8, 1}).cluster_count(), 2u);
  two.push_back({5, 1, 0});  // diagonal contact joins them in the 26-neighbourhood
  EXPECT_EQ(sg::VoxelObstacles(kRes, two, {8, 1}).cluster_count(), 1u);
  // Negative keys and duplicates.
  const std::vector<sg::VoxelKey> neg{{-1, -1, -1}, {-1, -1, -1}, {-2, -1, -1}, {-9, 0, 0}};
  const sg::VoxelObstacles v(kRes, neg, {8, 1});
  EXPECT_EQ(v.voxel_count(), 3u);
  EXPECT_EQ(v.cluster_count(), 2u);
  EXPECT_THROW(sg::VoxelObstacles(0.0, neg), std::invalid_argument);
  EXPECT_THROW(sg::VoxelObstacles(kRes, neg, {6, 1}), std::invalid_argument);
}

// A known fixture stays where the scene puts it: one with a motion is refused, with its place.
TEST(KnownObstacles, AMovingObstacleIsRefusedWithItsPlace) {
  const auto s = selfmotion::scene::load_scene_string(
      "obstacles:\n"
      "  - {name: wall, type: box, size: [1, 1, 0.1]}\n"
      "  - {name: ball, type: sphere, radius: 0.1, motion: {appear_s: 2}}\n",
      "moving.yaml");
  try {
    selfmotion::geometry::known_obstacles(s);
    FAIL() << "a moving known obstacle was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("moving.yaml:3:5: obstacle 'ball' has a motion"), std::string::npos) << e.what();
  }
  const auto fixed = selfmotion::scene::load_scene_string("obstacles:\n  - {name: wall, type: box, size: [1, 1, 0.1]}\n");
  EXPECT_EQ(selfmotion::geometry::known_obstacles(fixed).size(), 1u);
}
