// The tests' independent oracles for the geometry library: FCL 0.7 on primitives (a voxel as an
// fcl::Box, a capsule as an fcl::Capsule; FCL reports -1 for overlapping shapes, these helpers
// return 0 then), and for triangles a Minkowski-difference enumeration (FCL's GJK against a
// one-triangle mesh errs by up to a millimetre).
#pragma once

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>

#include <Eigen/Geometry>

namespace oracle {

inline fcl::DistanceRequestd request() {
  fcl::DistanceRequestd r;
  r.enable_nearest_points = false;
  r.gjk_solver_type = fcl::GST_INDEP;
  r.distance_tolerance = 1e-10;
  return r;
}

inline double fcl_distance(const fcl::CollisionGeometryd& a, const fcl::Transform3d& ta,
                           const fcl::CollisionGeometryd& b, const fcl::Transform3d& tb) {
  fcl::DistanceResultd result;
  const double d = fcl::distance(&a, ta, &b, tb, request(), result);
  return std::max(d, 0.0);
}

// An axis-aligned box as FCL geometry and pose.
inline double box_capsule(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, double radius) {
  const fcl::Boxd box(hi - lo);
  fcl::Transform3d tb = fcl::Transform3d::Identity();
  tb.translation() = 0.5 * (lo + hi);
  const double length = (b - a).norm();
  const fcl::Capsuled capsule(radius, length);
  fcl::Transform3d tc = fcl::Transform3d::Identity();
  tc.translation() = 0.5 * (a + b);
  if (length > 0) tc.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a) / length).toRotationMatrix();
  return fcl_distance(box, tb, capsule, tc);
}

// A one-triangle mesh (FCL has no TriangleP distance against boxes or capsules).
inline std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> triangle_mesh(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                                 const Eigen::Vector3d& p2) {
  auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  mesh->beginModel(1, 3);
  mesh->addTriangle(p0, p1, p2);
  mesh->endModel();
  return mesh;
}

// Box against the triangle thickened by `radius`, by FCL's GJK on a one-triangle mesh. Measured
// off by up to a millimetre on random cases: a sanity check only, triangle_box_minkowski is the
// oracle.
inline double box_triangle_fcl(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p0,
                               const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, double radius) {
  const fcl::Boxd box(hi - lo);
  fcl::Transform3d tb = fcl::Transform3d::Identity();
  tb.translation() = 0.5 * (lo + hi);
  const auto tri = triangle_mesh(p0, p1, p2);
  return std::max(0.0, fcl_distance(*tri, fcl::Transform3d::Identity(), box, tb) - radius);
}

// Triangle-box distance by another route than the library's: the distance between two convex
// polytopes is the origin's distance to their Minkowski difference, the hull of the 24 points
// t_i - b_j; outside the hull its nearest point lies on a face, in the triangle of some three
// of those points, so the least point-triangle distance over all 2024 triples is exact. The
// point-triangle distance here projects onto the plane (not the library's Voronoi regions).
// Overlap (origin inside the hull) is FCL's collision test on the same shapes.
inline double point_segment_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((x - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (a + t * d - x).norm();
}

inline double point_triangle_by_projection(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                           const Eigen::Vector3d& c) {
  const double edges = std::min({point_segment_distance(x, a, b), point_segment_distance(x, b, c),
                                 point_segment_distance(x, c, a)});
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() < 1e-24) return edges;
  const Eigen::Vector3d u = n.normalized();
  const double h = (x - a).dot(u);
  const Eigen::Vector3d y = x - h * u;
  // Barycentric coordinates of y by signed areas.
  const double w_a = (c - b).cross(y - b).dot(n), w_b = (a - c).cross(y - c).dot(n), w_c = (b - a).cross(y - a).dot(n);
  if (w_a >= 0 && w_b >= 0 && w_c >= 0) return std::abs(h);
  return edges;
}

inline bool fcl_collide_triangle_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p0,
                                     const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

inline double triangle_box_minkowski(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p0,
                                     const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  if (fcl_collide_triangle_box(lo, hi, p0, p1, p2)) return 0.0;
  Eigen::Vector3d m[24];
  const Eigen::Vector3d t[3] = {p0, p1, p2};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 8; ++j) {
      const Eigen::Vector3d corner((j & 1) ? hi.x() : lo.x(), (j & 2) ? hi.y() : lo.y(), (j & 4) ? hi.z() : lo.z());
      m[8 * i + j] = t[i] - corner;
    }
  double best = 1e300;
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (int i = 0; i < 24; ++i)
    for (int j = i + 1; j < 24; ++j)
      for (int k = j + 1; k < 24; ++k) best = std::min(best, point_triangle_by_projection(origin, m[i], m[j], m[k]));
  return best;
}

}  // namespace oracle

#include <fcl/narrowphase/collision.h>

inline bool oracle::fcl_collide_triangle_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                             const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& p2) {
  const fcl::Boxd box(hi - lo);
  fcl::Transform3d tb = fcl::Transform3d::Identity();
  tb.translation() = 0.5 * (lo + hi);
  const auto tri = triangle_mesh(p0, p1, p2);
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd result;
  fcl::collide(tri.get(), fcl::Transform3d::Identity(), &box, tb, request, result);
  return result.isCollision();
}
