// ScanInserter against OctoMap's own discretised insertPointCloud on the same clouds (same
// leaves, same log-odds), its change tracking against a before/after comparison of the trees,
// and the rays of "no hit" points.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <utility>
#include <vector>
#include <random>

#include "map_codec.hpp"
#include "map_state.hpp"
#include "scan_inserter.hpp"

#include <sstream>

#include <Eigen/Geometry>

namespace sp = selfmotion::perception;

namespace {

void configure(octomap::OcTree& t) {
  t.setProbHit(0.7);
  t.setProbMiss(0.35);
  t.setClampingThresMin(0.12);
  t.setClampingThresMax(0.8);
}

// Log-odds of every finest voxel either tree knows (NaN: unknown).
std::map<std::uint64_t, float> voxels_of(const octomap::OcTree& t) {
  std::map<std::uint64_t, float> out;
  for (auto it = t.begin_leafs(); it != t.end_leafs(); ++it) {
    const octomap::OcTreeKey k0 = it.getIndexKey();
    const int m = 1 << (t.getTreeDepth() - it.getDepth());
    for (int dz = 0; dz < m; ++dz)
      for (int dy = 0; dy < m; ++dy)
        for (int dx = 0; dx < m; ++dx)
          out[sp::pack_octree_key(octomap::OcTreeKey(k0[0] + dx, k0[1] + dy, k0[2] + dz))] = it->getLogOdds();
  }
  return out;
}

// Points on a few boxes and a back wall seen from `origin`, plus far points and NaNs.
std::vector<Eigen::Vector3f> scene_cloud(std::mt19937_64& gen, const Eigen::Vector3f& origin, int n) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    const float kind = u(gen);
    Eigen::Vector3f p;
    if (kind < -0.6f) p = Eigen::Vector3f(1.2f, 0.8f * u(gen), 0.6f * u(gen));                      // wall
    else if (kind < 0.2f) p = Eigen::Vector3f(0.6f + 0.02f * u(gen), 0.2f * u(gen), 0.2f * u(gen));  // box face
    else if (kind < 0.9f) p = Eigen::Vector3f(0.4f + 0.1f * u(gen), -0.4f + 0.1f * u(gen), 0.1f * u(gen));
    else p = origin + 4.0f * Eigen::Vector3f(1.0f, u(gen), u(gen));  // beyond max_range
    pts.push_back(p);
  }
  pts.push_back(Eigen::Vector3f(NAN, 0, 0));
  return pts;
}

}  // namespace

TEST(ScanInserter, SameMapAsOctomapsDiscretisedInsertion) {
  std::mt19937_64 gen(3);
  octomap::OcTree ref(0.02), ours(0.02);
  configure(ref);
  configure(ours);
  sp::ScanInserter inserter;
  const Eigen::Vector3f origins[] = {{0, 0, 0}, {0.05f, 0.3f, 0.1f}, {-0.1f, -0.2f, 0.05f}, {0, 0, 0}, {0.02f, 0.01f, 0}};
  for (const Eigen::Vector3f& o : origins) {
    const std::vector<Eigen::Vector3f> cloud = scene_cloud(gen, o, 20000);
    octomap::Pointcloud pc;  // OctoMap turns a NaN into an arbitrary key: it gets only the finite points
    for (const auto& p : cloud)
      if (p.allFinite()) pc.push_back(p.x(), p.y(), p.z());
    ref.insertPointCloud(pc, octomap::point3d(o.x(), o.y(), o.z()), 2.0, false, true);
    const sp::InsertStats s = inserter.insert(ours, o.cast<double>(), cloud, {}, 2.0);
    EXPECT_EQ(s.points, cloud.size() - 1);
    EXPECT_GT(s.missed_voxels, 10000u);
  }
  const auto a = voxels_of(ref), b = voxels_of(ours);
  ASSERT_EQ(a.size(), b.size());
  std::size_t occupied = 0;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    ASSERT_NE(it, b.end());
    ASSERT_NEAR(it->second, v, 1e-5);
    occupied += v > 0;
  }
  EXPECT_GT(occupied, 1000u);
  // Inner nodes are the maximum of their children, and collapsible nodes are pruned.
  EXPECT_NEAR(ours.getRoot()->getLogOdds(), ref.getRoot()->getLogOdds(), 1e-5);
  EXPECT_EQ(ours.size(), ref.size());
}

