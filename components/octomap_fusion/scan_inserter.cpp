#include "scan_inserter.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace selfmotion::perception {
namespace {

constexpr std::size_t kRayCacheSize = 8192;  // 64 KB: stays in L2
constexpr std::uint64_t kNoCode = ~std::uint64_t{0};

std::uint64_t spread3(std::uint64_t x) {
  x &= 0xffff;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

std::uint64_t compact3(std::uint64_t x) {
  x &= 0x1249249249249249ull;
  x = (x ^ (x >> 2)) & 0x10c30c30c30c30c3ull;
  x = (x ^ (x >> 4)) & 0x100f00f00f00f00full;
  x = (x ^ (x >> 8)) & 0x1f0000ff0000ffull;
  x = (x ^ (x >> 16)) & 0x1f00000000ffffull;
  x = (x ^ (x >> 32)) & 0x1fffffull;
  return x;
}

// LSD radix sort of 48-bit codes, 16 bits per pass.
void radix_sort48(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& scratch) {
  static thread_local std::vector<std::uint32_t> count(1u << 16);
  scratch.resize(v.size());
  for (int shift = 0; shift < 48; shift += 16) {
    std::fill(count.begin(), count.end(), 0u);
    for (const std::uint64_t x : v) ++count[(x >> shift) & 0xffff];
    std::uint32_t sum = 0;
    for (std::uint32_t& c : count) {
      const std::uint32_t n = c;
      c = sum;
      sum += n;
    }
    for (const std::uint64_t x : v) scratch[count[(x >> shift) & 0xffff]++] = x;
    v.swap(scratch);
  }
}

}  // namespace

std::uint64_t morton_code(const octomap::OcTreeKey& k) noexcept {
  return spread3(k[0]) | (spread3(k[1]) << 1) | (spread3(k[2]) << 2);
}

octomap::OcTreeKey morton_key(std::uint64_t code) noexcept {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(compact3(code)), static_cast<octomap::key_type>(compact3(code >> 1)),
                            static_cast<octomap::key_type>(compact3(code >> 2)));
}

ScanInserter::ScanInserter() : ray_cache_(kRayCacheSize, kNoCode) {}

void ScanInserter::take_changes(std::vector<octomap::OcTreeKey>& keys) {
  keys.clear();
  for (const std::uint64_t code : changed_.keys()) keys.push_back(morton_key(code));
  changed_.clear();
}

InsertStats ScanInserter::insert(octomap::OcTree& tree, const Eigen::Vector3d& origin_B,
                                 std::span<const Eigen::Vector3f> points_B, std::span<const std::uint8_t> hit,
                                 double max_range) {
  InsertStats stats;
  hits_.clear();
  ends_.clear();
  const octomap::point3d origin(static_cast<float>(origin_B.x()), static_cast<float>(origin_B.y()),
                                static_cast<float>(origin_B.z()));
  // Endpoint voxels, a hit winning over a ray-only point in the same voxel.
  octomap::OcTreeKey key;
  for (std::size_t i = 0; i < points_B.size(); ++i) {
    const Eigen::Vector3f& p = points_B[i];
    if (!p.allFinite()) continue;
    ++stats.points;
    if (!tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) continue;
    const std::uint64_t packed = pack_octree_key(key);
    if (hit.empty() || hit[i] != 0) hits_.insert(packed);
    else ends_.insert(packed);
  }
  // As OctoMap's discretised update: each voxel centre is the endpoint; beyond max_range the ray
  // ends at max_range along it and hits nothing.
  hit_codes_.clear();
  clipped_.clear();
  auto classify = [&](std::uint64_t packed, bool wants_hit) {
    const octomap::OcTreeKey k = unpack_octree_key(packed);
    const octomap::point3d centre = tree.keyToCoord(k);
    const double range = (centre - origin).norm();
    if (max_range > 0.0 && range > max_range) {
      clipped_.push_back(origin + (centre - origin).normalized() * static_cast<float>(max_range));
    } else if (wants_hit) {
      hit_codes_.push_back(morton_code(k));
    } else {
      clipped_.push_back(centre);
    }
  };
  for (const std::uint64_t k : hits_.keys()) classify(k, true);
  for (const std::uint64_t k : ends_.keys())
    if (!hits_.contains(k)) classify(k, false);
  std::sort(hit_codes_.begin(), hit_codes_.end());  // neighbouring rays one after the other

  // One ray per endpoint voxel, to its centre (OctoMap's discretised update).
  cells_.clear();
  std::fill(ray_cache_.begin(), ray_cache_.end(), kNoCode);
  auto cast = [&](const octomap::point3d& end) {
    if (!tree.computeRayKeys(origin, end, ray_)) return;
    ++stats.rays;
    for (const octomap::OcTreeKey& k : ray_) {
      const std::uint64_t code = morton_code(k);
      std::uint64_t& slot = ray_cache_[(code * 0x9e3779b97f4a7c15ull) >> 51];
      if (slot == code) continue;
      slot = code;
      cells_.push_back(code);
    }
  };
  for (const std::uint64_t c : hit_codes_) cast(tree.keyToCoord(morton_key(c)));
  for (const octomap::point3d& end : clipped_) cast(end);
  radix_sort48(cells_, sort_scratch_);
  cells_.erase(std::unique(cells_.begin(), cells_.end()), cells_.end());
  stats.hit_voxels = hit_codes_.size();
  apply(tree, stats);
  return stats;
}

