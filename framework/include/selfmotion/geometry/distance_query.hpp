// DistanceQuery: the arm's distance to every distinct obstacle near it, exact against the
// voxels-as-cubes model (a voxel counts as its whole cube, so no distance is ever overstated:
// AVOIDANCE.md §5), and against known scene primitives.
//
// Method. Broad phase: for each arm part (capsules, the thickened triangle S-E-W) the blocks
// of VoxelObstacles within reach (radius + d_max) are looked up in the block hash and given a
// lower bound (exact segment-box for capsules, a bounding-sphere bound for the triangle).
// Candidates are visited in increasing bound; a block is skipped when it cannot improve any of
// the obstacles it touches, a voxel when its centre-distance bound cannot improve its
// obstacle. Narrow phase: exact segment-box and triangle-box distances (primitives.hpp). One
// witness per obstacle (the part and points of its minimum; a link wins over the arm plane on
// a tie), the K nearest reported in increasing distance.
//
// From one run to the next (an arm moves little in a cycle) the broad phase keeps, per part, the
// blocks that could matter (a Verlet list): every block that could hold an obstacle's nearest
// voxel or one of its witness band while no vertex of any part is farther than kSlack from where
// it was when the lists were made. Until then a run looks only at those; the answer is the one a
// fresh query gives, bit for bit (the blocks left out could not have changed it).
//
// Witness points: p_arm on the arm's surface and p_obstacle on the obstacle, so
// (p_arm - p_obstacle) / distance points away from the obstacle. Touching or penetrating
// (distance 0): p_arm is the point on the part's axis (segment or triangle) and p_obstacle the
// obstacle point nearest it (the voxel centre when the axis enters the voxel), so the pair
// still points away from the obstacle.
//
// Construction allocates every buffer run() needs (not real-time). run() is real-time safe: no
// allocation, no exceptions, no locks; one run() at a time per DistanceQuery.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/geometry/voxel_obstacles.hpp"

namespace selfmotion::geometry {

using arm::kMaxWitnesses;  // selfmotion/arm/arm_part.hpp, shared with control
// Witness obstacle ids: a known obstacle reports its own id (the scene's), voxel obstacle k
// (a connected component of the map, numbered per map) reports kVoxelObstacleId + k.
inline constexpr std::uint32_t kVoxelObstacleId = 0x80000000u;

// A primitive of the scene, in its own frame O (the scene library's conventions): a box's
// edges along O's axes, a capsule's and a cylinder's axis along O's z, a plane the half-space
// z <= 0 of O. A cylinder is measured as its bounding box in O, which can understate the
// distance near its rim by up to (sqrt(2) - 1) radius and never overstates it.
struct KnownObstacle {
  enum class Shape { kBox, kSphere, kCapsule, kCylinder, kPlane };
  Shape shape = Shape::kBox;
  std::uint32_t id = 0;
  std::string name;
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
  Vec3 half_size = Vec3::Zero();  // box
  double radius = 0.0;            // sphere, capsule, cylinder
  double length = 0.0;            // capsule (between the caps' centres), cylinder
};

// Distance from x to the obstacle's surface, 0 inside (a cylinder as its bounding box).
double distance_to(const KnownObstacle& obstacle, const Vec3& x) noexcept;

struct Witness {
  Vec3 p_arm = Vec3::Zero();
  Vec3 p_obstacle = Vec3::Zero();
  double distance = 0.0;
  ArmPart part = ArmPart::kOther;
  std::uint32_t obstacle_id = 0;
};

struct DistanceResult {
  double min_distance = 0.0;  // d_max when nothing is nearer than d_max
  int count = 0;              // valid witnesses, nearest first
  std::array<Witness, kMaxWitnesses> witnesses{};
};

struct DistanceOptions {
  double d_max = 0.2;  // [m] report range: obstacles at d_max or farther are not reported
  int max_witnesses = kMaxWitnesses;
  // The direction of a map obstacle's witness from the surface near its minimum, not from one
  // voxel (0: the nearest voxel's own pair). A voxelised surface is a staircase: the nearest
  // cube's corner or edge points up to 55 deg off the surface it samples, and which cube is
  // nearest jumps as the arm moves. With a band b (this many voxel edges), every voxel of the
  // obstacle within d + b of the same arm part, at distance d_k along unit direction c_k from arm
  // point a_k, weighs w_k = 1 - (d_k - d) / b; the witness keeps its distance d and part, its
  // p_arm becomes sum w_k a_k / sum w_k and its p_obstacle lies d from there against
  // normalise(sum w_k c_k). The weights fall to 0 at the band's edge, so the direction changes
  // continuously with the arm's pose. A touching witness (d = 0) keeps its own pair.
  double witness_band_voxels = 0.0;
};

class DistanceQuery {
 public:
  // voxels may be null (known obstacles only).
  DistanceQuery(std::shared_ptr<const VoxelObstacles> voxels, std::vector<KnownObstacle> known);

  void run(const ArmPose& pose, const DistanceOptions& options, DistanceResult& result) noexcept;

  // How far a part's vertex may move before the block lists are made again.
  static constexpr double kSlack = 0.005;  // [m]

  const VoxelObstacles* voxels() const noexcept { return voxels_.get(); }
  const std::vector<KnownObstacle>& known() const noexcept { return known_; }
  // Voxels whose cube was measured exactly in the last run (for benchmarks).
  std::size_t last_narrow_phase_count() const noexcept { return narrow_count_; }

 private:
  struct Core;
  struct Best {
    double distance;
    int priority;
    Witness witness;
  };
  struct Candidate {
    double bound;
    std::uint32_t part;
    std::uint32_t block;
  };
  void consider(std::uint32_t slot, const Core& core, const ClosestPair& pair, const Vec3& obstacle_centre,
                double obstacle_radius, std::uint32_t obstacle_id, double d_max) noexcept;
  void collect_blocks(const Core& core, std::uint32_t part, double d_max, double extra, const std::uint32_t* only,
                      std::size_t only_count, std::size_t& n) noexcept;
  std::size_t collect_near(const Core* cores, std::uint32_t parts, double d_max, double band) noexcept;
  std::size_t settle_candidates(const Core* cores, std::size_t n, double d_max, double band) noexcept;
  void visit_block(const Core& core, const Candidate& c, double d_max) noexcept;
  void run_known(const Core& core, double d_max) noexcept;
  void smooth_witnesses(const Core* cores, std::size_t candidates, double band, DistanceResult& result) noexcept;

  std::shared_ptr<const VoxelObstacles> voxels_;
  std::vector<KnownObstacle> known_;
  std::vector<Best> best_;                // per obstacle: voxel clusters, then known obstacles
  std::vector<std::uint32_t> touched_;    // obstacles with a finite best this run
  std::vector<Candidate> candidates_;
  std::vector<double> upper_;             // per voxel cluster: a bound its nearest is below, this run
  // The block lists: made at these vertices (segment a, b or triangle a, b, c per part), radii
  // and options; part p's blocks are near_blocks_[near_begin_[p] .. near_begin_[p + 1]).
  struct NearPart {
    bool triangle = false;
    std::array<Vec3, 3> vertex;
    double radius = 0.0;
  };
  bool near_valid_ = false;
  std::uint32_t near_parts_ = 0;
  double near_d_max_ = 0.0, near_band_ = 0.0;
  std::array<NearPart, kMaxCapsules + 1> near_at_;
  std::array<std::uint32_t, kMaxCapsules + 2> near_begin_{};
  std::vector<std::uint32_t> near_blocks_;
  std::size_t narrow_count_ = 0;
};

}  // namespace selfmotion::geometry
