#include "selfmotion/geometry/distance_query.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

namespace selfmotion::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTie = 1e-9;        // [m] distances this close count as equal
constexpr double kTouching = 1e-12;  // [m] closest pair this short: the axis enters the obstacle

Aabb bounds_of(const Segment& s) { return {s.a.cwiseMin(s.b), s.a.cwiseMax(s.b)}; }
Aabb bounds_of(const Triangle& t) { return {t.a.cwiseMin(t.b).cwiseMin(t.c), t.a.cwiseMax(t.b).cwiseMax(t.c)}; }

std::int32_t floor_div(double x, double edge) { return static_cast<std::int32_t>(std::floor(x / edge)); }

}  // namespace

// One arm part: its axis (segment or triangle), radius and label.
struct DistanceQuery::Core {
  bool triangle = false;
  Segment seg;
  Triangle tri;
  double radius = 0.0;
  ArmPart part = ArmPart::kOther;
  int priority = 0;  // lower wins a tie: the links before the arm plane
  bool regular = false;  // a triangle with area
  TriangleFrame frame;   // regular triangle: what its tests share

  ClosestPair to_point(const Vec3& x) const {
    if (!triangle) return segment_point(seg, x);
    return regular ? triangle_point_regular(tri, x) : triangle_point(tri, x);
  }
  ClosestPair to_box(const Aabb& b) const {
    if (!triangle) return segment_aabb(seg, b);
    return regular ? triangle_aabb_regular(tri, frame, b) : triangle_aabb(tri, b);
  }
  // A lower bound of to_point(x).distance, cheaper than it, for a triangle with area.
  double face_bound(const Vec3& x) const { return triangle_point_bound(tri, frame, x); }
  Aabb bounds() const { return triangle ? bounds_of(tri) : bounds_of(seg); }
  // collect_blocks' box test: the box meets the bounds widened by the radius and reach.
  bool reaches(const Aabb& box, double reach) const {
    const double r = radius + reach;
    Aabb range = bounds();
    range.lo -= Vec3::Constant(r);
    range.hi += Vec3::Constant(r);
    return !((box.lo.array() > range.hi.array()).any() || (box.hi.array() < range.lo.array()).any());
  }
  Core moved(const Eigen::Isometry3d& X) const {
    Core c = *this;
    c.seg = {X * seg.a, X * seg.b};
    c.tri = {X * tri.a, X * tri.b, X * tri.c};
    if (c.regular) c.frame = triangle_frame(c.tri);
    return c;
  }
};

double distance_to(const KnownObstacle& k, const Vec3& x) noexcept {
  using Shape = KnownObstacle::Shape;
  const Vec3 local = k.X_BO.inverse() * x;
  switch (k.shape) {
    case Shape::kSphere: return std::max(0.0, local.norm() - k.radius);
    case Shape::kCapsule:
      return std::max(0.0, segment_point({Vec3(0, 0, -0.5 * k.length), Vec3(0, 0, 0.5 * k.length)}, local).distance - k.radius);
    case Shape::kPlane: return std::max(0.0, local.z());
    case Shape::kBox: return point_aabb(local, {-k.half_size, k.half_size}).distance;
    case Shape::kCylinder: {
      const Vec3 h(k.radius, k.radius, 0.5 * k.length);
      return point_aabb(local, {-h, h}).distance;
    }
  }
  return kInf;
}

DistanceQuery::DistanceQuery(std::shared_ptr<const VoxelObstacles> voxels, std::vector<KnownObstacle> known)
    : voxels_(std::move(voxels)), known_(std::move(known)) {
  const std::size_t clusters = voxels_ ? voxels_->cluster_count() : 0;
  best_.assign(clusters + known_.size(), Best{kInf, INT_MAX, {}});
  touched_.reserve(best_.size());
  upper_.assign(clusters, kInf);
  candidates_.resize(voxels_ ? (kMaxCapsules + 1) * voxels_->block_count() : 0);
  near_blocks_.resize(candidates_.size());
}