TEST(ScanInserter, ReportsExactlyTheVoxelsWhoseStateChanged) {
  std::mt19937_64 gen(4);
  octomap::OcTree tree(0.02);
  configure(tree);
  sp::ScanInserter inserter;
  inserter.track_changes(true);
  std::vector<octomap::OcTreeKey> changed;
  for (int round = 0; round < 4; ++round) {
    const auto before = voxels_of(tree);
    const Eigen::Vector3f o(0.1f * round, 0, 0);
    inserter.insert(tree, o.cast<double>(), scene_cloud(gen, o, 5000), {}, 2.0);
    inserter.take_changes(changed);
    const auto after = voxels_of(tree);
    auto state = [](const std::map<std::uint64_t, float>& m, std::uint64_t k) {
      const auto it = m.find(k);
      return it == m.end() ? -1 : int(it->second >= 0.0f);
    };
    std::set<std::uint64_t> expected;
    for (const auto& [k, v] : after)
      if (state(before, k) != state(after, k)) expected.insert(k);
    std::set<std::uint64_t> got;
    for (const auto& k : changed) got.insert(sp::pack_octree_key(k));
    EXPECT_EQ(got, expected) << "round " << round;
    EXPECT_FALSE(expected.empty());
  }
}

// The seen-through test against its rule evaluated by brute force before each scan: every
// occupied voxel of the tree (OctoMap's own leaves), its direction bin by the arc tangent
// (DirectionBins::reference_bin, not the table), and every ray of the scan. Sensors at five
// poses in turn (more than the inserter keeps projections for), a ball that moves between scans
// (voxels in and out of the occupied set) in front of a wall, rays without a return as well.
TEST(ScanInserter, SeenThroughClearsExactlyWhatItsRuleSays) {
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  octomap::OcTree tree(0.02);
  configure(tree);
  sp::ScanInserter inserter;
  const sp::DirectionBins bins(0.01);
  struct Pose {
    Eigen::Vector3f origin;
    Eigen::Matrix3f R_BS;  // the sensor's axes in the tree's frame, z along the optical axis
  };
  std::vector<Pose> poses;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3f look = Eigen::Vector3f(1.0f, 0.3f * u(gen), 0.2f * u(gen)).normalized();
    const Eigen::Vector3f side = look.cross(Eigen::Vector3f::UnitZ()).normalized();
    Eigen::Matrix3f R;
    R.col(0) = side;
    R.col(1) = look.cross(side);
    R.col(2) = look;
    poses.push_back({Eigen::Vector3f(0.0f, 0.1f * u(gen), 0.05f * u(gen)), R});
  }
  const int order[] = {0, 1, 0, 1, 2, 3, 4, 0, 1, 2, 0, 3, 4, 4, 1, 0, 2, 3};
  std::size_t cleared = 0;
  int scan = 0;
  for (const int which : order) {
    const Pose& pose = poses[static_cast<std::size_t>(which)];
    // The wall at x = 1, a ball that moves along y scan by scan, rays without a return.
    std::vector<Eigen::Vector3f> hits, clears;
    const Eigen::Vector3f ball(0.6f, -0.3f + 0.05f * static_cast<float>(scan), 0.0f);
    for (int i = 0; i < 3000; ++i) {
      const Eigen::Vector3f dir = (pose.R_BS * Eigen::Vector3f(0.4f * u(gen), 0.3f * u(gen), 1.0f)).normalized();
      const float t_ball = (ball - pose.origin).dot(dir);
      const Eigen::Vector3f closest = pose.origin + t_ball * dir;
      if ((closest - ball).norm() < 0.08f) hits.push_back(closest - 0.05f * dir);
      else if (i % 7 == 0) clears.push_back(pose.origin + 1.5f * dir);
      else hits.push_back(pose.origin + (1.0f - pose.origin.x()) / dir.x() * dir);
    }
    sp::SeenThrough st;
    st.R_SB = pose.R_BS.transpose();
    st.bin_rad = 0.01;
    st.margin = std::sqrt(3.0) * 0.02;
    st.clear_points = clears;
    st.cast_rays = false;
    // The rule: the nearest range per bin over every ray; an occupied voxel in a bin with a ray
    // is seen through when that nearest range is past its own by more than the margin.
    std::map<std::pair<int, int>, float> nearest;
    auto project = [&](const Eigen::Vector3f& p, std::pair<int, int>& bin, float& range) {
      const Eigen::Vector3f d = st.R_SB * (p - pose.origin);
      if (!(d.z() > 0.0f)) return false;
      const float tu = d.x() / d.z(), tv = d.y() / d.z();
      if (std::abs(tu) > sp::DirectionBins::kMaxTan || std::abs(tv) > sp::DirectionBins::kMaxTan) return false;
      bin = {bins.reference_bin(tu), bins.reference_bin(tv)};
      range = d.norm();
      return true;
    };
    for (const auto* points : {&hits, &clears})
      for (const Eigen::Vector3f& p : *points) {
        std::pair<int, int> bin;
        float range;
        if (!project(p, bin, range)) continue;
        const auto [it, added] = nearest.try_emplace(bin, range);
        if (!added) it->second = std::min(it->second, range);
      }
    std::size_t expected = 0;
    for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const octomap::OcTreeKey k0 = it.getIndexKey();
      const int m = 1 << (tree.getTreeDepth() - it.getDepth());
      for (int dz = 0; dz < m; ++dz)
        for (int dy = 0; dy < m; ++dy)
          for (int dx = 0; dx < m; ++dx) {
            const octomap::point3d c = tree.keyToCoord(octomap::OcTreeKey(k0[0] + dx, k0[1] + dy, k0[2] + dz));
            std::pair<int, int> bin;
            float range;
            if (!project(Eigen::Vector3f(c.x(), c.y(), c.z()), bin, range)) continue;
            const auto n = nearest.find(bin);
            if (n != nearest.end() && n->second > range + static_cast<float>(st.margin)) ++expected;
          }
    }
    const sp::InsertStats stats = inserter.insert(tree, pose.origin.cast<double>(), hits, {}, 0.0, &st);
    ASSERT_EQ(stats.seen_through, expected) << "scan " << scan << " from pose " << which;
    cleared += stats.seen_through;
    ++scan;
  }
  EXPECT_GT(cleared, 200u) << "the moving ball should leave voxels to see through";
}

