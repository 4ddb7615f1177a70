// VoxelObstacles' clustering against two oracles on seeded random voxel sets (sparse, dense and
// blobs; negative keys; duplicates; cluster_reach 1..4):
//  - an O(n^2) brute force that unites every pair of voxels within Chebyshev distance r: the
//    partition must be the same;
//  - the first algorithm (a hash lookup per neighbour offset per voxel): the cluster labels must
//    be the same numbers, since witnesses and reports name obstacles by them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <numeric>
#include <random>
#include <tuple>
#include <vector>

#include "selfmotion/geometry/key_index.hpp"
#include "selfmotion/geometry/voxel_obstacles.hpp"

namespace sg = selfmotion::geometry;

namespace {

using Key = std::tuple<std::int32_t, std::int32_t, std::int32_t>;

struct Sets {
  explicit Sets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
  std::vector<std::uint32_t> parent;
};

// The unique keys in input order (first occurrence).
std::vector<sg::VoxelKey> unique_in_order(const std::vector<sg::VoxelKey>& in) {
  std::map<Key, bool> seen;
  std::vector<sg::VoxelKey> out;
  for (const auto& k : in)
    if (seen.emplace(Key{k.x, k.y, k.z}, true).second) out.push_back(k);
  return out;
}

// Labels numbered by the first voxel of each cluster in `keys` order.
std::map<Key, std::uint32_t> number(const std::vector<sg::VoxelKey>& keys, Sets& sets) {
  std::vector<std::uint32_t> label(keys.size(), ~0u);
  std::map<Key, std::uint32_t> out;
  std::uint32_t next = 0;
  for (std::uint32_t i = 0; i < keys.size(); ++i) {
    const std::uint32_t root = sets.find(i);
    if (label[root] == ~0u) label[root] = next++;
    out[Key{keys[i].x, keys[i].y, keys[i].z}] = label[root];
  }
  return out;
}

// Every pair within Chebyshev distance r.
std::map<Key, std::uint32_t> brute_force(const std::vector<sg::VoxelKey>& in, int r) {
  const auto keys = unique_in_order(in);
  Sets sets(keys.size());
  for (std::uint32_t i = 0; i < keys.size(); ++i)
    for (std::uint32_t j = i + 1; j < keys.size(); ++j) {
      const int d = std::max({std::abs(keys[i].x - keys[j].x), std::abs(keys[i].y - keys[j].y),
                              std::abs(keys[i].z - keys[j].z)});
      if (d <= r) sets.unite(i, j);
    }
  return number(keys, sets);
}

// The first algorithm: a hash lookup for each of the neighbour offsets "after" a voxel.
std::map<Key, std::uint32_t> per_offset_lookup(const std::vector<sg::VoxelKey>& in, int r) {
  sg::KeyIndex index(in.size());
  std::vector<sg::VoxelKey> keys;
  for (const auto& k : in)
    if (index.insert(sg::pack_key(k.x, k.y, k.z)).second) keys.push_back(k);
  Sets sets(keys.size());
  for (std::uint32_t i = 0; i < keys.size(); ++i) {
    const auto& k = keys[i];
    for (int dz = 0; dz <= r; ++dz)
      for (int dy = (dz == 0 ? 0 : -r); dy <= r; ++dy)
        for (int dx = (dz == 0 && dy == 0 ? 1 : -r); dx <= r; ++dx) {
          const std::uint32_t j = index.find(sg::pack_key(k.x + dx, k.y + dy, k.z + dz));
          if (j != sg::KeyIndex::kNotFound) sets.unite(i, j);
        }
  }
  return number(keys, sets);
}

// The labels VoxelObstacles gives, by key (resolution 1: a voxel's centre is its key + 0.5).
std::map<Key, std::uint32_t> built(const std::vector<sg::VoxelKey>& in, int r) {
  const sg::VoxelObstacles v(1.0, in, {8, r});
  std::map<Key, std::uint32_t> out;
  for (std::size_t i = 0; i < v.voxel_count(); ++i) {
    const sg::VoxelKey k = sg::VoxelObstacles::key_of(v.center(i), 1.0);
    out[Key{k.x, k.y, k.z}] = v.cluster_of(i);
  }
  EXPECT_EQ(out.size(), v.voxel_count());
  std::uint32_t most = 0;
  for (const auto& [k, c] : out) most = std::max(most, c + 1);
  EXPECT_EQ(most, v.cluster_count());
  return out;
}

// The partition of a labelling: for each key, the smallest key of its cluster.
std::map<Key, Key> partition(const std::map<Key, std::uint32_t>& labels) {
  std::map<std::uint32_t, Key> smallest;
  for (const auto& [k, c] : labels) smallest.emplace(c, k);  // map order: the first is the smallest
  std::map<Key, Key> out;
  for (const auto& [k, c] : labels) out[k] = smallest.at(c);
  return out;
}

std::vector<sg::VoxelKey> random_box(std::mt19937& rng, int count, int lo, int hi) {
  std::uniform_int_distribution<int> u(lo, hi);
  std::vector<sg::VoxelKey> out;
  for (int i = 0; i < count; ++i) out.push_back({u(rng), u(rng), u(rng)});
  return out;
}

std::vector<sg::VoxelKey> random_blobs(std::mt19937& rng, int blobs, int per_blob, int spread) {
  std::uniform_int_distribution<int> centre(-60, 60);
  std::normal_distribution<double> off(0.0, spread);
  std::vector<sg::VoxelKey> out;
  for (int b = 0; b < blobs; ++b) {
    const int cx = centre(rng), cy = centre(rng), cz = centre(rng);
    for (int i = 0; i < per_blob; ++i)
      out.push_back({cx + static_cast<int>(std::lround(off(rng))), cy + static_cast<int>(std::lround(off(rng))),
                     cz + static_cast<int>(std::lround(off(rng)))});
  }
  return out;
}

void check(const std::vector<sg::VoxelKey>& in, int r, const char* what, unsigned seed) {
  SCOPED_TRACE(::testing::Message() << what << ", seed " << seed << ", r " << r << ", " << in.size() << " keys");
  const auto got = built(in, r);
  const auto brute = brute_force(in, r);
  ASSERT_EQ(got.size(), brute.size());
  EXPECT_TRUE(partition(got) == partition(brute)) << "not the brute force's partition";
  EXPECT_TRUE(got == brute) << "not the brute force's first-seen numbering";
  EXPECT_TRUE(got == per_offset_lookup(in, r)) << "not the first algorithm's labels";
}

}  // namespace