void DistanceQuery::consider(std::uint32_t slot, const Core& core, const ClosestPair& pair,
                             const Vec3& obstacle_centre, double obstacle_radius, std::uint32_t obstacle_id,
                             double d_max) noexcept {
  Witness w;
  double d = 0.0;
  if (pair.distance > kTouching) {
    const Vec3 c = (pair.p - pair.q) / pair.distance;
    const double reach = core.radius + obstacle_radius;
    if (pair.distance > reach) {
      w.p_arm = pair.p - core.radius * c;
      w.p_obstacle = pair.q + obstacle_radius * c;
      d = pair.distance - reach;
    } else {
      w.p_arm = pair.p;
      w.p_obstacle = pair.q;
    }
  } else {
    w.p_arm = core.to_point(obstacle_centre).p;
    w.p_obstacle = obstacle_centre;
  }
  if (!(d < d_max)) return;
  Best& b = best_[slot];
  const bool better = d < b.distance - kTie || (d <= b.distance + kTie && core.priority < b.priority);
  if (!better) return;
  if (b.distance == kInf) touched_.push_back(slot);
  w.distance = d;
  w.part = core.part;
  w.obstacle_id = obstacle_id;
  b = {d, core.priority, w};
}

// The blocks within reach of one part and below d_max by their cheap bound, appended to
// candidates_ with that bound: from the map's block hash, or those of `only` when it is given.
// extra > 0 widens both (for the block lists).
void DistanceQuery::collect_blocks(const Core& core, std::uint32_t part, double d_max, double extra,
                                   const std::uint32_t* only, std::size_t only_count, std::size_t& n) noexcept {
  const VoxelObstacles& v = *voxels_;
  const double reach = core.radius + (d_max + extra);
  Aabb range = core.bounds();
  range.lo -= Vec3::Constant(reach);
  range.hi += Vec3::Constant(reach);
  // Cheap bounds first (settle_candidates makes them exact where they matter): below every voxel
  // of the block, the centre's distance less the block's half diagonal; above the nearest voxel of
  // the obstacle the block's first voxel belongs to, that voxel's centre distance.
  auto add = [&](std::uint32_t idx) {
    const VoxelObstacles::Block& blk = v.blocks()[idx];
    const Aabb& box = blk.box;
    if ((box.lo.array() > range.hi.array()).any() || (box.hi.array() < range.lo.array()).any()) return;
    const Vec3 centre = box.center();
    const double to_centre = core.triangle && core.regular ? core.face_bound(centre) : core.to_point(centre).distance;
    const double lower = to_centre - box.half_extent().norm() - core.radius;
    if (!(lower < d_max + extra)) return;
    double& upper = upper_[v.cluster_of(blk.voxel_begin)];
    upper = std::min(upper, std::max(0.0, core.to_point(v.center(blk.voxel_begin)).distance - core.radius));
    candidates_[n++] = {lower, part, idx};
  };
  if (only) {
    for (std::size_t i = 0; i < only_count; ++i) add(only[i]);
    return;
  }
  const double edge = v.super_edge();
  const std::int32_t x0 = floor_div(range.lo.x(), edge), x1 = floor_div(range.hi.x(), edge);
  const std::int32_t y0 = floor_div(range.lo.y(), edge), y1 = floor_div(range.hi.y(), edge);
  const std::int32_t z0 = floor_div(range.lo.z(), edge), z1 = floor_div(range.hi.z(), edge);
  const double cells = double(x1 - x0 + 1) * double(y1 - y0 + 1) * double(z1 - z0 + 1);
  if (cells > double(v.block_count())) {
    // A reach wider than the map: scanning the block list is cheaper than probing the hash.
    for (std::uint32_t idx = 0; idx < v.block_count(); ++idx) add(idx);
    return;
  }
  std::uint32_t first = 0, last = 0;
  for (std::int32_t z = z0; z <= z1; ++z)
    for (std::int32_t y = y0; y <= y1; ++y)
      for (std::int32_t x = x0; x <= x1; ++x)
        if (v.find_super(x, y, z, first, last))
          for (std::uint32_t idx = first; idx < last; ++idx) add(idx);
}

