#include "selfmotion/geometry/voxel_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace selfmotion::geometry {
namespace {

// Union-find with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n), size_(n, 1) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

 private:
  std::vector<std::uint32_t> parent_, size_;
};

constexpr std::int32_t kKeyLimit = (1 << 20) - 1;

}  // namespace

VoxelKey VoxelObstacles::key_of(const Vec3& p, double resolution) noexcept {
  return {static_cast<std::int32_t>(std::floor(p.x() / resolution)),
          static_cast<std::int32_t>(std::floor(p.y() / resolution)),
          static_cast<std::int32_t>(std::floor(p.z() / resolution))};
}

Aabb VoxelObstacles::voxel_box(std::size_t i) const noexcept {
  const Vec3 h = Vec3::Constant(0.5 * resolution_);
  return {centers_[i] - h, centers_[i] + h};
}

VoxelObstacles::VoxelObstacles(double resolution, std::span<const VoxelKey> occupied,
                               VoxelObstaclesOptions options)
    : resolution_(resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw std::invalid_argument("VoxelObstacles: expected a resolution > 0, got " + std::to_string(resolution));
  const int b = options.block_size;
  if (b < 1 || b > 64 || (b & (b - 1)) != 0)
    throw std::invalid_argument("VoxelObstacles: expected a block size 1..64, a power of two, got " +
                                std::to_string(b));
  if (options.cluster_reach < 1 || options.cluster_reach > 4)
    throw std::invalid_argument("VoxelObstacles: expected a cluster reach 1..4, got " +
                                std::to_string(options.cluster_reach));
  block_shift_ = 0;
  while ((1 << block_shift_) < b) ++block_shift_;
  block_edge_ = resolution * b;

  // Unique voxels.
  KeyIndex voxel_index(occupied.size());
  std::vector<VoxelKey> keys;
  keys.reserve(occupied.size());
  for (const VoxelKey& k : occupied) {
    if (std::abs(k.x) > kKeyLimit || std::abs(k.y) > kKeyLimit || std::abs(k.z) > kKeyLimit)
      throw std::invalid_argument("VoxelObstacles: expected voxel keys within +-2^20, got (" + std::to_string(k.x) +
                                  ", " + std::to_string(k.y) + ", " + std::to_string(k.z) + ")");
    if (voxel_index.insert(pack_key(k.x, k.y, k.z)).second) keys.push_back(k);
  }
  const std::size_t n = keys.size();

  // Obstacles: connected components over the half of the neighbourhood that comes "after" a voxel.
  DisjointSets sets(n);
  const int r = options.cluster_reach;
  for (std::uint32_t i = 0; i < n; ++i) {
    const VoxelKey& k = keys[i];
    for (int dz = 0; dz <= r; ++dz)
      for (int dy = (dz == 0 ? 0 : -r); dy <= r; ++dy)
        for (int dx = (dz == 0 && dy == 0 ? 1 : -r); dx <= r; ++dx) {
          const std::uint32_t j = voxel_index.find(pack_key(k.x + dx, k.y + dy, k.z + dz));
          if (j != KeyIndex::kNotFound) sets.unite(i, j);
        }
  }
  std::vector<std::uint32_t> label(n, KeyIndex::kNotFound), cluster(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t root = sets.find(i);
    if (label[root] == KeyIndex::kNotFound) label[root] = static_cast<std::uint32_t>(cluster_count_++);
    cluster[i] = label[root];
  }

  // Voxels in block order, blocks in super-block order.
  const int super_shift = block_shift_ + kSuperShift;
  auto block_key = [&](const VoxelKey& k) {
    return pack_key(k.x >> block_shift_, k.y >> block_shift_, k.z >> block_shift_);
  };
  auto super_key = [&](const VoxelKey& k) { return pack_key(k.x >> super_shift, k.y >> super_shift, k.z >> super_shift); };
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::vector<std::uint64_t> bkey(n), skey(n);
  for (std::size_t i = 0; i < n; ++i) {
    bkey[i] = block_key(keys[i]);
    skey[i] = super_key(keys[i]);
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t c) {
    return skey[a] != skey[c] ? skey[a] < skey[c] : bkey[a] < bkey[c];
  });

  centers_.resize(n);
  clusters_.resize(n);
  super_index_.reserve(n / 64 + 16);
  const Vec3 h = Vec3::Constant(0.5 * resolution);
  std::vector<std::uint32_t> in_block;
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin;
    Block blk;
    blk.box = {Vec3::Constant(INFINITY), Vec3::Constant(-INFINITY)};
    in_block.clear();
    while (end < n && bkey[order[end]] == bkey[order[begin]]) {
      const VoxelKey& k = keys[order[end]];
      const Vec3 c = (Vec3(k.x, k.y, k.z) + Vec3::Constant(0.5)) * resolution;
      centers_[end] = c;
      clusters_[end] = cluster[order[end]];
      blk.box.lo = blk.box.lo.cwiseMin(c - h);
      blk.box.hi = blk.box.hi.cwiseMax(c + h);
      in_block.push_back(clusters_[end]);
      ++end;
    }
    std::sort(in_block.begin(), in_block.end());
    in_block.erase(std::unique(in_block.begin(), in_block.end()), in_block.end());
    blk.voxel_begin = static_cast<std::uint32_t>(begin);
    blk.voxel_end = static_cast<std::uint32_t>(end);
    blk.cluster_begin = static_cast<std::uint32_t>(block_clusters_.size());
    block_clusters_.insert(block_clusters_.end(), in_block.begin(), in_block.end());
    blk.cluster_end = static_cast<std::uint32_t>(block_clusters_.size());
    if (super_index_.insert(skey[order[begin]]).second) super_begin_.push_back(static_cast<std::uint32_t>(blocks_.size()));
    blocks_.push_back(blk);
    begin = end;
  }
  super_begin_.push_back(static_cast<std::uint32_t>(blocks_.size()));
}

}  // namespace selfmotion::geometry
