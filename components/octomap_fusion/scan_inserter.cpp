#include "scan_inserter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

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

// Sorts distinct-or-not codes that share their high bits (a scan's endpoint voxels: a region a
// few hundred voxels across): LSD radix passes of 11 bits over the bits that differ only, two
// or three where a comparison sort makes a dozen mispredicted passes.
void sort_local_codes(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& scratch) {
  if (v.size() < 2) return;
  std::uint64_t differ = 0;
  for (const std::uint64_t x : v) differ |= x ^ v.front();
  const int bits = 64 - __builtin_clzll(differ | 1);
  constexpr int kDigit = 11;
  std::array<std::uint32_t, 1u << kDigit> count;
  scratch.resize(v.size());
  for (int shift = 0; shift < bits; shift += kDigit) {
    count.fill(0);
    for (const std::uint64_t x : v) ++count[(x >> shift) & ((1u << kDigit) - 1)];
    std::uint32_t sum = 0;
    for (std::uint32_t& c : count) {
      const std::uint32_t here = c;
      c = sum;
      sum += here;
    }
    for (const std::uint64_t x : v) scratch[count[(x >> shift) & ((1u << kDigit) - 1)]++] = x;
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
                                 double max_range, const SeenThrough* seen_through) {
  if (seen_through && !occupied_indexed_) index_occupied(tree);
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
  sort_local_codes(hit_codes_, sort_scratch_);  // neighbouring rays one after the other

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
  if (!seen_through || seen_through->cast_rays) {
    for (const std::uint64_t c : hit_codes_) cast(tree.keyToCoord(morton_key(c)));
    for (const octomap::point3d& end : clipped_) cast(end);
  }
  if (seen_through) stats.seen_through = seen_through_cells(tree, origin_B, points_B, *seen_through);
  radix_sort48(cells_, sort_scratch_);
  cells_.erase(std::unique(cells_.begin(), cells_.end()), cells_.end());
  stats.hit_voxels = hit_codes_.size();
  apply(tree, stats);
  return stats;
}

// Every occupied voxel of the tree, once (a prior map's among them); kept up to date by
// update_leaf from then on. A pruned occupied node stands for all the voxels below it.
void ScanInserter::index_occupied(octomap::OcTree& tree) {
  occupied_codes_.clear();
  occupied_centres_.clear();
  occupied_place_.clear();
  views_.clear();
  constexpr unsigned kDepth = 16;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey k = it.getKey();
    const unsigned side = 1u << (kDepth - it.getDepth());
    const unsigned base[3] = {k[0] & ~(side - 1), k[1] & ~(side - 1), k[2] & ~(side - 1)};
    for (unsigned x = 0; x < side; ++x)
      for (unsigned y = 0; y < side; ++y)
        for (unsigned z = 0; z < side; ++z)
          mark_occupied(tree, morton_code(octomap::OcTreeKey(static_cast<octomap::key_type>(base[0] + x),
                                                             static_cast<octomap::key_type>(base[1] + y),
                                                             static_cast<octomap::key_type>(base[2] + z))));
  }
  occupied_indexed_ = true;
}

void ScanInserter::mark_occupied(octomap::OcTree& tree, std::uint64_t code) {
  const auto [it, added] = occupied_place_.try_emplace(code, static_cast<std::uint32_t>(occupied_codes_.size()));
  if (!added) return;
  const octomap::point3d c = tree.keyToCoord(morton_key(code));
  occupied_codes_.push_back(code);
  occupied_centres_.emplace_back(c.x(), c.y(), c.z());
  for (View& v : views_) {
    v.bin.push_back(View::kStale);
    v.range.push_back(0.0f);
  }
}

void ScanInserter::mark_free(std::uint64_t code) {
  const auto it = occupied_place_.find(code);
  if (it == occupied_place_.end()) return;
  // The last voxel takes the freed place, in every array.
  const std::size_t place = it->second, last = occupied_codes_.size() - 1;
  occupied_place_.erase(it);
  if (place != last) {
    occupied_codes_[place] = occupied_codes_[last];
    occupied_centres_[place] = occupied_centres_[last];
    occupied_place_[occupied_codes_[place]] = static_cast<std::uint32_t>(place);
    for (View& v : views_) {
      v.bin[place] = v.bin[last];
      v.range[place] = v.range[last];
    }
  }
  occupied_codes_.pop_back();
  occupied_centres_.pop_back();
  for (View& v : views_) {
    v.bin.pop_back();
    v.range.pop_back();
  }
}