// Candidates and upper_ of this run, from the block lists while they hold, else from the whole
// map (and the lists made again). A block left out of a part's list is one whose cheap bound at
// the lists' pose (a lower bound of its voxels' distance, which moves by no more than the part's
// vertices do) was kSlack * 2 or more past every upper bound of its obstacles there (each rises
// by no more than kSlack) plus the band: wherever the parts are within kSlack, no voxel of it
// can be an obstacle's nearest or in its band, and settle_candidates would have dropped it.
// Fewer blocks can only loosen upper_, which keeps more candidates, never fewer.
std::size_t DistanceQuery::collect_near(const Core* cores, std::uint32_t parts, double d_max, double band) noexcept {
  constexpr double kMargin = 1e-6;  // [m] as settle_candidates'
  const VoxelObstacles& v = *voxels_;
  auto vertices = [](const Core& c) {
    return c.triangle ? std::array<Vec3, 3>{c.tri.a, c.tri.b, c.tri.c} : std::array<Vec3, 3>{c.seg.a, c.seg.b, c.seg.b};
  };
  bool hold = near_valid_ && near_parts_ == parts && near_d_max_ == d_max && near_band_ == band;
  for (std::uint32_t p = 0; p < parts && hold; ++p) {
    const NearPart& at = near_at_[p];
    hold = at.triangle == cores[p].triangle && at.radius == cores[p].radius;
    const std::array<Vec3, 3> now = vertices(cores[p]);
    for (int k = 0; k < 3 && hold; ++k) hold = (now[k] - at.vertex[k]).squaredNorm() <= kSlack * kSlack;
  }
  std::fill(upper_.begin(), upper_.end(), kInf);
  std::size_t n = 0;
  if (hold) {
    for (std::uint32_t p = 0; p < parts; ++p)
      collect_blocks(cores[p], p, d_max, 0.0, near_blocks_.data() + near_begin_[p], near_begin_[p + 1] - near_begin_[p], n);
    return n;
  }
  // The whole map, widened by what a move of kSlack and the band could bring within reach.
  const double extra = band + kMargin + kSlack;
  for (std::uint32_t p = 0; p < parts; ++p) collect_blocks(cores[p], p, d_max, extra, nullptr, 0, n);
  std::uint32_t listed = 0;
  for (std::uint32_t p = 0; p < parts; ++p) {
    near_begin_[p] = listed;
    near_at_[p] = {cores[p].triangle, vertices(cores[p]), cores[p].radius};
    for (std::size_t i = 0; i < n; ++i) {
      const Candidate& c = candidates_[i];
      if (c.part != p) continue;
      const VoxelObstacles::Block& blk = v.blocks()[c.block];
      double threshold = -kInf;
      for (std::uint32_t k = blk.cluster_begin; k < blk.cluster_end; ++k)
        threshold = std::max(threshold, upper_[v.block_clusters()[k]]);
      if (c.bound < threshold + band + kMargin + 2 * kSlack) near_blocks_[listed++] = c.block;
    }
  }
  near_begin_[parts] = listed;
  near_parts_ = parts;
  near_d_max_ = d_max;
  near_band_ = band;
  near_valid_ = true;
  // This run's candidates: those the plain broad phase finds (upper_ from the wider set is lower
  // or the same: fine, as above).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Candidate c = candidates_[i];
    if (c.bound < d_max && cores[c.part].reaches(v.blocks()[c.block].box, d_max)) candidates_[kept++] = c;
  }
  return kept;
}

