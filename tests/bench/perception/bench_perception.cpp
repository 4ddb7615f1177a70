// Perception benchmarks, each against its baseline in the same run (issue 5):
//  1. fusion throughput: 100k points over a 1 m x 1 m plane 1 m from the sensor, five clouds,
//     ScanInserter against plain OcTree::insertPointCloud (and OctoMap's own lazy + discretised
//     variant), with the occupancy of the resulting maps compared voxel by voxel;
//  2. distance query of the whole arm (capsules and arm plane) against a map of >= 50k occupied
//     voxels at 1 cm (floor, the paper's panel, clutter): median, p99 and max over random poses,
//     against FCL 0.7's OcTree distance on the same map and poses;
//  3. the arm plane's exact test against one voxel (triangle_aabb_regular with the triangle's
//     frame computed once) against the general triangle_aabb, on voxels over the face and just
//     beyond an edge, the two answers compared bit for bit.
// Run: build/bin/bench_perception [--quick]
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "map_state.hpp"
#include "scan_inserter.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/distance_query.hpp"
#include "selfmotion/geometry/primitives.hpp"

namespace sg = selfmotion::geometry;
namespace sa = selfmotion::arm;
namespace sp = selfmotion::perception;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

void configure(octomap::OcTree& t) {
  t.setProbHit(0.7);
  t.setProbMiss(0.35);
  t.setClampingThresMin(0.12);
  t.setClampingThresMax(0.8);
}

// Per finest voxel: 0 unknown, 1 free, 2 occupied.
int state(const octomap::OcTree& t, const octomap::OcTreeKey& k) {
  const octomap::OcTreeNode* n = t.search(k);
  return n ? (t.isNodeOccupied(n) ? 2 : 1) : 0;
}

// Voxel-by-voxel agreement of two maps over the union of their leaves.
void report_agreement(const char* name, const octomap::OcTree& ref, const octomap::OcTree& ours) {
  std::size_t occ_ref = 0, occ_ours = 0, occ_both = 0, free_ref = 0, free_ours = 0, differ = 0, total = 0;
  auto visit = [&](const octomap::OcTree& a, bool a_is_ref, bool only_new) {
    for (auto it = a.begin_leafs(); it != a.end_leafs(); ++it) {
      const octomap::OcTreeKey k0 = it.getIndexKey();
      const int m = 1 << (a.getTreeDepth() - it.getDepth());
      for (int dz = 0; dz < m; ++dz)
        for (int dy = 0; dy < m; ++dy)
          for (int dx = 0; dx < m; ++dx) {
            const octomap::OcTreeKey k(k0[0] + dx, k0[1] + dy, k0[2] + dz);
            const int s_ref = state(ref, k), s_ours = state(ours, k);
            if (only_new && (a_is_ref ? s_ours : s_ref) != 0) continue;  // seen in the first pass
            ++total;
            differ += s_ref != s_ours;
            occ_ref += s_ref == 2;
            occ_ours += s_ours == 2;
            occ_both += s_ref == 2 && s_ours == 2;
            free_ref += s_ref == 1;
            free_ours += s_ours == 1;
          }
    }
  };
  visit(ref, true, false);
  visit(ours, false, true);
  std::printf("  against %s: occupied %zu / %zu (ours), %zu in both; free %zu / %zu; %zu of %zu voxels differ (%.2f%%)\n",
              name, occ_ref, occ_ours, occ_both, free_ref, free_ours, differ, total,
              100.0 * differ / std::max<std::size_t>(total, 1));
}

