// The simulator's ground-truth distances: the signed distance between a link capsule (a segment
// plus a radius) and a scene primitive. Independent of the perception library on purpose: the
// simulator is the oracle the distance monitor is checked against.
//
// The signed distance of a convex primitive is a convex function of the point, so along a
// segment it is convex in the segment parameter; a golden-section search finds its minimum to
// ~1e-12 of the segment length (flat stretches included, where every point is a minimiser).
// Penetration comes out negative: the deepest point of the segment inside the primitive.
//
// Real-time safe: no allocation, no exceptions, no locks.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "selfmotion/scene/scene.hpp"

namespace selfmotion::sim {

struct Primitive {
  scene::Shape shape = scene::Shape::kBox;
  Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();  // world to obstacle frame
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();     // box
  double radius = 0.0;                                     // sphere, capsule, cylinder
  double half_length = 0.0;                                // capsule, cylinder

  static Primitive from(const scene::Obstacle& o);
};

// Signed distance from the point p_O (in the primitive's frame) to its surface; negative inside.
double signed_distance(const Primitive& prim, const Eigen::Vector3d& p_O) noexcept;

// Least signed distance from the segment a_W-b_W (world frame) to the primitive.
double segment_signed_distance(const Primitive& prim, const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) noexcept;

}  // namespace selfmotion::sim