// Keeps the candidates that can matter, each with its exact bound (the order visit_block and
// smooth_witnesses take them in). A block none of whose obstacles' nearest (below upper_) it can
// come within `band` of, by its cheap lower bound, can neither hold a nearest voxel nor one of the
// witness band: it is dropped before its exact bound is computed. Dropping a block that cannot win
// leaves every answer as it was, bit for bit.
std::size_t DistanceQuery::settle_candidates(const Core* cores, std::size_t n, double d_max, double band) noexcept {
  constexpr double kMargin = 1e-6;  // [m] far more than kTie and the bounds' rounding
  const VoxelObstacles& v = *voxels_;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Candidate c = candidates_[i];
    const VoxelObstacles::Block& blk = v.blocks()[c.block];
    double threshold = -kInf;
    for (std::uint32_t k = blk.cluster_begin; k < blk.cluster_end; ++k)
      threshold = std::max(threshold, upper_[v.block_clusters()[k]]);
    if (!(c.bound < threshold + band + kMargin)) continue;
    const Core& core = cores[c.part];
    const double bound = core.triangle
                             ? core.to_point(blk.box.center()).distance - blk.box.half_extent().norm() - core.radius
                             : segment_aabb(core.seg, blk.box).distance - core.radius;
    if (bound < d_max) candidates_[kept++] = {bound, c.part, c.block};
  }
  return kept;
}

void DistanceQuery::visit_block(const Core& core, const Candidate& c, double d_max) noexcept {
  const VoxelObstacles& v = *voxels_;
  const VoxelObstacles::Block& blk = v.blocks()[c.block];
  auto limit = [&](std::uint32_t slot) {
    const Best& b = best_[slot];
    if (core.priority < b.priority) return std::min(d_max, b.distance + kTie);
    // Already touching: no voxel can do better, however deep it lies.
    return b.distance <= 0.0 ? -kInf : std::min(d_max, b.distance - kTie);
  };
  auto useful_at = [&](double bound) {
    for (std::uint32_t i = blk.cluster_begin; i < blk.cluster_end; ++i)
      if (bound < limit(v.block_clusters()[i])) return true;
    return false;
  };
  if (!useful_at(c.bound)) return;
  // A triangle's block bound (centre distance less the block's half diagonal) is loose: the
  // block's own distance, which no voxel in it can beat, may already say that none will do.
  if (core.triangle && core.regular && !useful_at(core.to_box(blk.box).distance - core.radius - kTie)) return;
  const double half_diagonal = 0.5 * std::sqrt(3.0) * v.resolution();
  for (std::uint32_t i = blk.voxel_begin; i < blk.voxel_end; ++i) {
    const std::uint32_t slot = v.cluster_of(i);
    const Vec3& centre = v.center(i);
    if (core.triangle && core.regular && core.face_bound(centre) - core.radius - half_diagonal >= limit(slot)) continue;
    const double bound = core.to_point(centre).distance - core.radius - half_diagonal;
    if (bound >= limit(slot)) continue;
    ++narrow_count_;
    consider(slot, core, core.to_box(v.voxel_box(i)), centre, 0.0, kVoxelObstacleId + slot, d_max);
  }
}

void DistanceQuery::run_known(const Core& core, double d_max) noexcept {
  using Shape = KnownObstacle::Shape;
  const std::uint32_t first = voxels_ ? static_cast<std::uint32_t>(voxels_->cluster_count()) : 0;
  for (std::size_t i = 0; i < known_.size(); ++i) {
    const KnownObstacle& k = known_[i];
    const std::uint32_t slot = first + static_cast<std::uint32_t>(i);
    const Vec3 centre = k.X_BO.translation();
    switch (k.shape) {
      case Shape::kSphere:
        consider(slot, core, core.to_point(centre), centre, k.radius, k.id, d_max);
        break;
      case Shape::kCapsule: {
        const Segment axis{k.X_BO * Vec3(0, 0, -0.5 * k.length), k.X_BO * Vec3(0, 0, 0.5 * k.length)};
        const ClosestPair pair = core.triangle ? triangle_segment(core.tri, axis) : segment_segment(core.seg, axis);
        consider(slot, core, pair, centre, k.radius, k.id, d_max);
        break;
      }
      case Shape::kPlane: {
        // The part's lowest vertex over the half-space z <= 0 of O.
        const Core in_O = core.moved(k.X_BO.inverse());
        const int n = in_O.triangle ? 3 : 2;
        const Vec3 v[3] = {in_O.triangle ? in_O.tri.a : in_O.seg.a, in_O.triangle ? in_O.tri.b : in_O.seg.b,
                           in_O.tri.c};
        int low = 0;
        for (int j = 1; j < n; ++j)
          if (v[j].z() < v[low].z()) low = j;
        ClosestPair pair;
        pair.p = k.X_BO * v[low];
        pair.q = k.X_BO * Vec3(v[low].x(), v[low].y(), 0.0);
        pair.distance = std::max(0.0, v[low].z());
        const Vec3 inside = k.X_BO * Vec3(v[low].x(), v[low].y(), std::min(0.0, v[low].z()) - 1.0);
        consider(slot, core, pair, inside, 0.0, k.id, d_max);
        break;
      }
      case Shape::kBox:
      case Shape::kCylinder: {
        // Axis-aligned in its own frame O: measure there, report in B.
        const Vec3 h = k.shape == Shape::kBox ? k.half_size : Vec3(k.radius, k.radius, 0.5 * k.length);
        const Core in_O = core.moved(k.X_BO.inverse());
        ClosestPair pair = in_O.to_box({-h, h});
        pair.p = k.X_BO * pair.p;
        pair.q = k.X_BO * pair.q;
        consider(slot, core, pair, centre, 0.0, k.id, d_max);
        break;
      }
    }
  }
}