TEST(ScanInserter, RayOnlyPointsClearButDoNotHit) {
  octomap::OcTree tree(0.01);
  configure(tree);
  sp::ScanInserter inserter;
  // A wall at x = 0.5 seen twice, then the same wall with every point marked "no hit".
  std::vector<Eigen::Vector3f> wall;
  for (int y = -10; y <= 10; ++y)
    for (int z = -10; z <= 10; ++z) wall.emplace_back(0.505f, 0.01f * y + 0.005f, 0.01f * z + 0.005f);
  inserter.insert(tree, Eigen::Vector3d::Zero(), wall, {}, 0.0);
  const octomap::OcTreeNode* hit = tree.search(0.505, 0.005, 0.005);
  ASSERT_TRUE(hit);
  EXPECT_TRUE(tree.isNodeOccupied(hit));
  const double after_hit = hit->getLogOdds();
  const std::vector<std::uint8_t> none(wall.size(), 0);
  inserter.insert(tree, Eigen::Vector3d::Zero(), wall, none, 0.0);
  EXPECT_FLOAT_EQ(tree.search(0.505, 0.005, 0.005)->getLogOdds(), after_hit);  // its own voxel untouched
  const octomap::OcTreeNode* before_wall = tree.search(0.3, 0.005, 0.005);
  ASSERT_TRUE(before_wall);
  EXPECT_NEAR(before_wall->getLogOdds(), 2 * tree.getProbMissLog(), 1e-6);  // crossed by both scans
}

TEST(ScanInserter, MortonCodesRoundTrip) {
  std::mt19937_64 gen(5);
  std::uniform_int_distribution<int> u(0, 65535);
  for (int i = 0; i < 1000; ++i) {
    const octomap::OcTreeKey k(u(gen), u(gen), u(gen));
    EXPECT_EQ(sp::morton_key(sp::morton_code(k)), k);
  }
  // OctoMap's child order: x is the lowest bit of each triple.
  EXPECT_EQ(sp::morton_code(octomap::OcTreeKey(1, 0, 0)), 1u);
  EXPECT_EQ(sp::morton_code(octomap::OcTreeKey(0, 1, 0)), 2u);
  EXPECT_EQ(sp::morton_code(octomap::OcTreeKey(0, 0, 1)), 4u);
}

