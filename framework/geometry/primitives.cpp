#include "selfmotion/geometry/primitives.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace selfmotion::geometry {
namespace {

Vec3 clamp_into(const Vec3& p, const Aabb& box) { return p.cwiseMax(box.lo).cwiseMin(box.hi); }

// Half the derivative of the squared box distance along a + t d, at t.
double slope_along(const Vec3& a, const Vec3& d, double t, const Aabb& box) {
  double g = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double x = a[i] + t * d[i];
    const double excess = x - std::clamp(x, box.lo[i], box.hi[i]);
    g += d[i] * excess;
  }
  return g;
}

ClosestPair nearer(const ClosestPair& x, const ClosestPair& y) { return y.distance < x.distance ? y : x; }

}  // namespace

ClosestPair point_aabb(const Vec3& p, const Aabb& box) noexcept {
  ClosestPair r;
  r.p = p;
  r.q = clamp_into(p, box);
  r.distance = (r.p - r.q).norm();
  return r;
}

ClosestPair segment_point(const Segment& s, const Vec3& x) noexcept {
  const Vec3 d = s.b - s.a;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp((x - s.a).dot(d) / dd, 0.0, 1.0) : 0.0;
  ClosestPair r;
  r.p = s.a + t * d;
  r.q = x;
  r.distance = (r.p - x).norm();
  return r;
}

bool is_degenerate(const Triangle& t) noexcept {
  const Vec3 n = (t.b - t.a).cross(t.c - t.a);
  const double scale = std::max({(t.b - t.a).squaredNorm(), (t.c - t.a).squaredNorm(), 1e-300});
  return n.squaredNorm() <= 1e-20 * scale * scale;
}

ClosestPair triangle_point(const Triangle& t, const Vec3& x) noexcept {
  if (is_degenerate(t)) {
    const ClosestPair ab = segment_point({t.a, t.b}, x);
    const ClosestPair bc = segment_point({t.b, t.c}, x);
    const ClosestPair ca = segment_point({t.c, t.a}, x);
    return nearer(nearer(ab, bc), ca);
  }
  return triangle_point_regular(t, x);
}

