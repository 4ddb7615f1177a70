// The fused map's stream read without a tree (selfmotion/geometry/occupied_map.hpp), against
// OctoMap itself: every leaf read from the stream equals a leaf of the OcTree that OctoMap's
// readBinary builds from the same bytes (pruned random trees of occupied and free blocks); the
// occupied voxels after a full map and after each of a run of incremental updates (each a tree
// of the changed voxels, as octomap_fusion sends them) equal the sender's own tree's; a broken
// stream is refused with its place and the map kept.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "selfmotion/geometry/occupied_map.hpp"

namespace selfmotion::geometry {
namespace {

using Leaf = std::tuple<int, int, int, int, bool>;  // min x, y, z, edge, occupied
using Voxel = std::tuple<int, int, int>;

octomap::OcTreeKey key_at(int x, int y, int z) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(32768 + x), static_cast<octomap::key_type>(32768 + y),
                            static_cast<octomap::key_type>(32768 + z));
}

void set(octomap::OcTree& tree, const octomap::OcTreeKey& k, bool occupied) {
  tree.setNodeValue(k, occupied ? tree.getClampingThresMaxLog() : tree.getClampingThresMinLog(), true);
}

// An n^3 block at (x0, y0, z0) set in the sender's tree and in the update being built.
void set_block(octomap::OcTree& sender, octomap::OcTree& delta, int x0, int y0, int z0, int n, bool occupied) {
  for (int dz = 0; dz < n; ++dz)
    for (int dy = 0; dy < n; ++dy)
      for (int dx = 0; dx < n; ++dx) {
        set(sender, key_at(x0 + dx, y0 + dy, z0 + dz), occupied);
        set(delta, key_at(x0 + dx, y0 + dy, z0 + dz), occupied);
      }
}

