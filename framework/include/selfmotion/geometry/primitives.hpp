// Exact closest points between the convex pieces the distance monitor works with: points,
// segments (capsule axes), triangles (the arm plane S-E-W) and axis-aligned boxes (voxels).
//
// Every function returns the closest pair (p on the first argument, q on the second) and its
// distance |p - q|; where the two touch or overlap the distance is 0 and p, q is one pair of
// touching points (for the box overlap cases, see each function). Thickened shapes (a capsule is
// a segment plus a radius) subtract the radius in the caller.
//
// All functions are real-time safe: no allocation, no exceptions, no locks. Thread-safe.
#pragma once

#include <Eigen/Core>

#include <array>

namespace selfmotion::geometry {

using Vec3 = Eigen::Vector3d;

struct Aabb {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  Vec3 center() const { return 0.5 * (lo + hi); }
  Vec3 half_extent() const { return 0.5 * (hi - lo); }
};

struct Segment {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
};

struct Triangle {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  Vec3 c = Vec3::Zero();
};

struct ClosestPair {
  Vec3 p = Vec3::Zero();  // on the first shape
  Vec3 q = Vec3::Zero();  // on the second shape
  double distance = 0.0;
};

// q = the box point nearest p (p itself when inside).
ClosestPair point_aabb(const Vec3& p, const Aabb& box) noexcept;

// p = the segment point nearest x; q = x.
ClosestPair segment_point(const Segment& s, const Vec3& x) noexcept;

// p = the triangle point nearest x; q = x (Ericson, Real-Time Collision Detection, 5.1.5).
ClosestPair triangle_point(const Triangle& t, const Vec3& x) noexcept;
// The same for a triangle known to have area (is_degenerate false), without that check.
ClosestPair triangle_point_regular(const Triangle& t, const Vec3& x) noexcept;
// Collinear or coincident corners (relative to the triangle's size).
bool is_degenerate(const Triangle& t) noexcept;

// p on s1, q on s2 (Ericson 5.1.9).
ClosestPair segment_segment(const Segment& s1, const Segment& s2) noexcept;

// p on the triangle, q on the segment; where the segment crosses the triangle, p = q there.
ClosestPair triangle_segment(const Triangle& t, const Segment& s) noexcept;

// Segment against box. Overlapping: distance 0 and p = q, a segment point inside the box.
// The squared distance from the box along the segment is convex and C1
// in the segment parameter; its derivative is monotone and linear between the points where the
// segment crosses a slab plane, so the minimiser is found exactly among those pieces.
ClosestPair segment_aabb(const Segment& s, const Aabb& box) noexcept;

// True when the closed triangle and the closed box share a point (separating-axis test of
// Akenine-Moeller, 13 axes).
bool triangle_aabb_overlap(const Triangle& t, const Aabb& box) noexcept;

// Triangle against box. Disjoint convex polytopes are closest at a vertex-face or an edge-edge
// pair, so the distance is the least of the three triangle edges against the box and the eight
// box corners against the triangle. Overlapping: distance 0, p = the triangle point nearest the
// box centre, q = the box centre (so p - q still says which side the triangle is on).
ClosestPair triangle_aabb(const Triangle& t, const Aabb& box) noexcept;
// The same for a triangle known to have area (is_degenerate false).
ClosestPair triangle_aabb_regular(const Triangle& t, const Aabb& box) noexcept;

// What the tests of one triangle with area share, for a caller that tests it against many
// points or boxes: its unit normal and, in its plane, its edges' unit normals pointing out
// (edges ab, bc, ca) with their offsets: edge_normal[e].dot(x) > edge_offset[e] when x lies
// beyond edge e's line.
struct TriangleFrame {
  Vec3 normal = Vec3::Zero();
  std::array<Vec3, 3> edge_normal{};
  std::array<double, 3> edge_offset{};
};
TriangleFrame triangle_frame(const Triangle& t) noexcept;  // t with area
// A lower bound of triangle_point(t, x).distance at a fraction of its cost: x's distance to the
// plane and, in the plane, how far x lies beyond the farthest edge line; exact where x's nearest
// triangle point is on the face or an edge, low in the corners' regions; less 1e-9 m, so that
// rounding never lifts it over the true distance.
double triangle_point_bound(const Triangle& t, const TriangleFrame& f, const Vec3& x) noexcept;
// triangle_aabb_regular(t, box), bit for bit, with t's frame given; it also skips an edge whose
// distance from the box, measured across the plane and across the edge's line, cannot win.
ClosestPair triangle_aabb_regular(const Triangle& t, const TriangleFrame& f, const Aabb& box) noexcept;

// Squared distance from a point to a box (no closest point), the cheapest bound there is.
inline double point_aabb_squared(const Vec3& p, const Aabb& box) noexcept {
  const Vec3 d = (box.lo - p).cwiseMax(p - box.hi).cwiseMax(0.0);
  return d.squaredNorm();
}

}  // namespace selfmotion::geometry
