// The viewer's map without a tree (components/viewer/map_voxels.hpp), against OctoMap itself:
// every leaf read from the stream equals a leaf of the OcTree that OctoMap's readBinary builds
// from the same bytes (pruned trees of occupied and free blocks, the empty tree); a full map's
// occupied voxels, and those after a run of incremental updates, equal the distance monitor's
// OcTree-based MapState fed the same messages; a broken stream is refused with its place.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <random>
#include <sstream>
#include <tuple>
#include <vector>

#include "map_codec.hpp"
#include "map_state.hpp"
#include "map_voxels.hpp"

namespace selfmotion::viewer {
namespace {

using Leaf = std::tuple<int, int, int, int, bool>;  // min x, y, z, edge, occupied

// Blocks of voxels, some solid (they prune to coarse leaves), free and occupied, at random.
octomap::OcTree random_tree(std::uint64_t seed, double resolution) {
  std::mt19937_64 gen(seed);
  octomap::OcTree tree(resolution);
  std::uniform_int_distribution<int> at(-60, 60), edge_pow(0, 3), coin(0, 1);
  for (int b = 0; b < 40; ++b) {
    const int n = 1 << edge_pow(gen);
    const int x0 = at(gen) / n * n, y0 = at(gen) / n * n, z0 = at(gen) / n * n;
    const bool occupied = coin(gen);
    const bool solid = coin(gen);
    for (int dz = 0; dz < n; ++dz)
      for (int dy = 0; dy < n; ++dy)
        for (int dx = 0; dx < n; ++dx) {
          if (!solid && (dx + dy + dz) % 3 != 0) continue;
          const octomap::OcTreeKey k(static_cast<octomap::key_type>(32768 + x0 + dx), static_cast<octomap::key_type>(32768 + y0 + dy),
                                     static_cast<octomap::key_type>(32768 + z0 + dz));
          tree.setNodeValue(k, occupied ? tree.getClampingThresMaxLog() : tree.getClampingThresMinLog(), true);
        }
  }
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

std::vector<std::uint8_t> bytes_of(const octomap::OcTree& tree) {
  std::ostringstream s(std::ios::binary);
  tree.writeBinaryConst(s);
  const std::string b = s.str();
  return {b.begin(), b.end()};
}

msg::MapUpdate update_of(std::vector<std::uint8_t>& bytes, double resolution, bool full, std::uint64_t cycle = 1) {
  msg::MapUpdate m{};
  m.stamp.cycle = cycle;
  m.resolution = resolution;
  m.full = full;
  m.octree._buffer = bytes.data();
  m.octree._length = static_cast<std::uint32_t>(bytes.size());
  return m;
}

std::vector<std::tuple<int, int, int>> sorted(const std::vector<geometry::VoxelKey>& keys) {
  std::vector<std::tuple<int, int, int>> out;
  for (const auto& k : keys) out.emplace_back(k.x, k.y, k.z);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::tuple<int, int, int>> monitor_voxels(const perception::MapState& state) {
  std::vector<geometry::VoxelKey> keys;
  perception::occupied_voxels(*state.tree(), keys);
  return sorted(keys);
}

std::vector<std::tuple<int, int, int>> viewer_voxels(const MapVoxels& map) {
  std::vector<geometry::VoxelKey> keys;
  map.keys(keys);
  return sorted(keys);
}

TEST(MapVoxels, EveryLeafOfTheStreamIsALeafOfOctomapsOwnReading) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const octomap::OcTree tree = random_tree(seed, 0.05);
    std::vector<std::uint8_t> bytes = bytes_of(tree);
    // The oracle: OctoMap reads the same bytes into a tree.
    std::istringstream in(std::string(bytes.begin(), bytes.end()), std::ios::binary);
    std::unique_ptr<octomap::OcTree> theirs(new octomap::OcTree(0.05));
    ASSERT_TRUE(theirs->readBinary(in));
    std::vector<Leaf> expected;
    int coarse = 0;
    for (auto it = theirs->begin_leafs(); it != theirs->end_leafs(); ++it) {
      const octomap::OcTreeKey k = it.getIndexKey();
      const int edge = 1 << (16 - it.getDepth());
      coarse += edge > 1;
      expected.emplace_back(int(k[0]) - 32768, int(k[1]) - 32768, int(k[2]) - 32768, edge, theirs->isNodeOccupied(*it));
    }
    double resolution = 0;
    std::vector<LeafCube> cubes;
    ASSERT_TRUE(read_leaf_cubes(bytes.data(), bytes.size(), resolution, cubes).ok());
    EXPECT_DOUBLE_EQ(resolution, 0.05);
    std::vector<Leaf> ours;
    for (const LeafCube& c : cubes) ours.emplace_back(c.min.x, c.min.y, c.min.z, c.edge, c.occupied);
    std::sort(expected.begin(), expected.end());
    std::sort(ours.begin(), ours.end());
    EXPECT_GT(coarse, 10) << "seed " << seed << ": the tree should hold pruned leaves";
    ASSERT_EQ(ours.size(), expected.size()) << "seed " << seed;
    EXPECT_EQ(ours, expected) << "seed " << seed;
    // Without the free leaves: the occupied ones alone.
    ASSERT_TRUE(read_leaf_cubes(bytes.data(), bytes.size(), resolution, cubes, false).ok());
    std::vector<Leaf> occupied;
    for (const LeafCube& c : cubes) occupied.emplace_back(c.min.x, c.min.y, c.min.z, c.edge, c.occupied);
    std::sort(occupied.begin(), occupied.end());
    std::erase_if(expected, [](const Leaf& l) { return !std::get<4>(l); });
    EXPECT_EQ(occupied, expected) << "seed " << seed;
  }
}

TEST(MapVoxels, FullAndIncrementalMapsGiveTheDistanceMonitorsVoxels) {
  const double res = 0.02;
  octomap::OcTree tree = random_tree(11, res);
  std::vector<std::uint8_t> bytes;
  perception::encode_full(tree, bytes);
  perception::MapState monitor;
  MapVoxels viewer;
  msg::MapUpdate m = update_of(bytes, res, true);
  ASSERT_TRUE(monitor.apply(m).ok());
  ASSERT_TRUE(viewer.apply(m).ok());
  ASSERT_GT(viewer.size(), 100u);
  EXPECT_EQ(viewer_voxels(viewer), monitor_voxels(monitor));
  // Incremental updates: voxels change state (occupied <-> free), some whole blocks at once.
  std::mt19937_64 gen(12);
  std::uniform_int_distribution<int> at(-60, 60), coin(0, 1);
  for (int step = 0; step < 8; ++step) {
    std::vector<octomap::OcTreeKey> changed;
    for (int b = 0; b < 30; ++b) {
      const int n = coin(gen) ? 1 : 4;
      const int x0 = at(gen) / n * n, y0 = at(gen) / n * n, z0 = at(gen) / n * n;
      const bool occupied = coin(gen);
      for (int dz = 0; dz < n; ++dz)
        for (int dy = 0; dy < n; ++dy)
          for (int dx = 0; dx < n; ++dx) {
            const octomap::OcTreeKey k(static_cast<octomap::key_type>(32768 + x0 + dx), static_cast<octomap::key_type>(32768 + y0 + dy),
                                       static_cast<octomap::key_type>(32768 + z0 + dz));
            tree.setNodeValue(k, occupied ? tree.getClampingThresMaxLog() : tree.getClampingThresMinLog(), true);
            changed.push_back(k);
          }
    }
    tree.updateInnerOccupancy();
    perception::encode_changes(tree, changed, bytes);
    m = update_of(bytes, res, false, 2 + static_cast<std::uint64_t>(step));
    ASSERT_TRUE(monitor.apply(m).ok());
    ASSERT_TRUE(viewer.apply(m).ok());
    EXPECT_EQ(viewer_voxels(viewer), monitor_voxels(monitor)) << "after incremental update " << step;
  }
  // A free leaf larger than the whole set clears what it covers (the scan over the set).
  octomap::OcTree clear(res);
  const octomap::OcTreeKey corner(32768 - 64, 32768 - 64, 32768 - 64);
  for (int dz = 0; dz < 128; dz += 1)
    for (int dy = 0; dy < 128; ++dy)
      for (int dx = 0; dx < 128; ++dx)
        clear.setNodeValue(octomap::OcTreeKey(static_cast<octomap::key_type>(corner[0] + dx), static_cast<octomap::key_type>(corner[1] + dy),
                                              static_cast<octomap::key_type>(corner[2] + dz)),
                           clear.getClampingThresMinLog(), true);
  clear.updateInnerOccupancy();
  clear.prune();
  bytes = bytes_of(clear);
  m = update_of(bytes, res, false, 20);
  ASSERT_TRUE(monitor.apply(m).ok());
  ASSERT_TRUE(viewer.apply(m).ok());
  EXPECT_EQ(viewer_voxels(viewer), monitor_voxels(monitor));
  EXPECT_EQ(viewer.size(), 0u) << "every block lay within the cleared cube";
  // An empty full map empties the set.
  octomap::OcTree empty(res);
  bytes = bytes_of(empty);
  m = update_of(bytes, res, true, 21);
  ASSERT_TRUE(viewer.apply(m).ok());
  EXPECT_EQ(viewer.size(), 0u);
}

TEST(MapVoxels, ABrokenStreamIsRefusedWithItsPlaceAndTheMapKept) {
  const double res = 0.05;
  const octomap::OcTree tree = random_tree(3, res);
  std::vector<std::uint8_t> good = bytes_of(tree);
  MapVoxels viewer;
  msg::MapUpdate m = update_of(good, res, true);
  ASSERT_TRUE(viewer.apply(m).ok());
  const auto before = viewer_voxels(viewer);
  const auto refused = [&](std::vector<std::uint8_t> bytes, double resolution, const std::string& says) {
    msg::MapUpdate b = update_of(bytes, resolution, true, 7);
    const Status s = viewer.apply(b);
    EXPECT_FALSE(s.ok()) << says;
    EXPECT_NE(s.reason().find(says), std::string::npos) << s.reason();
    EXPECT_NE(s.reason().find("map 7"), std::string::npos) << s.reason();
    EXPECT_EQ(viewer_voxels(viewer), before) << "a refused update changed the map";
  };
  refused(std::vector<std::uint8_t>(good.begin(), good.end() - 3), res, "ends early at byte");
  std::vector<std::uint8_t> longer = good;
  longer.push_back(0);
  refused(longer, res, "1 byte(s) after the tree");
  refused({'n', 'o', '\n'}, res, "expected an OctoMap binary stream");
  std::string text(good.begin(), good.end());
  text.replace(text.find("id OcTree"), 9, "id ColorT");
  refused({text.begin(), text.end()}, res, "expected an OcTree binary stream, got id 'ColorT'");
  refused(good, 0.02, "to be the message's");
  // A stream of nested inner nodes deeper than the tree's 16 levels.
  std::string deep = "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.05\ndata\n";
  for (int i = 0; i < 17; ++i) deep += std::string("\x03\x00", 2);
  refused({deep.begin(), deep.end()}, res, "below the finest depth");
}

TEST(MapVoxels, AnOccupiedLeafBeyondTheLimitIsNotExpanded) {
  const double res = 0.05;
  octomap::OcTree tree(res);
  for (int dz = 0; dz < 16; ++dz)
    for (int dy = 0; dy < 16; ++dy)
      for (int dx = 0; dx < 16; ++dx)
        tree.setNodeValue(octomap::OcTreeKey(static_cast<octomap::key_type>(32768 + dx), static_cast<octomap::key_type>(32768 + dy),
                                             static_cast<octomap::key_type>(32768 + dz)),
                          tree.getClampingThresMaxLog(), true);
  tree.updateInnerOccupancy();
  tree.prune();  // one occupied leaf of 16^3 voxels
  std::vector<std::uint8_t> bytes = bytes_of(tree);
  msg::MapUpdate m = update_of(bytes, res, true);
  MapVoxels roomy(5000), tight(1000);
  ASSERT_TRUE(roomy.apply(m).ok());
  EXPECT_EQ(roomy.size(), 4096u);
  EXPECT_FALSE(roomy.truncated());
  ASSERT_TRUE(tight.apply(m).ok());
  EXPECT_EQ(tight.size(), 0u);
  EXPECT_TRUE(tight.truncated());
}

}  // namespace
}  // namespace selfmotion::viewer