void bench_fusion(int clouds) {
  constexpr int kPoints = 100000;
  const double res = 0.01, max_range = 3.0;
  std::mt19937_64 gen(1);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::vector<std::vector<Eigen::Vector3f>> scans(static_cast<std::size_t>(clouds));
  for (auto& s : scans) {
    s.resize(kPoints);
    for (auto& p : s) p = Eigen::Vector3f(1.0f + noise(gen), u(gen), u(gen));
  }
  const Eigen::Vector3d origin(0, 0, 0);

  octomap::OcTree plain(res), octomap_fast(res), ours(res);
  configure(plain);
  configure(octomap_fast);
  configure(ours);
  double t_plain = 0, t_octomap_fast = 0, t_ours = 0;
  for (const auto& s : scans) {
    octomap::Pointcloud pc;
    pc.reserve(s.size());
    for (const auto& p : s) pc.push_back(p.x(), p.y(), p.z());
    auto t0 = Clock::now();
    plain.insertPointCloud(pc, octomap::point3d(0, 0, 0), max_range);
    t_plain += seconds_since(t0);
    t0 = Clock::now();
    octomap_fast.insertPointCloud(pc, octomap::point3d(0, 0, 0), max_range, true, true);
    octomap_fast.updateInnerOccupancy();
    octomap_fast.prune();
    t_octomap_fast += seconds_since(t0);
  }
  sp::ScanInserter inserter;
  for (const auto& s : scans) {
    const auto t0 = Clock::now();
    inserter.insert(ours, origin, s, {}, max_range);  // prunes as it goes
    t_ours += seconds_since(t0);
  }
  const double n = double(kPoints) * clouds;
  std::printf("fusion: %d clouds x %d points over a 1 m plane at 1 m, resolution %.3f m\n", clouds, kPoints, res);
  std::printf("  plain OcTree::insertPointCloud        %8.3f M points/s  (%.1f ms per cloud)\n", n / t_plain * 1e-6,
              1e3 * t_plain / clouds);
  std::printf("  OctoMap lazy + discretize + prune     %8.3f M points/s  (%.1f ms per cloud)  %.1fx\n",
              n / t_octomap_fast * 1e-6, 1e3 * t_octomap_fast / clouds, t_plain / t_octomap_fast);
  std::printf("  ScanInserter (prunes as it goes)      %8.3f M points/s  (%.1f ms per cloud)  %.1fx\n",
              n / t_ours * 1e-6, 1e3 * t_ours / clouds, t_plain / t_ours);

  report_agreement("plain insertPointCloud", plain, ours);
  report_agreement("OctoMap's discretised insert", octomap_fast, ours);
}

// A 1 cm map: a 2.4 m x 2.4 m floor under the arm, the paper's panel, and boxes and balls.
std::shared_ptr<octomap::OcTree> benchmark_map(double res) {
  auto tree = std::make_shared<octomap::OcTree>(res);
  auto occupy = [&](const Eigen::Vector3d& p) { tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true, true); };
  for (double x = -1.2; x < 1.2; x += res)
    for (double y = -1.2; y < 1.2; y += res) occupy({x, y, -1.0});
  // The panel: 0.4 x 0.4 x 0.01 at (-0.1425, 0.2468, -0.2), normal (-0.5, 0.866, 0).
  const Eigen::Vector3d c(-0.1425, 0.2468, -0.2), n(-0.5, 0.866, 0), e1 = n.cross(Eigen::Vector3d::UnitZ()).normalized();
  for (double a = -0.2; a <= 0.2; a += 0.5 * res)
    for (double b = -0.2; b <= 0.2; b += 0.5 * res) occupy(c + a * e1 + b * Eigen::Vector3d::UnitZ());
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d centre(0.9 * u(gen), 0.9 * u(gen), -0.55 + 0.4 * u(gen));
    if (centre.head<2>().norm() < 0.35) continue;  // keep the arm's column clear
    const double r = 0.05 + 0.04 * u(gen);
    for (double th = 0; th < M_PI; th += res / r)
      for (double ph = 0; ph < 2 * M_PI; ph += res / r)
        occupy(centre + r * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
  }
  tree->updateInnerOccupancy();
  return tree;
}