void DistanceQuery::run(const ArmPose& pose, const DistanceOptions& options, DistanceResult& result) noexcept {
  for (const std::uint32_t slot : touched_) best_[slot] = Best{kInf, INT_MAX, {}};
  touched_.clear();
  narrow_count_ = 0;
  const double d_max = options.d_max;

  std::array<Core, kMaxCapsules + 1> cores;
  std::uint32_t parts = 0;
  for (int i = 0; i < pose.capsule_count && i < kMaxCapsules; ++i) {
    Core& c = cores[parts++];
    c.triangle = false;
    c.seg = pose.capsules[i].axis;
    c.radius = pose.capsules[i].radius;
    c.part = pose.capsules[i].part;
    c.priority = 0;
  }
  if (pose.has_plane) {
    Core& c = cores[parts++];
    c.triangle = true;
    c.tri = pose.plane;
    c.radius = pose.plane_radius;
    c.part = ArmPart::kArmPlane;
    c.priority = 1;
    c.regular = !is_degenerate(c.tri);
    if (c.regular) c.frame = triangle_frame(c.tri);
  }

  std::size_t candidates = 0;
  if (voxels_ && voxels_->voxel_count() > 0) {
    const double band = options.witness_band_voxels > 0 ? options.witness_band_voxels * voxels_->resolution() : 0.0;
    std::size_t n = collect_near(cores.data(), parts, d_max, band);
    n = settle_candidates(cores.data(), n, d_max, band);
    // Ties in the bound go by part and block: the order does not depend on which were dropped.
    std::sort(candidates_.begin(), candidates_.begin() + static_cast<std::ptrdiff_t>(n),
              [](const Candidate& a, const Candidate& b) {
                if (a.bound != b.bound) return a.bound < b.bound;
                return a.part != b.part ? a.part < b.part : a.block < b.block;
              });
    for (std::size_t i = 0; i < n; ++i) visit_block(cores[candidates_[i].part], candidates_[i], d_max);
    candidates = n;
  }
  for (std::uint32_t p = 0; p < parts; ++p) run_known(cores[p], d_max);

  const int k = std::clamp(options.max_witnesses, 0, kMaxWitnesses);
  const auto nearer = [this](std::uint32_t a, std::uint32_t b) { return best_[a].distance < best_[b].distance; };
  const auto keep = touched_.begin() + std::min<std::ptrdiff_t>(std::max(k, 1), static_cast<std::ptrdiff_t>(touched_.size()));
  std::partial_sort(touched_.begin(), keep, touched_.end(), nearer);
  result.min_distance = touched_.empty() ? d_max : best_[touched_.front()].distance;
  result.count = std::min(k, static_cast<int>(touched_.size()));
  for (int i = 0; i < result.count; ++i) result.witnesses[i] = best_[touched_[i]].witness;
  if (options.witness_band_voxels > 0 && candidates > 0)
    smooth_witnesses(cores.data(), candidates, options.witness_band_voxels * voxels_->resolution(), result);
}