TEST(MapCodec, FullMapsAreOctomapsOwnBytesAndReadBack) {
  std::mt19937_64 gen(6);
  octomap::OcTree tree(0.02);
  configure(tree);
  sp::ScanInserter inserter;
  inserter.insert(tree, Eigen::Vector3d::Zero(), scene_cloud(gen, Eigen::Vector3f::Zero(), 5000), {}, 2.0);
  std::vector<std::uint8_t> ours;
  sp::encode_full(tree, ours);
  std::ostringstream s(std::ios::binary);
  tree.writeBinaryConst(s);
  const std::string theirs = s.str();
  ASSERT_EQ(std::string(ours.begin(), ours.end()), theirs);
  selfmotion::msg::MapUpdate m{};
  m.resolution = 0.02;
  m.full = true;
  m.octree._buffer = ours.data();
  m.octree._length = static_cast<std::uint32_t>(ours.size());
  sp::MapState state;
  ASSERT_TRUE(state.apply(m).ok());
  EXPECT_EQ(state.tree()->size(), tree.size());
  std::size_t agree = 0, total = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it, ++total) {
    const octomap::OcTreeNode* n = state.tree()->search(it.getKey(), it.getDepth());
    agree += n && state.tree()->isNodeOccupied(n) == tree.isNodeOccupied(*it);
  }
  EXPECT_EQ(agree, total);
  // An empty tree, and bytes that are no map.
  octomap::OcTree empty(0.02);
  sp::encode_full(empty, ours);
  m.octree._buffer = ours.data();
  m.octree._length = static_cast<std::uint32_t>(ours.size());
  ASSERT_TRUE(state.apply(m).ok());
  EXPECT_EQ(state.tree()->size(), 0u);
  std::uint8_t junk[] = {'n', 'o', '\n'};
  m.octree._buffer = junk;
  m.octree._length = 3;
  EXPECT_FALSE(state.apply(m).ok());
}

// DirectionBins::bin() against its definition, reference_bin() (the arc tangent, in float): at
// one float in 127 of [-1.05, 1.05], and at every float within 300 of each step of the bins (found
// by bisection between samples), for a camera's bin (1.5 pixels), a coarse one and a fine one.
TEST(DirectionBins, BinIsTheArcTangentsBinAtEveryFloatSampled) {
  for (const double bin_rad : {0.01, 0.0371, 0.0008}) {  // 0.0008: bins too fine for the two-step table
    const sp::DirectionBins bins(bin_rad);
    long steps = 0;
    long mismatches = 0;
    auto check = [&](float t) {
      if (bins.bin(t) == bins.reference_bin(t)) return;
      if (++mismatches <= 5) ADD_FAILURE() << "bin_rad " << bin_rad << ", t = " << t << ": " << bins.bin(t) << " against " << bins.reference_bin(t);
    };
    auto around = [&](float s) {  // the 600 floats about s and about -s
      float a = s, b = -s;
      for (int k = 0; k < 300; ++k) a = std::nextafter(a, -2.0f), b = std::nextafter(b, 2.0f);
      for (int k = 0; k < 600; ++k, a = std::nextafter(a, 2.0f), b = std::nextafter(b, -2.0f)) check(a), check(b);
    };
    float previous = 0.0f;
    std::uint32_t last;
    const float end = 1.05f;
    std::memcpy(&last, &end, sizeof last);
    for (std::uint32_t bits = 0; bits <= last && mismatches == 0; bits += 127) {  // positive floats in order
      float t;
      std::memcpy(&t, &bits, sizeof t);
      check(t);
      check(-t);
      if (bins.reference_bin(t) != bins.reference_bin(previous)) {  // a step in (previous, t]
        float lo = previous, hi = t;
        while (std::nextafter(lo, 2.0f) < hi) {
          const float mid = lo + 0.5f * (hi - lo);
          if (mid <= lo || mid >= hi) break;
          (bins.reference_bin(mid) != bins.reference_bin(previous) ? hi : lo) = mid;
        }
        around(hi);
        ++steps;
      }
      previous = t;
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GE(steps, static_cast<long>(std::atan(1.05) / bin_rad) - 1);  // every step in [0, 1.05] was met
    // Past |t| = 1 bin() is reference_bin() by definition; the count covers +-89 deg.
    EXPECT_EQ(bins.count(), static_cast<int>(std::ceil(2.0 * std::atan(sp::DirectionBins::kMaxTan) / bin_rad)));
  }
}

TEST(DirectionBins, BinsTooFineToNumberAreRefused) {
  EXPECT_THROW(sp::DirectionBins(5e-5), std::invalid_argument);
  EXPECT_EQ(sp::DirectionBins(1e-4).count(), static_cast<int>(std::ceil(2.0 * std::atan(sp::DirectionBins::kMaxTan) / 1e-4)));
  EXPECT_LT(sp::DirectionBins(1e-4).count(), 1 << 16);
}

