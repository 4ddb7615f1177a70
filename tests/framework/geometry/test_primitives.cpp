// The closest-point primitives against independent oracles: FCL's GJK on the same shapes, a
// ternary search along the segment (the box distance is convex along it), and dense sampling.
#include <gtest/gtest.h>

#include <random>

#include "fcl_oracle.hpp"
#include "selfmotion/geometry/primitives.hpp"

namespace sg = selfmotion::geometry;
using sg::Vec3;

namespace {

struct Rng {
  std::mt19937_64 gen{12345};
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Vec3 point(double r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
  sg::Aabb box() {
    const Vec3 c = point(0.3);
    const Vec3 h(uniform(0.002, 0.2), uniform(0.002, 0.2), uniform(0.002, 0.2));
    return {c - h, c + h};
  }
};

// Own point-box distance, written out per axis.
double point_box(const Vec3& p, const sg::Aabb& b) {
  double s = 0;
  for (int i = 0; i < 3; ++i) {
    const double e = p[i] < b.lo[i] ? b.lo[i] - p[i] : (p[i] > b.hi[i] ? p[i] - b.hi[i] : 0.0);
    s += e * e;
  }
  return std::sqrt(s);
}

double ternary_segment_box(const sg::Segment& s, const sg::Aabb& b) {
  double lo = 0, hi = 1;
  auto f = [&](double t) { return point_box(s.a + t * (s.b - s.a), b); };
  for (int i = 0; i < 200; ++i) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    if (f(m1) < f(m2)) hi = m2; else lo = m1;
  }
  return std::min({f(0.5 * (lo + hi)), f(0.0), f(1.0)});
}

double sampled_triangle_box(const sg::Triangle& t, const sg::Aabb& b, int n) {
  double best = 1e9;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      best = std::min(best, point_box(t.a + u * (t.b - t.a) + v * (t.c - t.a), b));
    }
  return best;
}

}  // namespace

TEST(SegmentAabb, MatchesTernarySearchAndFcl) {
  Rng rng;
  int touching = 0;
  for (int k = 0; k < 3000; ++k) {
    const sg::Aabb b = rng.box();
    const sg::Segment s{rng.point(0.5), rng.point(0.5)};
    const sg::ClosestPair r = sg::segment_aabb(s, b);
    const double truth = ternary_segment_box(s, b);
    ASSERT_NEAR(r.distance, truth, 1e-9) << "case " << k;
    const double fcl = oracle::box_capsule(b.lo, b.hi, s.a, s.b, 0.01);
    if (fcl > 0) {
      ASSERT_NEAR(r.distance, fcl + 0.01, 2e-6) << "case " << k;
    } else {
      ASSERT_LE(r.distance, 0.01 + 1e-9) << "case " << k;
    }
    // The pair lies on the shapes and spans the distance.
    EXPECT_LT(sg::segment_point(s, r.p).distance, 1e-12);
    EXPECT_LT(point_box(r.q, b), 1e-12);
    EXPECT_NEAR((r.p - r.q).norm(), r.distance, 1e-12);
    touching += r.distance == 0.0;
  }
  EXPECT_GT(touching, 50);  // the random set covers overlaps too
}