ScanInserter::View& ScanInserter::view_for(const Eigen::Vector3f& origin_B, const Eigen::Matrix3f& R_SB,
                                           double bin_rad) {
  ++scans_;
  for (View& v : views_) {
    if (v.bin_rad == bin_rad && v.origin_B == origin_B && v.R_SB == R_SB) {
      v.last_used = scans_;
      return v;
    }
  }
  View* v = nullptr;
  if (views_.size() < kMaxViews) {
    v = &views_.emplace_back();
  } else {
    v = &*std::min_element(views_.begin(), views_.end(),
                           [](const View& a, const View& b) { return a.last_used < b.last_used; });
  }
  v->origin_B = origin_B;
  v->R_SB = R_SB;
  v->bin_rad = bin_rad;
  v->last_used = scans_;
  v->bin.assign(occupied_codes_.size(), View::kStale);
  v->range.assign(occupied_codes_.size(), 0.0f);
  return *v;
}

namespace {

// Floats in their numeric order as integers (and back), for bisection over every float.
std::int32_t float_order(float f) noexcept {
  std::int32_t i;
  std::memcpy(&i, &f, sizeof i);
  return i >= 0 ? i : std::numeric_limits<std::int32_t>::min() - i;
}
float order_float(std::int32_t i) noexcept {
  if (i < 0) i = std::numeric_limits<std::int32_t>::min() - i;
  float f;
  std::memcpy(&f, &i, sizeof f);
  return f;
}

}  // namespace

DirectionBins::DirectionBins(double bin_rad)
    : bin_rad_(bin_rad),
      bin_(static_cast<float>(bin_rad)),
      n_(bin_rad >= 1e-4 ? static_cast<int>(std::ceil(2.0 * std::atan(kMaxTan) / bin_rad)) : 0) {
  if (n_ == 0) throw std::invalid_argument("DirectionBins: expected bins of at least 1e-4 rad, got " + std::to_string(bin_rad));
  // reference_bin never decreases with t, so each step is found by bisection over the floats.
  first_t_.assign(static_cast<std::size_t>(n_) + 1, std::numeric_limits<float>::infinity());
  first_t_[0] = -std::numeric_limits<float>::infinity();
  for (int k = 1; k < n_; ++k) {
    std::int64_t lo = float_order(-kMaxTan), hi = float_order(kMaxTan);  // bin(lo) < k <= bin(hi) unless none
    if (reference_bin(kMaxTan) < k) break;
    if (reference_bin(-kMaxTan) >= k) {
      first_t_[static_cast<std::size_t>(k)] = -kMaxTan;
      continue;
    }
    while (hi - lo > 1) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      (reference_bin(order_float(static_cast<std::int32_t>(mid))) >= k ? hi : lo) = mid;
    }
    first_t_[static_cast<std::size_t>(k)] = order_float(static_cast<std::int32_t>(hi));
  }
  cells_.resize(2 * kCellsPerUnit);
  const auto step = [&](int k) { return first_t_[static_cast<std::size_t>(std::min(k, n_))]; };
  for (int c = 0; c < 2 * kCellsPerUnit; ++c) {
    Cell& cell = cells_[static_cast<std::size_t>(c)];
    cell.bin = reference_bin(-1.0f + static_cast<float>(c) / kCellsPerUnit);
    cell.step1 = step(cell.bin + 1);
    cell.step2 = step(cell.bin + 2);
    // bin() starts a cell low (two when t + 1 rounds down onto a cell's edge): t lies between
    // this cell's lower edge and the upper edge of the cell two on.
    const float upper = -1.0f + static_cast<float>(c + 3) / kCellsPerUnit;
    if (step(cell.bin + 3) <= upper) two_steps_ = false;
  }
}

int DirectionBins::reference_bin(float t) const noexcept {
  return std::clamp(static_cast<int>((std::atan(t) + 0.5f * n_ * bin_) / bin_), 0, n_ - 1);
}

int DirectionBins::walk(int k, float t) const noexcept {
  while (first_t_[static_cast<std::size_t>(k) + 1] <= t) ++k;
  return k;
}