void DistanceQuery::smooth_witnesses(const Core* cores, std::size_t candidates, double band,
                                     DistanceResult& result) noexcept {
  const VoxelObstacles& v = *voxels_;
  // The map's witnesses not touching, each with its sums; the reach of the farthest band.
  struct Sum {
    std::uint32_t slot;
    int witness;
    Vec3 direction, arm;
    double weight;
  };
  std::array<Sum, kMaxWitnesses> sums;
  int n = 0;
  double reach = -kInf;
  const auto clusters = static_cast<std::uint32_t>(v.cluster_count());
  for (int i = 0; i < result.count; ++i) {
    const Witness& w = result.witnesses[i];
    const std::uint32_t slot = w.obstacle_id - kVoxelObstacleId;
    if (w.obstacle_id < kVoxelObstacleId || slot >= clusters || !(w.distance > 0)) continue;
    sums[n++] = {slot, i, Vec3::Zero(), Vec3::Zero(), 0.0};
    reach = std::max(reach, w.distance + band);
  }
  if (n == 0) return;
  const double half_diagonal = 0.5 * std::sqrt(3.0) * v.resolution();
  for (std::size_t c = 0; c < candidates; ++c) {
    const Candidate& cand = candidates_[c];
    if (cand.bound >= reach) break;  // sorted by bound
    const Core& core = cores[cand.part];
    const VoxelObstacles::Block& blk = v.blocks()[cand.block];
    // Only a block holding a witnessed obstacle, seen from the part that witnessed it, adds to
    // a sum: the others are passed over whole, not voxel by voxel.
    bool summed = false;
    for (std::uint32_t k = blk.cluster_begin; k < blk.cluster_end && !summed; ++k)
      for (int j = 0; j < n && !summed; ++j)
        summed = sums[j].slot == v.block_clusters()[k] && result.witnesses[sums[j].witness].part == core.part;
    if (!summed) continue;
    // The arm plane's loose block bound, as in visit_block: the block's own distance first.
    const bool plane = core.triangle && core.regular;
    if (plane && core.to_box(blk.box).distance - core.radius - kTie >= reach) continue;
    for (std::uint32_t i = blk.voxel_begin; i < blk.voxel_end; ++i) {
      const std::uint32_t slot = v.cluster_of(i);
      Sum* sum = nullptr;
      for (int j = 0; j < n && !sum; ++j)
        if (sums[j].slot == slot && result.witnesses[sums[j].witness].part == core.part) sum = &sums[j];
      if (!sum) continue;
      const Witness& w = result.witnesses[sum->witness];
      const double limit = w.distance + band;
      // The arm plane's cheap bound only: its exact point distance, a link's prefilter, would turn
      // away few of the voxels this close and cost a third of the box distance that follows.
      if (plane ? core.face_bound(v.center(i)) - core.radius - half_diagonal >= limit
                : core.to_point(v.center(i)).distance - core.radius - half_diagonal >= limit)
        continue;
      const ClosestPair pair = core.to_box(v.voxel_box(i));
      if (!(pair.distance > core.radius + kTouching)) continue;
      const double d = pair.distance - core.radius;
      if (d >= limit) continue;
      const double weight = std::clamp(1.0 - (d - w.distance) / band, 0.0, 1.0);
      const Vec3 c_k = (pair.p - pair.q) / pair.distance;
      sum->direction += weight * c_k;
      sum->arm += weight * (pair.p - core.radius * c_k);
      sum->weight += weight;
    }
  }
  for (int j = 0; j < n; ++j) {
    const Sum& s = sums[j];
    const double norm = s.direction.norm();
    if (!(s.weight > 0) || !(norm > 1e-9)) continue;
    Witness& w = result.witnesses[s.witness];
    w.p_arm = s.arm / s.weight;
    w.p_obstacle = w.p_arm - w.distance * (s.direction / norm);
  }
}

}  // namespace selfmotion::geometry
