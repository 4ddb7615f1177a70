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

  // Unique voxels, in input order (`keys`), and the positions in `occupied` of their first
  // occurrences sorted by (z, y, x) (`by_zyx`).
  const std::size_t m = occupied.size();
  std::int32_t lo[3] = {kKeyLimit, kKeyLimit, kKeyLimit}, hi[3] = {-kKeyLimit, -kKeyLimit, -kKeyLimit};
  for (const VoxelKey& k : occupied) {
    if (std::abs(k.x) > kKeyLimit || std::abs(k.y) > kKeyLimit || std::abs(k.z) > kKeyLimit)
      throw std::invalid_argument("VoxelObstacles: expected voxel keys within +-2^20, got (" + std::to_string(k.x) +
                                  ", " + std::to_string(k.y) + ", " + std::to_string(k.z) + ")");
    const std::int32_t c[3] = {k.x, k.y, k.z};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
  }
  int bits[3] = {0, 0, 0};
  for (int d = 0; d < 3 && m > 0; ++d)
    while ((static_cast<std::int64_t>(hi[d]) - lo[d]) >> bits[d]) ++bits[d];
  std::vector<std::uint32_t> by_zyx;
  by_zyx.reserve(m);
  if (bits[0] + bits[1] + bits[2] <= 32 && m <= 0xffffffffu) {
    // The common case: the keys' extent fits in 32 bits, and (key, position) in one word.
    std::vector<std::uint64_t> words(m);
    for (std::size_t i = 0; i < m; ++i) {
      const VoxelKey& k = occupied[i];
      const std::uint64_t key = (static_cast<std::uint64_t>(k.z - lo[2]) << (bits[0] + bits[1])) |
                                (static_cast<std::uint64_t>(k.y - lo[1]) << bits[0]) |
                                static_cast<std::uint64_t>(k.x - lo[0]);
      words[i] = key << 32 | i;
    }
    if (!std::is_sorted(words.begin(), words.end())) std::sort(words.begin(), words.end());  // (z, y, x) input is
    for (std::size_t s = 0; s < m; ++s)
      if (s == 0 || (words[s] >> 32) != (words[s - 1] >> 32)) by_zyx.push_back(static_cast<std::uint32_t>(words[s]));
  } else {
    // pack_key puts z in the high bits and x in the low ones: it sorts as (z, y, x).
    struct Entry {
      std::uint64_t key;
      std::uint32_t pos;
    };
    std::vector<Entry> entries(m);
    for (std::size_t i = 0; i < m; ++i)
      entries[i] = {pack_key(occupied[i].x, occupied[i].y, occupied[i].z), static_cast<std::uint32_t>(i)};
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& c) { return a.key != c.key ? a.key < c.key : a.pos < c.pos; });
    for (std::size_t s = 0; s < m; ++s)
      if (s == 0 || entries[s].key != entries[s - 1].key) by_zyx.push_back(entries[s].pos);
  }
  const std::size_t n = by_zyx.size();
  // A first occurrence's rank among the first occurrences, in input order, is its voxel index.
  std::vector<std::uint32_t> index_of(m, KeyIndex::kNotFound);
  for (const std::uint32_t pos : by_zyx) index_of[pos] = 0;
  std::vector<VoxelKey> keys;
  keys.reserve(n);
  for (std::size_t i = 0; i < m; ++i) {
    if (index_of[i] == KeyIndex::kNotFound) continue;
    index_of[i] = static_cast<std::uint32_t>(keys.size());
    keys.push_back(occupied[i]);
  }

  // Obstacles: connected components, found row by row. A row is the sorted voxels of one (z, y),
  // and the rows too are sorted by (z, y). A row splits into runs: voxels with gaps of at most r
  // between them, connected among themselves. Each row is joined with the rows "after" it within
  // the reach: for each dz in 0..r those of plane z + dz with y in [y - r, y + r] (y + 1 on for
  // dz = 0), a contiguous run of rows whose start only moves on from one row to the next. Run A
  // (first and last x a0, a1) and run C of such a row are connected exactly when C has a voxel
  // in [a0 - r, a1 + r], which (C's gaps being at most r, that window at least 2r + 1 wide) is
  // when C's span meets the window: a sweep over both rows' runs. The union-find runs over runs.
  const int r = options.cluster_reach;
  // (z + 2^20) * 2^22 + (y + 2^20): ordered as (z, y), and y +- r never reaches another plane.
  std::vector<std::int64_t> row_key;
  std::vector<std::uint32_t> row_runs;  // row a's runs: [row_runs[a], row_runs[a + 1])
  std::vector<std::int32_t> run_lo, run_hi;
  std::vector<std::uint32_t> run_of(n);  // per sorted position
  row_key.reserve(n / 2 + 1);
  row_runs.reserve(n / 2 + 2);
  run_lo.reserve(n);
  run_hi.reserve(n);
  for (std::size_t s = 0; s < n; ++s) {
    const VoxelKey& k = occupied[by_zyx[s]];
    const std::int64_t rk = ((static_cast<std::int64_t>(k.z) + (1 << 20)) << 22) + (k.y + (1 << 20));
    const bool new_row = row_key.empty() || rk != row_key.back();
    if (new_row) {
      row_key.push_back(rk);
      row_runs.push_back(static_cast<std::uint32_t>(run_lo.size()));
    }
    if (new_row || k.x - run_hi.back() > r) {
      run_lo.push_back(k.x);
      run_hi.push_back(k.x);
    } else {
      run_hi.back() = k.x;
    }
    run_of[s] = static_cast<std::uint32_t>(run_lo.size() - 1);
  }
  const std::size_t row_count = row_key.size();
  row_runs.push_back(static_cast<std::uint32_t>(run_lo.size()));
  DisjointSets sets(run_lo.size());
  std::uint32_t next_row[5] = {0, 0, 0, 0, 0};  // per dz: the first row not below the run
  for (std::uint32_t a = 0; a < row_count; ++a) {
    for (int dz = 0; dz <= r; ++dz) {
      const std::int64_t plane = row_key[a] + (static_cast<std::int64_t>(dz) << 22);
      const std::int64_t from = dz == 0 ? plane + 1 : plane - r, to = plane + r;
      std::uint32_t& first = next_row[dz];
      while (first < row_count && row_key[first] < from) ++first;
      for (std::uint32_t c = first; c < row_count && row_key[c] <= to; ++c) {
        std::uint32_t j = row_runs[c];
        const std::uint32_t j1 = row_runs[c + 1];
        for (std::uint32_t i = row_runs[a]; i < row_runs[a + 1] && j < j1; ++i) {
          while (j < j1 && run_hi[j] < run_lo[i] - r) ++j;  // spans wholly below this run's window
          for (std::uint32_t t = j; t < j1 && run_lo[t] <= run_hi[i] + r; ++t) sets.unite(i, t);
        }
      }
    }
  }
  std::vector<std::uint32_t> sorted_of(n);
  for (std::uint32_t s = 0; s < n; ++s) sorted_of[index_of[by_zyx[s]]] = s;
  // Obstacles are numbered in the order their first voxel comes in the input.
  std::vector<std::uint32_t> label(n, KeyIndex::kNotFound), cluster(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t root = sets.find(run_of[sorted_of[i]]);
    if (label[root] == KeyIndex::kNotFound) label[root] = static_cast<std::uint32_t>(cluster_count_++);
    cluster[i] = label[root];
  }

  // Voxels in block order, blocks in super-block order.
  const int super_shift = block_shift_ + kSuperShift;
  auto block_key = [&](const VoxelKey& k) {
    return pack_key(k.x >> block_shift_, k.y >> block_shift_, k.z >> block_shift_);
  };
  auto super_key = [&](const VoxelKey& k) { return pack_key(k.x >> super_shift, k.y >> super_shift, k.z >> super_shift); };
  // The keys travel with the indices: the same comparisons as on indices into key arrays, so
  // the same (unstable) order, without an indirection per comparison.
  struct BlockOrder {
    std::uint64_t skey, bkey;
    std::uint32_t index;
  };
  std::vector<BlockOrder> sorted_blocks(n);
  for (std::uint32_t i = 0; i < n; ++i) sorted_blocks[i] = {super_key(keys[i]), block_key(keys[i]), i};
  std::sort(sorted_blocks.begin(), sorted_blocks.end(), [](const BlockOrder& a, const BlockOrder& c) {
    return a.skey != c.skey ? a.skey < c.skey : a.bkey < c.bkey;
  });
  std::vector<std::uint32_t> order(n);
  std::vector<std::uint64_t> bkey(n), skey(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    order[i] = sorted_blocks[i].index;
    bkey[order[i]] = sorted_blocks[i].bkey;
    skey[order[i]] = sorted_blocks[i].skey;
  }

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
