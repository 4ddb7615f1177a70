// ScanInserter: batched ray-casting insertion of one point cloud into an OctoMap OcTree.
//
// Semantics: those of OcTree::insertPointCloud(scan, origin, max_range, lazy_eval = false,
// discretize = true), OctoMap's own discretised insertion: the points become the centres of
// their voxels, each such voxel is hit once per scan, one ray runs from the sensor origin to
// each centre and every voxel it crosses is missed once, a voxel both hit and crossed in one
// scan counts as hit, a centre beyond max_range clears its ray up to max_range without a hit;
// log-odds clamped, inner nodes the maximum of their children, collapsible nodes pruned. In
// addition a point may be marked "no hit" (the self-filter's arm points): its ray clears space
// up to its voxel's centre, the voxel itself is left alone.
//
// Why it is faster than insertPointCloud: rays are cast per endpoint voxel, not per point; the
// voxels they cross are collected in a flat array behind a small direct-mapped cache (rays from
// one origin share their first voxels), then sorted in Morton (the octree's depth-first) order
// and applied in one walk down the tree that keeps the path of the previous key, so every
// touched node is visited once and its inner value and pruning are settled once, when the walk
// leaves it.
//
// Seen-through clearing (optional, SeenThrough): rays from one sensor are far apart at range (a
// 160 x 120 camera's are 6 mm apart at 1 m, more than a 5 mm voxel), so ray casting alone leaves
// voxels of an obstacle that has moved on between the rays, for good. With it, every occupied
// voxel is also projected into the scan: the rays are binned by direction in the sensor frame
// (z along the optical axis), each bin keeping the nearest range in it, and a voxel whose bin's
// nearest range is farther than the voxel by more than `margin` was seen through: it is missed
// once, as a crossed voxel is. A bin with a nearer return (the arm in front, say) keeps the
// voxel; a bin with no ray says nothing. The rays without a return (`clear_points`) then only
// count as ranges: they are not cast, which is where most of a scan's cost went. With
// `cast_rays` false the rays of the hits are not cast either: the scan marks its hits and misses
// only the occupied voxels it saw through, at the cost of the hits and one projection per
// occupied voxel instead of one tree update per voxel every ray crosses (some 340k a 160 x 120
// scan at 5 mm). The tree then knows what is occupied, not what is free: fine for every reader
// that takes only its occupied voxels (geometry::OccupiedMap: the monitor, the planner). A
// voxel's projection from a sensor pose (its bin and range) is kept for the last four poses, so
// a still camera projects each voxel once, when it becomes occupied.
//
// Change tracking (for incremental map updates): every voxel whose state (unknown, free,
// occupied) changed is remembered until take_changes().
//
// Not real-time (OctoMap allocates nodes). One inserter per thread; it keeps its scratch.
#pragma once

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "selfmotion/geometry/key_index.hpp"

namespace selfmotion::perception {

struct InsertStats {
  std::size_t points = 0;         // finite points seen
  std::size_t hit_voxels = 0;     // distinct endpoint voxels marked hit
  std::size_t rays = 0;           // rays cast (one per distinct endpoint voxel)
  std::size_t missed_voxels = 0;  // distinct voxels marked free
  std::size_t seen_through = 0;   // occupied voxels missed by the seen-through test
};

struct SeenThrough {
  Eigen::Matrix3f R_SB = Eigen::Matrix3f::Identity();  // the tree's frame into the sensor's
  double bin_rad = 0.01;                                // direction bins, rad (a pixel and a half)
  double margin = 0.0087;                               // m: farther than this past the voxel
  std::span<const Eigen::Vector3f> clear_points;        // rays without a return, ends in the tree's frame
  bool cast_rays = true;                                // false: no ray is cast, the test alone clears
};

// The seen-through test's direction bins along one image axis: bin(t) for a direction whose
// angle from the optical axis has tangent t (|t| <= kMaxTan, some +-89 deg) is
// floor((atan(t) + n * bin_rad / 2) / bin_rad), clamped to [0, n), in float arithmetic:
// reference_bin(). bin() gives the same index without the arc tangent where rays of a camera
// mostly lie (|t| < 1): from a table over t and the exact tangents at which reference_bin()
// steps to the next bin, found once by bisection over the floats.
class DirectionBins {
 public:
  static constexpr float kMaxTan = 57.3f;
  // bin_rad >= 1e-4 (at most 2^16 bins a side: a bin's index fits 16 bits); else
  // std::invalid_argument.
  explicit DirectionBins(double bin_rad);
  int count() const noexcept { return n_; }
  double bin_rad() const noexcept { return bin_rad_; }
  int reference_bin(float t) const noexcept;
  int bin(float t) const noexcept {
    if (!(std::abs(t) < 1.0f)) return reference_bin(t);
    // The cell below t's (rounding in t + 1 may put t one cell high): its bin, and the (at most
    // two, checked at construction) steps up to t's.
    const Cell& c = cells_[static_cast<std::size_t>(std::max(0, static_cast<int>((t + 1.0f) * kCellsPerUnit) - 1))];
    if (!two_steps_) return walk(c.bin, t);
    return c.bin + static_cast<int>(t >= c.step1) + static_cast<int>(t >= c.step2);
  }