void bench_distance(int poses, int fcl_poses) {
  const double res = 0.01;
  const auto tree = benchmark_map(res);
  std::vector<sg::VoxelKey> keys;
  sp::occupied_voxels(*tree, keys);
  auto t0 = Clock::now();
  auto voxels = std::make_shared<const sg::VoxelObstacles>(res, keys);
  const double build_ms = 1e3 * seconds_since(t0);
  sg::DistanceQuery query(voxels, {});

  const sa::ArmModel model = sa::ArmModel::from_urdf_file(SELFMOTION_SOURCE_DIR "/configs/robots/hit_arm.urdf");
  const sg::ArmGeometry geometry = sg::parse_arm_geometry(R"(
capsules:
  - {name: base, from: base, to: S, radius: 0.04}
  - {name: upper_arm, from: S, to: E, radius: 0.04}
  - {name: forearm, from: E, to: W, radius: 0.04}
  - {name: wrist, from: W, to: tip, radius: 0.04}
)", "bench", model);
  sa::ArmData data(model);
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<sa::Vector7> qs(static_cast<std::size_t>(poses));
  qs[0] << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;  // the paper's start pose (deg)
  qs[0] *= M_PI / 180.0;
  for (std::size_t i = 1; i < qs.size(); ++i)
    for (int j = 0; j < 7; ++j) qs[i][j] = u(gen);

  std::vector<double> times, per_pose(qs.size(), 1e9);
  std::vector<double> ours_min(qs.size());
  std::size_t near = 0, narrow = 0;
  sg::DistanceResult result;
  sg::ArmPose pose;
  for (int rep = 0; rep < 3; ++rep)
    for (std::size_t i = 0; i < qs.size(); ++i) {
      sa::forward_kinematics(model, data, qs[i]);
      const auto t = Clock::now();
      sg::pose_arm(geometry, data, pose);
      query.run(pose, {0.2, 8}, result);
      times.push_back(1e6 * seconds_since(t));
      per_pose[i] = std::min(per_pose[i], times.back());
      ours_min[i] = result.min_distance;
      if (rep == 0) {
        near += result.count > 0;
        narrow += query.last_narrow_phase_count();
      }
    }
  std::printf("distance: %zu occupied voxels at %.2f m, %zu obstacles, %zu blocks (built in %.1f ms off the loop)\n",
              voxels->voxel_count(), res, voxels->cluster_count(), voxels->block_count(), build_ms);
  std::printf("  DistanceQuery, whole arm (4 capsules + arm plane), d_max 0.2 m, %d poses x 3:\n", poses);
  std::printf("    median %.1f us, p99 %.1f us, max %.1f us (slowest pose, best of its 3 runs: %.1f us);\n"
              "    %zu poses with an obstacle in range, %.1f exact voxel tests per query\n",
              percentile(times, 0.5), percentile(times, 0.99), percentile(times, 1.0), percentile(per_pose, 1.0), near,
              double(narrow) / poses);

  // FCL 0.7: the octree against each capsule and against the arm plane as a one-triangle mesh.
  auto fcl_tree = std::make_shared<fcl::OcTreed>(std::static_pointer_cast<const octomap::OcTree>(tree));
  fcl::CollisionObjectd map_object(fcl_tree);
  std::vector<double> fcl_times, errors;
  int fcl_above = 0;
  for (int i = 0; i < fcl_poses && i < poses; ++i) {
    sa::forward_kinematics(model, data, qs[static_cast<std::size_t>(i)]);
    sg::pose_arm(geometry, data, pose);
    const auto t = Clock::now();
    double best = 1e9;
    for (int c = 0; c < pose.capsule_count; ++c) {
      const auto& cap = pose.capsules[c];
      const double length = (cap.axis.b - cap.axis.a).norm();
      auto shape = std::make_shared<fcl::Capsuled>(cap.radius, length);
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.translation() = 0.5 * (cap.axis.a + cap.axis.b);
      tf.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (cap.axis.b - cap.axis.a) / length)
                        .toRotationMatrix();
      fcl::CollisionObjectd obj(shape, tf);
      fcl::DistanceRequestd req;
      fcl::DistanceResultd res_fcl;
      best = std::min(best, std::max(0.0, fcl::distance(&map_object, &obj, req, res_fcl)));
    }
    auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    mesh->beginModel(1, 3);
    mesh->addTriangle(pose.plane.a, pose.plane.b, pose.plane.c);
    mesh->endModel();
    fcl::CollisionObjectd tri(mesh);
    fcl::DistanceRequestd req;
    fcl::DistanceResultd res_fcl;
    best = std::min(best, std::max(0.0, fcl::distance(&map_object, &tri, req, res_fcl) - pose.plane_radius));
    fcl_times.push_back(1e6 * seconds_since(t));
    const double ours = ours_min[static_cast<std::size_t>(i)];
    if (ours < 0.2) {
      errors.push_back(best - ours);
      fcl_above += best > ours + 1e-6;
    }
  }
  std::printf("  FCL 0.7 OcTree distance, same map, whole arm, first %zu poses:\n", fcl_times.size());
  std::printf("    median %.0f us, p99 %.0f us, max %.0f us  (%.0fx the DistanceQuery median)\n", percentile(fcl_times, 0.5),
              percentile(fcl_times, 0.99), percentile(fcl_times, 1.0), percentile(fcl_times, 0.5) / percentile(times, 0.5));
  if (!errors.empty())
    std::printf("    FCL minus ours where ours < 0.2 m: median %.2f mm, max %.2f mm, min %.2f mm; FCL larger in %d of %zu\n",
                1e3 * percentile(errors, 0.5), 1e3 * percentile(errors, 1.0), 1e3 * percentile(errors, 0.0), fcl_above,
                errors.size());
}