ClosestPair triangle_point_regular(const Triangle& t, const Vec3& x) noexcept {
  ClosestPair r;
  r.q = x;
  const Vec3 ab = t.b - t.a, ac = t.c - t.a, ap = x - t.a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  auto done = [&](const Vec3& p) {
    r.p = p;
    r.distance = (p - x).norm();
    return r;
  };
  if (d1 <= 0.0 && d2 <= 0.0) return done(t.a);
  const Vec3 bp = x - t.b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return done(t.b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return done(t.a + (d1 / (d1 - d3)) * ab);
  const Vec3 cp = x - t.c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return done(t.c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return done(t.a + (d2 / (d2 - d6)) * ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return done(t.b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (t.c - t.b));
  const double denom = 1.0 / (va + vb + vc);
  return done(t.a + ab * (vb * denom) + ac * (vc * denom));
}

ClosestPair segment_segment(const Segment& s1, const Segment& s2) noexcept {
  constexpr double kEps = 1e-300;
  const Vec3 d1 = s1.b - s1.a, d2 = s2.b - s2.a, r = s1.a - s2.a;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) {
    s = t = 0.0;
  } else if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  ClosestPair out;
  out.p = s1.a + s * d1;
  out.q = s2.a + t * d2;
  out.distance = (out.p - out.q).norm();
  return out;
}

ClosestPair triangle_segment(const Triangle& t, const Segment& s) noexcept {
  // A proper crossing of the triangle's plane inside the triangle; the coplanar and the
  // boundary cases come out of the feature pairs below at distance 0.
  const Vec3 n = (t.b - t.a).cross(t.c - t.a);
  const double da = n.dot(s.a - t.a), db = n.dot(s.b - t.a);
  if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
    const Vec3 x = s.a + (da / (da - db)) * (s.b - s.a);
    const Vec3 e0 = (t.b - t.a).cross(x - t.a), e1 = (t.c - t.b).cross(x - t.b), e2 = (t.a - t.c).cross(x - t.c);
    if (e0.dot(n) >= 0.0 && e1.dot(n) >= 0.0 && e2.dot(n) >= 0.0) return {x, x, 0.0};
  }
  ClosestPair best = triangle_point(t, s.a);
  best = nearer(best, triangle_point(t, s.b));
  for (const Segment& edge : {Segment{t.a, t.b}, Segment{t.b, t.c}, Segment{t.c, t.a}})
    best = nearer(best, segment_segment(edge, s));
  return best;
}

ClosestPair segment_aabb(const Segment& s, const Aabb& box) noexcept {
  const Vec3 d = s.b - s.a;
  double t = 0.0;
  const double g0 = slope_along(s.a, d, 0.0, box);
  if (g0 < 0.0) {
    const double g1 = slope_along(s.a, d, 1.0, box);
    if (g1 <= 0.0) {
      t = 1.0;
    } else {
      // The slope is linear between slab crossings: find the piece where it changes sign.
      double breaks[7];
      int n = 0;
      for (int i = 0; i < 3; ++i) {
        if (d[i] == 0.0) continue;
        for (const double bound : {box.lo[i], box.hi[i]}) {
          const double tb = (bound - s.a[i]) / d[i];
          if (tb > 0.0 && tb < 1.0) breaks[n++] = tb;
        }
      }
      for (int i = 1; i < n; ++i)  // insertion sort: at most six entries
        for (int j = i; j > 0 && breaks[j - 1] > breaks[j]; --j) std::swap(breaks[j - 1], breaks[j]);
      breaks[n++] = 1.0;
      double t_prev = 0.0, g_prev = g0;
      for (int k = 0; k < n; ++k) {
        const double g = k + 1 == n ? g1 : slope_along(s.a, d, breaks[k], box);
        if (g >= 0.0) {
          t = t_prev + (breaks[k] - t_prev) * (-g_prev / (g - g_prev));
          break;
        }
        t_prev = breaks[k];
        g_prev = g;
      }
    }
  }
  ClosestPair r;
  r.p = s.a + t * d;
  r.q = clamp_into(r.p, box);
  r.distance = (r.p - r.q).norm();
  return r;
}

bool triangle_aabb_overlap(const Triangle& t, const Aabb& box) noexcept {
  const Vec3 c = box.center(), h = box.half_extent();
  const Vec3 v0 = t.a - c, v1 = t.b - c, v2 = t.c - c;
  for (int i = 0; i < 3; ++i) {
    if (std::min({v0[i], v1[i], v2[i]}) > h[i] || std::max({v0[i], v1[i], v2[i]}) < -h[i]) return false;
  }
  const Vec3 edges[3] = {v1 - v0, v2 - v1, v0 - v2};
  for (const Vec3& e : edges) {
    for (int i = 0; i < 3; ++i) {
      const Vec3 axis = Vec3::Unit(i).cross(e);
      const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
      const double r = h.dot(axis.cwiseAbs());
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  const Vec3 n = edges[0].cross(edges[1]);
  return std::abs(n.dot(v0)) <= h.dot(n.cwiseAbs());
}

ClosestPair triangle_aabb(const Triangle& t, const Aabb& box) noexcept {
  if (triangle_aabb_overlap(t, box)) {
    ClosestPair r = triangle_point(t, box.center());
    r.distance = 0.0;
    return r;
  }
  ClosestPair best = segment_aabb({t.a, t.b}, box);
  best = nearer(best, segment_aabb({t.b, t.c}, box));
  best = nearer(best, segment_aabb({t.c, t.a}, box));
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 x((corner & 1) ? box.hi.x() : box.lo.x(), (corner & 2) ? box.hi.y() : box.lo.y(),
                 (corner & 4) ? box.hi.z() : box.lo.z());
    best = nearer(best, triangle_point(t, x));
  }
  return best;
}

TriangleFrame triangle_frame(const Triangle& t) noexcept {
  TriangleFrame f;
  f.normal = (t.b - t.a).cross(t.c - t.a).normalized();
  const Vec3* from[3] = {&t.a, &t.b, &t.c};
  const Vec3* to[3] = {&t.b, &t.c, &t.a};
  for (int e = 0; e < 3; ++e) {
    f.edge_normal[e] = (*to[e] - *from[e]).cross(f.normal).normalized();
    f.edge_offset[e] = f.edge_normal[e].dot(*from[e]);
  }
  return f;
}

double triangle_point_bound(const Triangle& t, const TriangleFrame& f, const Vec3& x) noexcept {
  // A point y of the triangle lies on the inner side of every edge line, so
  // |x - y|^2 = (normal . (x - y))^2 + |in-plane part of x - y|^2 >= plane^2 + beyond^2.
  constexpr double kTie = 1e-9;  // [m]
  const double plane = f.normal.dot(x - t.a);
  double beyond = 0.0;
  for (int e = 0; e < 3; ++e) beyond = std::max(beyond, f.edge_normal[e].dot(x) - f.edge_offset[e]);
  return std::sqrt(plane * plane + beyond * beyond) - kTie;
}

ClosestPair triangle_aabb_regular(const Triangle& t, const Aabb& box) noexcept {
  return triangle_aabb_regular(t, triangle_frame(t), box);
}

ClosestPair triangle_aabb_regular(const Triangle& t, const TriangleFrame& f, const Aabb& box) noexcept {
  // triangle_aabb's answer (the first of its candidates, in its order, at the least distance)
  // with less work. The corner nearest the plane and the candidates computed so far give an
  // upper bound U of that distance; a candidate whose lower bound is past U (by more than
  // rounding could make up) cannot be the answer and is not computed. An edge is no nearer than
  // its bounding box, nor than the box's least distance across the plane and across the edge's
  // line (two orthogonal directions); a corner no nearer than its distance across the plane and
  // beyond the farthest edge line. A box wholly on one side of the plane cannot overlap the
  // triangle, so the overlap test runs only for a box the plane cuts. The corners' distances
  // across the plane serve as bounds only: they come from the lowest corner's and each axis's
  // step, and the nearest corner from the normal's signs, without a loop over the eight.
  constexpr double kSlack = 1e-12;  // [m] far more than the bounds' rounding
  const Vec3& n = f.normal;
  const double s_lo = n.dot(box.lo - t.a);             // the corner (lo.x, lo.y, lo.z), signed
  const Vec3 step = n.cwiseProduct(box.hi - box.lo);   // what each axis's hi side adds to it
  const double s_min = s_lo + step.cwiseMin(0.0).sum(), s_max = s_lo + step.cwiseMax(0.0).sum();
  const bool above = s_max > -kSlack, below = s_min < kSlack;
  auto corner = [&](int k) {
    return Vec3((k & 1) ? box.hi.x() : box.lo.x(), (k & 2) ? box.hi.y() : box.lo.y(), (k & 4) ? box.hi.z() : box.lo.z());
  };
  auto across_plane_at = [&](int k) {
    return std::abs(s_lo + ((k & 1) ? step.x() : 0.0) + ((k & 2) ? step.y() : 0.0) + ((k & 4) ? step.z() : 0.0));
  };
  int nearest = 0;
  double across_plane = 0.0;  // the box's least distance across the plane
  if (above && below) {
    if (triangle_aabb_overlap(t, box)) {
      ClosestPair r = triangle_point_regular(t, box.center());
      r.distance = 0.0;
      return r;
    }
    for (int k = 1; k < 8; ++k)
      if (across_plane_at(k) < across_plane_at(nearest)) nearest = k;
  } else {
    // Wholly above the plane: the corner of least signed distance; wholly below: of greatest.
    for (int i = 0; i < 3; ++i)
      if (above ? step[i] < 0.0 : step[i] > 0.0) nearest |= 1 << i;
    across_plane = above ? s_min : -s_max;
  }
  const ClosestPair at_nearest = triangle_point_regular(t, corner(nearest));
  ClosestPair best;
  best.distance = std::numeric_limits<double>::infinity();
  auto past = [&](double bound) { return bound - kSlack > std::min(at_nearest.distance, best.distance); };
  auto edge_gap = [&](const Segment& e) {
    return (box.lo - e.a.cwiseMax(e.b)).cwiseMax(e.a.cwiseMin(e.b) - box.hi).cwiseMax(0.0).norm();
  };
  const Vec3 centre = box.center(), half = box.half_extent();
  auto across_edge = [&](int e) {
    const double gap = std::max(0.0, std::abs(f.edge_normal[e].dot(centre) - f.edge_offset[e]) - half.dot(f.edge_normal[e].cwiseAbs()));
    return std::sqrt(across_plane * across_plane + gap * gap);
  };
  auto beyond_edges = [&](int k, const Vec3& x) {
    double beyond = 0.0;
    for (int e = 0; e < 3; ++e) beyond = std::max(beyond, f.edge_normal[e].dot(x) - f.edge_offset[e]);
    const double plane = across_plane_at(k);
    return std::sqrt(plane * plane + beyond * beyond);
  };
  const Segment edges[3] = {{t.a, t.b}, {t.b, t.c}, {t.c, t.a}};
  for (int e = 0; e < 3; ++e) {
    if (past(across_edge(e)) || past(edge_gap(edges[e]))) continue;
    best = nearer(best, segment_aabb(edges[e], box));
  }
  for (int k = 0; k < 8; ++k) {
    if (k == nearest) {
      best = nearer(best, at_nearest);
      continue;
    }
    if (past(across_plane_at(k))) continue;
    const Vec3 x = corner(k);
    if (past(beyond_edges(k, x))) continue;
    best = nearer(best, triangle_point_regular(t, x));
  }
  return best;
}

}  // namespace selfmotion::geometry
