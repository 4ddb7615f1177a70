// The arm's body for distance queries: one capsule per link (a segment between two points fixed
// in the arm's bodies, plus a radius) and the closed arm plane S-E-W, a triangle thickened by
// the link radius (AVOIDANCE.md §5: an obstacle poking between upper arm and forearm). The S-W
// side of the triangle is no body; self-motion cannot move it, which the controller sees as a
// witness with u x (p - S) = 0.
//
// Loaded from the robot's geometry file (configs/robots/NAME.geometry.yaml, docs/PERCEPTION.md):
//   robot: hit_arm                      # optional; must match the URDF's robot name
//   urdf: hit_arm.urdf                  # optional; relative to the file
//   tip_frame: tool0                    # optional; the frame `tip` names (default: the model's tip)
//   capsules:
//     - {name: upper_arm, from: S, to: E, radius: 0.04, links: [link_2, link_3]}
//   arm_plane: {radius: 0.04}           # optional; `false` for none
// A point is S, E, W (the S-R-S centres), base, tip, or {frame: F, xyz: [x, y, z]} in a named
// frame. A capsule's part is its `part:` entry, else its name (upper_arm, forearm, wrist), else
// other. Without `arm_plane:` the arm plane has the thinner of the upper arm's and the
// forearm's radii, when the file has both.
//
// Loading allocates and throws GeometryError with file:line:column. pose_arm is real-time
// safe: no allocation, no exceptions, no locks.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "selfmotion/arm/arm_part.hpp"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/geometry/primitives.hpp"

namespace selfmotion::geometry {

class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which part of the arm a witness lies on (selfmotion/arm/arm_part.hpp, shared with control).
using arm::ArmPart;

const char* to_string(ArmPart part);

// A point rigidly attached to a body of the arm model (0 = base).
struct BodyPoint {
  int body = 0;
  Vec3 p_L = Vec3::Zero();
};

struct CapsuleSpec {
  std::string name;
  ArmPart part = ArmPart::kOther;
  BodyPoint from, to;
  double radius = 0.0;  // [m]
};

inline constexpr int kMaxCapsules = 16;

struct ArmGeometry {
  std::string robot;
  std::vector<CapsuleSpec> capsules;
  bool arm_plane = false;
  double arm_plane_radius = 0.0;  // [m]
  BodyPoint s, e, w;              // the S-R-S centres, from the model

  // Largest radius over every part, for bounds.
  double max_radius() const;
};

// Throws GeometryError ("file:line:col: expected X, got Y"); needs an S-R-S model when the
// file names S, E, W or asks for the arm plane.
ArmGeometry parse_arm_geometry(const std::string& yaml_text, const std::string& where,
                               const arm::ArmModel& model);
ArmGeometry load_arm_geometry(const std::string& path, const arm::ArmModel& model);

// The file's optional `urdf:` entry, resolved against the file's folder; empty when absent.
std::string geometry_urdf_path(const std::string& path);

// A capsule posed in the base frame B.
struct PosedCapsule {
  Segment axis;
  double radius = 0.0;
  ArmPart part = ArmPart::kOther;
};

// Every part of the arm in the base frame at one joint state.
struct ArmPose {
  std::array<PosedCapsule, kMaxCapsules> capsules{};
  int capsule_count = 0;
  bool has_plane = false;
  Triangle plane;  // S, E, W
  double plane_radius = 0.0;
};

// Fills `pose` from data.X_BL (after arm::forward_kinematics for the same model).
void pose_arm(const ArmGeometry& geometry, const arm::ArmData& data, ArmPose& pose) noexcept;

// Distance from x to the nearest capsule surface of the pose (negative inside a capsule); the
// arm plane is not a body and does not count. +infinity when the pose has no capsule.
double distance_to_capsules(const ArmPose& pose, const Vec3& x) noexcept;

}  // namespace selfmotion::geometry