void ScanInserter::update_leaf(octomap::OcTree& tree, octomap::OcTreeNode* leaf, bool created, std::uint64_t code,
                               float update) {
  const int before = created ? -1 : int(tree.isNodeOccupied(leaf));
  tree.updateNodeLogOdds(leaf, update);
  if (track_changes_ && before != int(tree.isNodeOccupied(leaf))) changed_.insert(code);
}

void ScanInserter::apply(octomap::OcTree& tree, InsertStats& stats) {
  const float hit_log = tree.getProbHitLog(), miss_log = tree.getProbMissLog();
  const float clamp_max = tree.getClampingThresMaxLog(), clamp_min = tree.getClampingThresMinLog();
  constexpr int kDepth = 16;

  // The merged, sorted stream of updates; a voxel both hit and crossed counts as hit.
  std::size_t i = 0, j = 0;
  auto next = [&](std::uint64_t& code, float& update) {
    while (j < cells_.size() && i < hit_codes_.size() && cells_[j] == hit_codes_[i]) ++j;
    if (i < hit_codes_.size() && (j >= cells_.size() || hit_codes_[i] < cells_[j])) {
      code = hit_codes_[i++];
      update = hit_log;
      return true;
    }
    if (j < cells_.size()) {
      code = cells_[j++];
      update = miss_log;
      ++stats.missed_voxels;
      return true;
    }
    return false;
  };
  auto settle = [&](octomap::OcTreeNode* node) {
    if (tree.nodeHasChildren(node) && !tree.pruneNode(node)) node->updateOccupancyChildren();
  };

  std::uint64_t code = 0;
  float update = 0.0f;
  if (!next(code, update)) return;
  bool fresh_root = false;
  if (!tree.getRoot()) {  // only OctoMap can create the root
    tree.updateNode(morton_key(code), update, true);
    if (track_changes_) changed_.insert(code);
    fresh_root = true;
    if (!next(code, update)) {
      tree.updateInnerOccupancy();
      return;
    }
  }
  std::array<octomap::OcTreeNode*, kDepth + 1> path{};
  std::array<bool, kDepth + 1> created{};
  path[0] = tree.getRoot();
  int valid = 0;  // path[0..valid] is the path of the previous key
  bool first = true;
  std::uint64_t previous = 0;
  do {
    int common = 0;
    if (!first) {
      const int highest = 63 - __builtin_clzll(previous ^ code);
      common = kDepth - 1 - highest / 3;  // nodes at depths 0..common are shared
    }
    first = false;
    previous = code;
    const int target = std::min(common, valid);
    for (int d = valid; d > target; --d)
      if (d < kDepth) settle(path[d]);
    int d = target;
    bool unchanged = false;
    while (d < kDepth) {
      octomap::OcTreeNode* node = path[d];
      if (!created[d] && !tree.nodeHasChildren(node)) {
        // A pruned leaf holds this voxel: OctoMap's early abort when the update cannot change it.
        const float v = node->getLogOdds();
        if ((update >= 0 && v >= clamp_max) || (update <= 0 && v <= clamp_min)) {
          unchanged = true;
          break;
        }
        tree.expandNode(node);
      }
      const unsigned child = static_cast<unsigned>((code >> (3 * (kDepth - 1 - d))) & 7);
      const bool exists = tree.nodeChildExists(node, child);
      path[d + 1] = exists ? tree.getNodeChild(node, child) : tree.createNodeChild(node, child);
      created[d + 1] = !exists;
      ++d;
    }
    valid = d;
    if (!unchanged) update_leaf(tree, path[kDepth], created[kDepth], code, update);
  } while (next(code, update));
  for (int d = std::min(valid, kDepth - 1); d >= 0; --d) settle(path[d]);
  if (fresh_root) tree.updateInnerOccupancy();
}

}  // namespace selfmotion::perception
