// ArmModel: the constant description of a serial revolute arm, loaded once from URDF.
//
// Bodies are numbered Pinocchio style: body 0 is the base (the URDF root link, frame B), body k
// (k = 1..dof) is the one moved by joint k. A body's frame is the URDF frame of the child link of
// its joint; links attached by fixed joints are folded into the body they hang from (their
// frames become named frames, their inertials are merged). The tip T is a named frame.
//
// Not real-time: loading allocates and throws ModelError. After loading nothing changes; the
// kinematics and dynamics functions only read the model, so one model may serve any number of
// threads, each with its own ArmData.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "selfmotion/arm/srs.hpp"

namespace selfmotion::arm {

// A description that cannot be used, with the place and "expected X, got Y".
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JointInfo {
  std::string name;
  std::string child_link;
  Eigen::Isometry3d X_PJ;  // joint frame J (= body frame at q = 0) in the parent body's frame
  Eigen::Vector3d axis_J;  // unit rotation axis in J
  double lower = 0.0;      // position limits [rad]; +-infinity for a continuous joint
  double upper = 0.0;
  double velocity = 0.0;  // [rad/s]
  double effort = 0.0;    // [N m]
};

struct BodyInertia {
  double mass = 0.0;                              // [kg]
  Eigen::Vector3d p_LC = Eigen::Vector3d::Zero();  // centre of mass C in the body frame L
  Eigen::Matrix3d I_C = Eigen::Matrix3d::Zero();   // rotational inertia about C, axes of L
};

struct FrameInfo {
  std::string name;
  int body = 0;             // the body the frame is rigidly attached to
  Eigen::Isometry3d X_LF;   // frame F in that body's frame L
};

// Everything a model is built from; the URDF loader fills one, tests may write one by hand.
struct ChainDescription {
  std::string name;
  std::vector<JointInfo> joints;   // moving joints, base to tip
  std::vector<BodyInertia> bodies;  // bodies[0] is the base, bodies[k] moved by joints[k-1]
  std::vector<FrameInfo> frames;    // every named frame; frames[0] is the base frame
  std::string tip_frame;
  Eigen::Vector3d gravity_B{0.0, 0.0, -9.81};
  double srs_tolerance = 1e-6;  // [m] how far axes may miss each other and still meet
};

struct LoadOptions {
  std::string tip_frame;  // empty: the end of the chain (see ArmModel::from_urdf_string)
  Eigen::Vector3d gravity_B{0.0, 0.0, -9.81};
  double srs_tolerance = 1e-6;
};

class ArmModel {
 public:
  // Validates the description (sizes, unit axes, masses, the tip) and checks the S-R-S structure.
  explicit ArmModel(ChainDescription description);

  // A serial chain of revolute (or continuous) joints; fixed joints are folded. The default tip
  // is the leaf at the end of the chain when the links after the last moving joint form a single
  // line, otherwise the child link of the last moving joint. Throws ModelError.
  static ArmModel from_urdf_string(const std::string& xml, const LoadOptions& options = {});
  static ArmModel from_urdf_file(const std::string& path, const LoadOptions& options = {});

  const std::string& name() const { return d_.name; }
  int dof() const { return static_cast<int>(d_.joints.size()); }
  const std::vector<JointInfo>& joints() const { return d_.joints; }
  const std::vector<BodyInertia>& bodies() const { return d_.bodies; }
  const std::vector<FrameInfo>& frames() const { return d_.frames; }
  const FrameInfo& base() const { return d_.frames.front(); }
  const FrameInfo& tip() const { return d_.frames[tip_index_]; }
  const Eigen::Vector3d& gravity_B() const { return d_.gravity_B; }
  // Only meaningful for 7 joints; is_srs() false otherwise, with the reason.
  const SrsReport& srs() const { return srs_; }

  // nullptr when there is no frame of that name.
  const FrameInfo* find_frame(std::string_view name) const;

 private:
  ChainDescription d_;
  std::size_t tip_index_ = 0;
  SrsReport srs_;
};

// Throws ModelError unless the model is a 7-joint S-R-S arm, saying which axes break it.
void require_srs(const ArmModel& model);

}  // namespace selfmotion::arm