TEST(SegmentAabb, AxisParallelAndDegenerateSegments) {
  const sg::Aabb b{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  // Parallel to a face, above it: the face distance all along.
  EXPECT_NEAR(sg::segment_aabb({Vec3(-0.5, 0.5, 1.3), Vec3(1.5, 0.5, 1.3)}, b).distance, 0.3, 1e-15);
  // Parallel to an edge, beyond it diagonally.
  EXPECT_NEAR(sg::segment_aabb({Vec3(1.3, 1.4, -2), Vec3(1.3, 1.4, 3)}, b).distance, 0.5, 1e-15);
  // A point.
  EXPECT_NEAR(sg::segment_aabb({Vec3(2, 2, 2), Vec3(2, 2, 2)}, b).distance, std::sqrt(3.0), 1e-15);
  // Passing a corner diagonally: closest to the corner (1, 1, 1) at t = 0.5.
  const sg::ClosestPair c = sg::segment_aabb({Vec3(2, 1, 1), Vec3(1, 2, 1)}, b);
  EXPECT_NEAR(c.distance, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR((c.q - Vec3(1, 1, 1)).norm(), 0.0, 1e-15);
}

TEST(TriangleAabb, MatchesFclAndSampling) {
  Rng rng;
  int overlapping = 0, regular = 0;
  double max_fcl_error = 0;
  for (int k = 0; k < 2000; ++k) {
    const sg::Aabb b = rng.box();
    const sg::Triangle t{rng.point(0.5), rng.point(0.5), rng.point(0.5)};
    const sg::ClosestPair r = sg::triangle_aabb(t, b);
    const double truth = oracle::triangle_box_minkowski(b.lo, b.hi, t.a, t.b, t.c);
    ASSERT_NEAR(r.distance, truth, 1e-9) << "case " << k;
    if (!sg::is_degenerate(t)) {
      ASSERT_NEAR(sg::triangle_aabb_regular(t, b).distance, truth, 1e-9) << "case " << k;
      ++regular;
    }
    max_fcl_error = std::max(max_fcl_error, std::abs(oracle::box_triangle_fcl(b.lo, b.hi, t.a, t.b, t.c, 0.0) - truth));
    const double sampled = sampled_triangle_box(t, b, 60);
    ASSERT_LE(r.distance, sampled + 1e-12) << "case " << k;
    if (r.distance > 0) {
      EXPECT_LT(sg::triangle_point(t, r.p).distance, 1e-9);
      EXPECT_LT(point_box(r.q, b), 1e-12);
      EXPECT_NEAR((r.p - r.q).norm(), r.distance, 1e-12);
    }
    overlapping += r.distance == 0.0;
  }
  EXPECT_GT(overlapping, 50);
  EXPECT_GT(regular, 1900);
  RecordProperty("fcl_triangle_box_max_error_m", std::to_string(max_fcl_error));
  std::printf("FCL GJK triangle-box: largest error %.3g m over 2000 random pairs\n", max_fcl_error);
}

// triangle_aabb_regular skips candidates that cannot be nearer: its answer is triangle_aabb's,
// bit for bit (distance and both points), on random pairs and on the monitor's case, 5 mm
// voxels near an arm-sized triangle, some of them level with an edge or a corner.
TEST(TriangleAabb, TheRegularVariantIsTheGeneralOneBitForBit) {
  Rng rng;
  int pruned_cases = 0;
  auto same = [](const sg::ClosestPair& a, const sg::ClosestPair& b) {
    return a.distance == b.distance && a.p == b.p && a.q == b.q;
  };
  for (int k = 0; k < 20000; ++k) {
    sg::Triangle t;
    sg::Aabb b;
    if (k % 2) {
      t = {rng.point(0.5), rng.point(0.5), rng.point(0.5)};
      b = rng.box();
    } else {
      // Voxels by a corner, by the face, and just beyond an edge's line (where the pruning by
      // the edge lines works).
      t = {rng.point(0.4), rng.point(0.4), rng.point(0.4)};
      const Vec3 out = (t.b - t.a).cross((t.b - t.a).cross(t.c - t.a)).normalized();  // away from c
      const Vec3 near = k % 6 == 0   ? Vec3(t.a + rng.point(0.03))
                        : k % 6 == 2 ? Vec3(0.5 * (t.a + t.b) + rng.uniform(0.0, 0.04) * out + rng.point(0.02))
                                     : Vec3((t.a + t.b + t.c) / 3.0 + rng.point(0.06));
      const Vec3 c = (near / 0.005).array().round().matrix() * 0.005;  // on the voxel grid
      b = {c - Vec3::Constant(0.0025), c + Vec3::Constant(0.0025)};
    }
    if (sg::is_degenerate(t)) continue;
    const sg::ClosestPair general = sg::triangle_aabb(t, b), regular = sg::triangle_aabb_regular(t, b);
    ASSERT_TRUE(same(general, regular)) << "case " << k << ": " << general.distance << " against " << regular.distance;
    pruned_cases += general.distance > 0;
  }
  EXPECT_GT(pruned_cases, 15000);
}

// The cheap bound against Ericson's exact closest point: never above it, and equal to it (but
// for its 1e-9 m margin) wherever the nearest point is on the face or an edge, not a corner.
TEST(TrianglePointBound, IsBelowTheDistanceAndExactOffTheCorners) {
  Rng rng;
  int exact_cases = 0;
  for (int k = 0; k < 20000; ++k) {
    const sg::Triangle t{rng.point(0.4), rng.point(0.4), rng.point(0.4)};
    if (sg::is_degenerate(t)) continue;
    const sg::TriangleFrame f = sg::triangle_frame(t);
    const Vec3 x = rng.point(0.6);
    const sg::ClosestPair exact = sg::triangle_point(t, x);
    const double bound = sg::triangle_point_bound(t, f, x);
    ASSERT_LE(bound, exact.distance) << "case " << k;
    const bool at_corner = exact.p == t.a || exact.p == t.b || exact.p == t.c;
    if (!at_corner) {
      ASSERT_NEAR(bound, exact.distance, 2e-9) << "case " << k;
      ++exact_cases;
    }
  }
  EXPECT_GT(exact_cases, 5000);
}

TEST(TriangleAabb, AnalyticCases) {
  const sg::Aabb b{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  // A large triangle 0.25 above the top face: face-to-face.
  EXPECT_NEAR(sg::triangle_aabb({Vec3(-5, -5, 1.25), Vec3(5, -5, 1.25), Vec3(0, 5, 1.25)}, b).distance, 0.25, 1e-14);
  // A box corner under the triangle's interior: vertex-face.
  const sg::Triangle tilted{Vec3(3, 0, 0), Vec3(0, 3, 0), Vec3(0, 0, 3)};  // plane x + y + z = 3
  const sg::ClosestPair c = sg::triangle_aabb(tilted, b);
  EXPECT_NEAR(c.distance, 0.0, 1e-14);  // the corner (1, 1, 1) lies on it
  const sg::Triangle lifted{Vec3(4, 0, 0), Vec3(0, 4, 0), Vec3(0, 0, 4)};
  EXPECT_NEAR(sg::triangle_aabb(lifted, b).distance, 1.0 / std::sqrt(3.0), 1e-14);
  // A box edge piercing the triangle, with every triangle vertex outside the box.
  const sg::Triangle pierced{Vec3(0.5, -3, 0.5), Vec3(0.5, 3, 3), Vec3(0.5, 3, -3)};
  EXPECT_TRUE(sg::triangle_aabb_overlap(pierced, b));
  EXPECT_EQ(sg::triangle_aabb(pierced, b).distance, 0.0);
  // Degenerate (collinear) triangle: its segment's distance.
  const sg::Triangle line{Vec3(2, 0.5, 0.5), Vec3(3, 0.5, 0.5), Vec3(4, 0.5, 0.5)};
  EXPECT_NEAR(sg::triangle_aabb(line, b).distance, 1.0, 1e-14);
}

TEST(SegmentSegment, MatchesNestedTernarySearch) {
  Rng rng;
  for (int k = 0; k < 500; ++k) {
    const sg::Segment s1{rng.point(0.5), rng.point(0.5)}, s2{rng.point(0.5), rng.point(0.5)};
    const sg::ClosestPair r = sg::segment_segment(s1, s2);
    auto inner = [&](const Vec3& x) { return sg::segment_point(s2, x).distance; };  // convex in s
    double lo = 0, hi = 1;
    auto f = [&](double t) { return inner(s1.a + t * (s1.b - s1.a)); };
    for (int i = 0; i < 200; ++i) {
      const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
      if (f(m1) < f(m2)) hi = m2; else lo = m1;
    }
    ASSERT_NEAR(r.distance, f(0.5 * (lo + hi)), 1e-9) << "case " << k;
  }
}

TEST(TriangleSegment, MatchesFclCapsule) {
  Rng rng;
  for (int k = 0; k < 1000; ++k) {
    const sg::Triangle t{rng.point(0.5), rng.point(0.5), rng.point(0.5)};
    const sg::Segment s{rng.point(0.5), rng.point(0.5)};
    const sg::ClosestPair r = sg::triangle_segment(t, s);
    const double length = (s.b - s.a).norm();
    const fcl::Capsuled capsule(0.01, length);
    fcl::Transform3d tc = fcl::Transform3d::Identity();
    tc.translation() = 0.5 * (s.a + s.b);
    tc.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), (s.b - s.a) / length).toRotationMatrix();
    const auto tri = oracle::triangle_mesh(t.a, t.b, t.c);
    const double fcl = oracle::fcl_distance(*tri, fcl::Transform3d::Identity(), capsule, tc);
    const double expected = fcl > 0 ? fcl + 0.01 : -1;
    if (expected > 0) {
      ASSERT_NEAR(r.distance, expected, 2e-6) << "case " << k;
    } else {
      ASSERT_LE(r.distance, 0.01 + 1e-9) << "case " << k;
    }
  }
}
