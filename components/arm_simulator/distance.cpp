#include "distance.hpp"

#include <algorithm>
#include <cmath>

namespace selfmotion::sim {
namespace {

constexpr int kGoldenIterations = 64;  // 0.618^64 ~ 4e-14 of the segment

double box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& h) noexcept {
  const Eigen::Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

double axis_segment_distance(const Eigen::Vector3d& p, double half_length) noexcept {
  const double z = std::clamp(p.z(), -half_length, half_length);
  return (p - Eigen::Vector3d(0, 0, z)).norm();
}

double cylinder_distance(const Eigen::Vector3d& p, double r, double half_length) noexcept {
  const double dr = std::hypot(p.x(), p.y()) - r;
  const double dz = std::abs(p.z()) - half_length;
  return std::min(std::max(dr, dz), 0.0) + std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
}

}  // namespace

Primitive Primitive::from(const scene::Obstacle& o) {
  Primitive p;
  p.shape = o.shape;
  p.X_OW = o.X_WO.inverse();
  p.half_size = 0.5 * o.box_size;
  p.radius = o.radius;
  p.half_length = 0.5 * o.length;
  return p;
}

double signed_distance(const Primitive& prim, const Eigen::Vector3d& p) noexcept {
  switch (prim.shape) {
    case scene::Shape::kBox: return box_distance(p, prim.half_size);
    case scene::Shape::kSphere: return p.norm() - prim.radius;
    case scene::Shape::kCapsule: return axis_segment_distance(p, prim.half_length) - prim.radius;
    case scene::Shape::kCylinder: return cylinder_distance(p, prim.radius, prim.half_length);
    case scene::Shape::kPlane: return p.z();
  }
  return 0.0;
}

double segment_signed_distance(const Primitive& prim, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) noexcept {
  const Eigen::Vector3d a = prim.X_OW * a_W;
  const Eigen::Vector3d d = prim.X_OW * b_W - a;
  const auto f = [&](double t) { return signed_distance(prim, a + t * d); };
  if (prim.shape == scene::Shape::kPlane) return std::min(a.z(), a.z() + d.z());  // linear in t
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = 0.0, hi = 1.0;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < kGoldenIterations; ++i) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(0.0), f(1.0)});
}

}  // namespace selfmotion::sim