void bench_triangle_box(int repeats) {
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const sg::Triangle t{sg::Vec3(0, 0, 0), sg::Vec3(0.3, 0.05, -0.1), sg::Vec3(0.25, 0.3, 0.05)};  // an arm plane's size
  const sg::TriangleFrame frame = sg::triangle_frame(t);
  const sg::Vec3 out = (t.b - t.a).cross((t.b - t.a).cross(t.c - t.a)).normalized();  // beyond edge ab
  std::printf("triangle-box test, 5 mm voxels, the arm plane's exact test against the general one:\n");
  for (const bool beyond : {false, true}) {
    std::vector<sg::Aabb> boxes;
    for (int i = 0; i < 1000; ++i) {
      const sg::Vec3 jitter(0.01 * u(gen), 0.01 * u(gen), 0.01 * u(gen));
      const sg::Vec3 near = beyond ? sg::Vec3(0.5 * (t.a + t.b) + (0.045 + 0.015 * u(gen)) * out + jitter)
                                   : sg::Vec3((t.a + t.b + t.c) / 3.0 + (0.045 + 0.015 * u(gen)) * frame.normal + 2.0 * jitter);
      const sg::Vec3 c = (near / 0.005).array().round().matrix() * 0.005;
      boxes.push_back({c - sg::Vec3::Constant(0.0025), c + sg::Vec3::Constant(0.0025)});
    }
    double sum_general = 0, sum_regular = 0;
    int differ = 0;
    auto t0 = Clock::now();
    for (int r = 0; r < repeats; ++r)
      for (const auto& b : boxes) sum_general += sg::triangle_aabb(t, b).distance;
    const double general_ns = 1e9 * seconds_since(t0) / (repeats * boxes.size());
    t0 = Clock::now();
    for (int r = 0; r < repeats; ++r)
      for (const auto& b : boxes) sum_regular += sg::triangle_aabb_regular(t, frame, b).distance;
    const double regular_ns = 1e9 * seconds_since(t0) / (repeats * boxes.size());
    for (const auto& b : boxes) {
      const sg::ClosestPair g = sg::triangle_aabb(t, b), r = sg::triangle_aabb_regular(t, frame, b);
      differ += !(g.distance == r.distance && g.p == r.p && g.q == r.q);
    }
    std::printf("  voxels %s: general %.0f ns, regular with frame %.0f ns (%.1fx); answers differing: %d of %zu%s\n",
                beyond ? "beyond an edge" : "over the face ", general_ns, regular_ns, general_ns / regular_ns, differ,
                boxes.size(), sum_general == sum_regular ? "" : " (sums differ)");
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  bench_fusion(quick ? 2 : 5);
  bench_distance(quick ? 200 : 2000, quick ? 10 : 60);
  bench_triangle_box(quick ? 200 : 2000);
  return 0;
}