std::size_t ScanInserter::seen_through_cells(octomap::OcTree& tree, const Eigen::Vector3d& origin_B,
                                             std::span<const Eigen::Vector3f> points_B, const SeenThrough& st) {
  // Bins over the tangents of the direction's angles, +-89 deg about the optical axis
  // (DirectionBins), kept only over the window of bins this scan's rays fall in.
  if (!directions_ || directions_->bin_rad() != st.bin_rad) directions_ = std::make_unique<DirectionBins>(st.bin_rad);
  const DirectionBins& bins = *directions_;
  constexpr float kMaxTan = DirectionBins::kMaxTan;
  const Eigen::Vector3f o = origin_B.cast<float>();
  auto index = [&](const Eigen::Vector3f& d_S) -> std::int32_t {
    if (!(d_S.z() > 0.0f)) return -1;
    const float tu = d_S.x() / d_S.z(), tv = d_S.y() / d_S.z();
    if (std::abs(tu) > kMaxTan || std::abs(tv) > kMaxTan) return -1;
    return bins.bin(tu) | bins.bin(tv) << 16;
  };
  // Every ray's bin and range (into arrays sized once: one loop without calls or growth checks).
  const std::size_t rays = points_B.size() + st.clear_points.size();
  if (ray_bins_.size() < rays) {
    ray_bins_.resize(rays);
    ray_ranges_.resize(rays);
  }
  std::int32_t* ray_bin = ray_bins_.data();
  float* ray_range = ray_ranges_.data();
  std::size_t kept = 0;
  int u0 = bins.count(), u1 = -1, v0 = bins.count(), v1 = -1;
  for (const std::span<const Eigen::Vector3f> points : {points_B, st.clear_points}) {
    for (const Eigen::Vector3f& p_B : points) {
      if (!p_B.allFinite()) continue;
      const Eigen::Vector3f d = st.R_SB * (p_B - o);
      const std::int32_t i = index(d);
      if (i < 0) continue;
      const int u = i & 0xffff, v = i >> 16;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      ray_bin[kept] = i;
      ray_range[kept++] = d.norm();
    }
  }
  if (kept == 0) return 0;
  const int w = u1 - u0 + 1;
  constexpr float kNoRay = std::numeric_limits<float>::infinity();
  bins_.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(v1 - v0 + 1), kNoRay);
  auto slot = [&](std::int32_t i) { return static_cast<std::size_t>(((i >> 16) - v0) * w + ((i & 0xffff) - u0)); };
  for (std::size_t k = 0; k < kept; ++k) {
    float& nearest = bins_[slot(ray_bin[k])];
    const float r = ray_range[k];
    nearest = std::min(nearest, r);  // a minss: no branch to mispredict
  }
  // Each occupied voxel's bin and range from this pose: projected once, while the sensor stays.
  View& view = view_for(o, st.R_SB, st.bin_rad);
  for (std::size_t k = 0; k < occupied_codes_.size(); ++k) {
    if (view.bin[k] != View::kStale) continue;
    const Eigen::Vector3f d = st.R_SB * (occupied_centres_[k] - o);
    view.bin[k] = index(d);
    view.range[k] = d.norm();
  }
  std::size_t cleared = 0;
  for (std::size_t k = 0; k < occupied_codes_.size(); ++k) {
    const std::int32_t i = view.bin[k];
    if (i < 0) continue;
    const int u = i & 0xffff, v = i >> 16;
    if (u < u0 || u > u1 || v < v0 || v > v1) continue;  // no ray there
    const float nearest = bins_[slot(i)];
    if (nearest == kNoRay || nearest <= view.range[k] + static_cast<float>(st.margin)) continue;
    cells_.push_back(occupied_codes_[k]);
    ++cleared;
  }
  return cleared;
}

void ScanInserter::update_leaf(octomap::OcTree& tree, octomap::OcTreeNode* leaf, bool created, std::uint64_t code,
                               float update) {
  const int before = created ? -1 : int(tree.isNodeOccupied(leaf));
  tree.updateNodeLogOdds(leaf, update);
  const int after = int(tree.isNodeOccupied(leaf));
  if (before == after) return;
  if (track_changes_) changed_.insert(code);
  if (occupied_indexed_) {
    if (after) mark_occupied(tree, code);
    else mark_free(code);
  }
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
    if (occupied_indexed_ && update > 0) mark_occupied(tree, code);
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