TEST(VoxelClusters, SameAsBruteForceOnSparseSets) {
  for (unsigned seed = 1; seed <= 6; ++seed)
    for (int r = 1; r <= 4; ++r) {
      std::mt19937 rng(seed * 7919u + static_cast<unsigned>(r));
      check(random_box(rng, 600, -40, 25), r, "sparse", seed);
    }
}

TEST(VoxelClusters, SameAsBruteForceOnDenseSets) {
  for (unsigned seed = 1; seed <= 6; ++seed)
    for (int r = 1; r <= 4; ++r) {
      std::mt19937 rng(seed * 104729u + static_cast<unsigned>(r));
      // 30 % to 90 % of a 12^3 box (with duplicates), around the origin.
      const int count = 500 + static_cast<int>(seed) * 250;
      check(random_box(rng, count, -6, 5), r, "dense", seed);
    }
}

TEST(VoxelClusters, SameAsBruteForceOnBlobsAndLines) {
  for (unsigned seed = 1; seed <= 6; ++seed)
    for (int r = 1; r <= 4; ++r) {
      std::mt19937 rng(seed * 15485863u + static_cast<unsigned>(r));
      auto keys = random_blobs(rng, 8, 150, 1 + static_cast<int>(seed % 3));
      // Dotted lines along each axis with gaps 1..5: joined exactly when the gap is <= r.
      for (int gap = 1; gap <= 5; ++gap)
        for (int i = 0; i < 6; ++i) {
          const int t = i * gap - 10;
          keys.push_back({t, 90 + 3 * gap, -90});
          keys.push_back({-90, t, 90 + 3 * gap});
          keys.push_back({90 + 3 * gap, -90, t});
        }
      std::shuffle(keys.begin(), keys.end(), rng);
      check(keys, r, "blobs", seed);
    }
}

TEST(VoxelClusters, EdgesOfTheKeyRange) {
  constexpr int kMax = (1 << 20) - 1;
  const std::vector<sg::VoxelKey> keys = {{kMax, kMax, kMax},   {kMax - 1, kMax, kMax}, {-kMax, -kMax, -kMax},
                                          {-kMax, kMax, -kMax}, {kMax, -kMax, kMax},    {-kMax + 2, -kMax, -kMax}};
  for (int r = 1; r <= 4; ++r) {
    const auto got = built(keys, r);
    EXPECT_TRUE(got == brute_force(keys, r)) << "r " << r;
  }
  EXPECT_EQ(sg::VoxelObstacles(1.0, {}, {8, 2}).cluster_count(), 0u);
}