 private:
  static constexpr int kCellsPerUnit = 512;  // table cells per unit of t: finer than a bin, 12 KB in all
  struct Cell {
    std::int32_t bin;  // reference_bin at the cell's lower edge
    float step1, step2;  // the least t of the next bin and of the one after
  };
  int walk(int k, float t) const noexcept;
  double bin_rad_;
  float bin_;
  int n_;
  bool two_steps_ = true;   // no two cells hold more than two steps
  std::vector<float> first_t_;  // [k]: the least t with reference_bin(t) >= k
  std::vector<Cell> cells_;     // over [-1, 1)
};

class ScanInserter {
 public:
  ScanInserter();

  // points_B: endpoints in the tree's frame; hit: per point, false for a ray without a hit
  // (empty: every point hits). max_range <= 0: unlimited.
  // seen_through: the seen-through clearing of this scan (null: none).
  InsertStats insert(octomap::OcTree& tree, const Eigen::Vector3d& origin_B,
                     std::span<const Eigen::Vector3f> points_B, std::span<const std::uint8_t> hit,
                     double max_range, const SeenThrough* seen_through = nullptr);

  void track_changes(bool on) { track_changes_ = on; }
  // The voxels whose state changed since the last call, and forgets them.
  void take_changes(std::vector<octomap::OcTreeKey>& keys);

 private:
  void apply(octomap::OcTree& tree, InsertStats& stats);
  // Adds to cells_ the occupied voxels this scan saw through; returns how many.
  std::size_t seen_through_cells(octomap::OcTree& tree, const Eigen::Vector3d& origin_B,
                                 std::span<const Eigen::Vector3f> points_B, const SeenThrough& st);
  void index_occupied(octomap::OcTree& tree);
  void update_leaf(octomap::OcTree& tree, octomap::OcTreeNode* leaf, bool created, std::uint64_t code, float update);
  void mark_occupied(octomap::OcTree& tree, std::uint64_t code);
  void mark_free(std::uint64_t code);

  // One sensor pose the seen-through test projected the occupied voxels from, and for each (in
  // the order of occupied_codes_) its direction bin (u | v << 16; -1: outside every bin; kStale:
  // not projected yet) and range. A still camera's scans then test each voxel with a look-up.
  struct View {
    static constexpr std::int32_t kStale = -2;
    Eigen::Vector3f origin_B;
    Eigen::Matrix3f R_SB;
    double bin_rad = 0;
    std::uint64_t last_used = 0;
    std::vector<std::int32_t> bin;
    std::vector<float> range;
  };
  static constexpr std::size_t kMaxViews = 4;  // a rig's still cameras; a moving one takes the oldest
  View& view_for(const Eigen::Vector3f& origin_B, const Eigen::Matrix3f& R_SB, double bin_rad);

  geometry::KeyIndex hits_, ends_;      // distinct endpoint voxels (packed keys)
  std::vector<std::uint64_t> hit_codes_, cells_;  // Morton codes
  std::vector<octomap::point3d> clipped_;         // ends of the rays without a hit
  std::vector<std::uint64_t> ray_cache_;
  std::vector<std::uint64_t> sort_scratch_;
  octomap::KeyRay ray_;
  bool track_changes_ = false;
  geometry::KeyIndex changed_;  // Morton codes
  // Seen-through clearing: the occupied voxels (Morton codes and centres, in step; a code's place
  // in them), their projections from recent sensor poses, and the bins' nearest ranges.
  bool occupied_indexed_ = false;
  std::vector<std::uint64_t> occupied_codes_;
  std::vector<Eigen::Vector3f> occupied_centres_;
  std::unordered_map<std::uint64_t, std::uint32_t> occupied_place_;
  std::vector<View> views_;
  std::uint64_t scans_ = 0;
  std::unique_ptr<DirectionBins> directions_;
  std::vector<float> bins_;          // nearest range per bin of the window below (infinity: no ray)
  std::vector<std::int32_t> ray_bins_;  // per ray of the scan: its bin (u | v << 16), or -1
  std::vector<float> ray_ranges_;
};

// Morton code of an octree key (x in the lowest bit of each triple: OctoMap's child order), and back.
std::uint64_t morton_code(const octomap::OcTreeKey& k) noexcept;
octomap::OcTreeKey morton_key(std::uint64_t code) noexcept;

// The packing ScanInserter uses for octree keys in hash sets (16 bits per axis).
inline std::uint64_t pack_octree_key(const octomap::OcTreeKey& k) {
  return std::uint64_t{k[0]} | (std::uint64_t{k[1]} << 16) | (std::uint64_t{k[2]} << 32);
}
inline octomap::OcTreeKey unpack_octree_key(std::uint64_t v) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(v & 0xffff), static_cast<octomap::key_type>((v >> 16) & 0xffff),
                            static_cast<octomap::key_type>((v >> 32) & 0xffff));
}

}  // namespace selfmotion::perception