// Blocks of voxels, free and occupied, some solid (they prune to coarse leaves), at random.
octomap::OcTree random_tree(std::uint64_t seed, double resolution) {
  std::mt19937_64 gen(seed);
  octomap::OcTree tree(resolution);
  std::uniform_int_distribution<int> at(-60, 60), edge_pow(0, 3), coin(0, 1);
  for (int b = 0; b < 40; ++b) {
    const int n = 1 << edge_pow(gen);
    const int x0 = at(gen) / n * n, y0 = at(gen) / n * n, z0 = at(gen) / n * n;
    const bool occupied = coin(gen), solid = coin(gen);
    for (int dz = 0; dz < n; ++dz)
      for (int dy = 0; dy < n; ++dy)
        for (int dx = 0; dx < n; ++dx)
          if (solid || (dx + dy + dz) % 3 == 0) set(tree, key_at(x0 + dx, y0 + dy, z0 + dz), occupied);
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

// The oracle's voxels: every finest voxel of every occupied leaf of an OctoMap tree.
std::vector<Voxel> tree_voxels(const octomap::OcTree& tree) {
  std::vector<Voxel> out;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey k = it.getIndexKey();
    const int n = 1 << (16 - it.getDepth());
    for (int dz = 0; dz < n; ++dz)
      for (int dy = 0; dy < n; ++dy)
        for (int dx = 0; dx < n; ++dx) out.emplace_back(int(k[0]) + dx - 32768, int(k[1]) + dy - 32768, int(k[2]) + dz - 32768);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Voxel> map_voxels(const OccupiedMap& map) {
  std::vector<VoxelKey> keys;
  map.keys(keys);
  std::vector<Voxel> out;
  for (const auto& k : keys) out.emplace_back(k.x, k.y, k.z);
  std::sort(out.begin(), out.end());
  return out;
}

// sorted_keys(): the oracle's voxels in (z, y, x) order, by a comparison of triples.
void expect_sorted_keys(const OccupiedMap& map, std::vector<Voxel> expected, const std::string& where) {
  std::sort(expected.begin(), expected.end(), [](const Voxel& a, const Voxel& b) {
    return std::tie(std::get<2>(a), std::get<1>(a), std::get<0>(a)) < std::tie(std::get<2>(b), std::get<1>(b), std::get<0>(b));
  });
  std::vector<VoxelKey> keys;
  std::vector<std::uint64_t> scratch;
  map.sorted_keys(keys, scratch);
  std::vector<Voxel> got;
  for (const auto& k : keys) got.emplace_back(k.x, k.y, k.z);
  EXPECT_EQ(got, expected) << where;
}

TEST(OccupiedMap, EveryLeafOfTheStreamIsALeafOfOctomapsOwnReading) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const std::vector<std::uint8_t> bytes = bytes_of(random_tree(seed, 0.05));
    std::istringstream in(std::string(bytes.begin(), bytes.end()), std::ios::binary);
    auto theirs = std::make_unique<octomap::OcTree>(0.05);
    ASSERT_TRUE(theirs->readBinary(in));
    std::vector<Leaf> expected;
    int coarse = 0;
    for (auto it = theirs->begin_leafs(); it != theirs->end_leafs(); ++it) {
      const octomap::OcTreeKey k = it.getIndexKey();
      const int edge = 1 << (16 - it.getDepth());
      coarse += edge > 1;
      expected.emplace_back(int(k[0]) - 32768, int(k[1]) - 32768, int(k[2]) - 32768, edge, theirs->isNodeOccupied(*it));
    }
    std::sort(expected.begin(), expected.end());
    EXPECT_GT(coarse, 10) << "seed " << seed << ": the tree should hold pruned leaves";
    const auto read = [&](bool with_free) {
      double resolution = 0;
      std::vector<LeafCube> cubes;
      EXPECT_EQ(read_leaf_cubes(bytes, resolution, cubes, with_free), "");
      EXPECT_DOUBLE_EQ(resolution, 0.05);
      std::vector<Leaf> ours;
      for (const LeafCube& c : cubes) ours.emplace_back(c.min.x, c.min.y, c.min.z, c.edge, c.occupied);
      std::sort(ours.begin(), ours.end());
      return ours;
    };
    EXPECT_EQ(read(true), expected) << "seed " << seed;
    std::erase_if(expected, [](const Leaf& l) { return !std::get<4>(l); });
    EXPECT_EQ(read(false), expected) << "seed " << seed << ", occupied leaves only";
  }
}

TEST(OccupiedMap, FullAndIncrementalUpdatesGiveTheSendersVoxels) {
  const double res = 0.02;
  octomap::OcTree sender = random_tree(11, res);
  OccupiedMap map;
  ASSERT_EQ(map.apply(bytes_of(sender), res, true), "");
  ASSERT_GT(map.size(), 100u);
  EXPECT_EQ(map_voxels(map), tree_voxels(sender));
  // Incremental updates: voxels change state, some whole blocks at once; the update is a tree of
  // the changed voxels, each as it now is (free ones too).
  std::mt19937_64 gen(12);
  std::uniform_int_distribution<int> at(-60, 60), coin(0, 1);
  for (int step = 0; step < 8; ++step) {
    octomap::OcTree delta(res);
    for (int b = 0; b < 30; ++b) {
      const int n = coin(gen) ? 1 : 4;
      const int x0 = at(gen) / n * n, y0 = at(gen) / n * n, z0 = at(gen) / n * n;
      const bool occupied = coin(gen);
      set_block(sender, delta, x0, y0, z0, n, occupied);
    }
    sender.updateInnerOccupancy();
    delta.updateInnerOccupancy();
    if (step % 2) delta.prune();  // coarse leaves as well as finest ones
    ASSERT_EQ(map.apply(bytes_of(delta), res, false), "");
    EXPECT_EQ(map_voxels(map), tree_voxels(sender)) << "after incremental update " << step;
    expect_sorted_keys(map, tree_voxels(sender), "sorted keys after incremental update " + std::to_string(step));
  }
  EXPECT_EQ(map.updates(), 9u);
  // A free leaf larger than the whole set clears what it covers (the scan over the set).
  octomap::OcTree clear(res);
  for (int dz = 0; dz < 128; ++dz)
    for (int dy = 0; dy < 128; ++dy)
      for (int dx = 0; dx < 128; ++dx) set(clear, key_at(dx - 64, dy - 64, dz - 64), false);
  clear.updateInnerOccupancy();
  clear.prune();
  ASSERT_EQ(map.apply(bytes_of(clear), res, false), "");
  EXPECT_EQ(map.size(), 0u) << "every block lay within the cleared cube";
  // An empty full map empties the set; a non-empty one fills it again.
  ASSERT_EQ(map.apply(bytes_of(octomap::OcTree(res)), res, true), "");
  EXPECT_EQ(map.size(), 0u);
  ASSERT_EQ(map.apply(bytes_of(sender), res, true), "");
  EXPECT_EQ(map_voxels(map), tree_voxels(sender));
}

// sorted_keys() over the whole key range (16 bits an axis: a radix pass more than a room-sized
// map needs), on voxels drawn across it and at its ends.
TEST(OccupiedMap, SortedKeysAcrossTheWholeKeyRange) {
  const double res = 0.05;
  std::mt19937_64 gen(21);
  std::uniform_int_distribution<int> any(-32768, 32767);
  for (int trial = 0; trial < 3; ++trial) {
    octomap::OcTree tree(res);
    set(tree, key_at(-32768, -32768, -32768), true);
    set(tree, key_at(32767, 32767, 32767), true);
    for (int i = 0; i < 500; ++i) set(tree, key_at(any(gen), trial == 0 ? 3 : any(gen), any(gen)), true);
    tree.updateInnerOccupancy();
    OccupiedMap map;
    ASSERT_EQ(map.apply(bytes_of(tree), res, true), "");
    ASSERT_GT(map.size(), 400u);
    expect_sorted_keys(map, tree_voxels(tree), "trial " + std::to_string(trial));
  }
}

// version() moves exactly when the voxels do: after each update of a random run (full maps of
// the same voxels or not, incremental ones that change nothing, a voxel or many) it is compared
// with the oracle, the voxel sets before and after.
TEST(OccupiedMap, TheVersionMovesExactlyWhenTheVoxelsDo) {
  const double res = 0.02;
  octomap::OcTree sender = random_tree(21, res);
  OccupiedMap map;
  ASSERT_EQ(map.apply(bytes_of(sender), res, true), "");
  std::mt19937_64 gen(22);
  std::uniform_int_distribution<int> at(-60, 60), coin(0, 1), kind(0, 3);
  int moved = 0, kept = 0;
  for (int step = 0; step < 60; ++step) {
    const std::vector<Voxel> before = map_voxels(map);
    const std::uint64_t version = map.version();
    octomap::OcTree delta(res);
    const int k = kind(gen);
    // 0: nothing changes; 1: one voxel set to what it is (a no-op) or flipped; 2-3: a few blocks.
    const int blocks = k == 0 ? 0 : k == 1 ? 1 : 1 + at(gen) % 3 + 3;
    for (int b = 0; b < blocks; ++b) {
      const int n = k == 1 ? 1 : 2;
      const int x0 = at(gen) / n * n, y0 = at(gen) / n * n, z0 = at(gen) / n * n;
      bool occupied = coin(gen);
      if (k == 1 && coin(gen)) {  // the voxel's own state: no change
        octomap::OcTreeNode* node = sender.search(key_at(x0, y0, z0));
        occupied = node && sender.isNodeOccupied(node);
      }
      set_block(sender, delta, x0, y0, z0, n, occupied);
    }
    sender.updateInnerOccupancy();
    delta.updateInnerOccupancy();
    const bool full = coin(gen);
    ASSERT_EQ(map.apply(bytes_of(full ? sender : delta), res, full), "");
    const std::vector<Voxel> after = map_voxels(map);
    ASSERT_EQ(after, tree_voxels(sender)) << "step " << step;
    if (after == before) {
      EXPECT_EQ(map.version(), version) << "step " << step << ": the same voxels" << (full ? " (full map)" : "");
      ++kept;
    } else {
      EXPECT_EQ(map.version(), version + 1) << "step " << step << ": voxels changed" << (full ? " (full map)" : "");
      ++moved;
    }
  }
  EXPECT_GT(moved, 10);
  EXPECT_GT(kept, 10);
}

TEST(OccupiedMap, ABrokenStreamIsRefusedWithItsPlaceAndTheMapKept) {
  const double res = 0.05;
  const std::vector<std::uint8_t> good = bytes_of(random_tree(3, res));
  OccupiedMap map;
  ASSERT_EQ(map.apply(good, res, true), "");
  const auto before = map_voxels(map);
  const auto refused = [&](const std::vector<std::uint8_t>& bytes, double resolution, bool full, const std::string& says) {
    const std::string e = map.apply(bytes, resolution, full);
    EXPECT_NE(e.find(says), std::string::npos) << "expected '" << says << "', got '" << e << "'";
    EXPECT_EQ(map_voxels(map), before) << "a refused update changed the map";
  };
  refused({good.begin(), good.end() - 3}, res, true, "the tree ends early at byte");
  std::vector<std::uint8_t> longer = good;
  longer.push_back(0);
  refused(longer, res, true, "1 byte(s) after the tree, from byte " + std::to_string(good.size()));
  refused({'n', 'o', '\n'}, res, true, "expected an OctoMap binary stream (3 bytes)");
  std::string text(good.begin(), good.end());
  text.replace(text.find("id OcTree"), 9, "id ColorT");
  refused({text.begin(), text.end()}, res, true, "expected an OcTree binary stream, got id 'ColorT'");
  refused(good, 0.02, true, "to be the message's");
  refused(good, std::nan(""), true, "expected a resolution > 0");
  const std::vector<std::uint8_t> other = bytes_of(random_tree(4, 0.1));
  refused(other, 0.1, false, "expected resolution 0.05");
  // Nested inner nodes deeper than the tree's 16 levels.
  std::string deep = "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.05\ndata\n";
  for (int i = 0; i < 17; ++i) deep += std::string("\x03\x00", 2);
  refused({deep.begin(), deep.end()}, res, true, "an inner node below the finest depth at byte");
}

TEST(OccupiedMap, AnOccupiedLeafBeyondTheLimitIsNotExpanded) {
  const double res = 0.05;
  octomap::OcTree tree(res);
  for (int dz = 0; dz < 16; ++dz)
    for (int dy = 0; dy < 16; ++dy)
      for (int dx = 0; dx < 16; ++dx) set(tree, key_at(dx, dy, dz), true);
  tree.updateInnerOccupancy();
  tree.prune();  // one occupied leaf of 16^3 voxels
  const std::vector<std::uint8_t> bytes = bytes_of(tree);
  OccupiedMap roomy(5000), tight(1000);
  ASSERT_EQ(roomy.apply(bytes, res, true), "");
  EXPECT_EQ(roomy.size(), 4096u);
  EXPECT_FALSE(roomy.truncated());
  ASSERT_EQ(tight.apply(bytes, res, true), "");
  EXPECT_EQ(tight.size(), 0u);
  EXPECT_TRUE(tight.truncated());
}

}  // namespace
}  // namespace selfmotion::geometry
