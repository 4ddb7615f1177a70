// The arms every oracle test runs on, random states within their limits, and KDL conversions.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "selfmotion/arm/model.hpp"
#include "selfmotion/arm/types.hpp"

namespace selfmotion::arm::testing {

inline const std::string kHitArmUrdf = SELFMOTION_SOURCE_DIR "/configs/robots/hit_arm.urdf";
inline const std::string kIiwaUrdf = SELFMOTION_SOURCE_DIR "/../shared/robots/iiwa14_no_collision.urdf";

struct ArmCase {
  std::string name;
  std::string urdf;
  std::string tip;  // the tip the model is loaded with; KDL's chain ends there too
};

inline std::vector<ArmCase> arm_cases() {
  return {{"hit_arm", kHitArmUrdf, "tool0"},
          {"iiwa14", kIiwaUrdf, "iiwa_link_7"},
          {"iiwa14_ee", kIiwaUrdf, "iiwa_link_ee"}};
}

// Names the instances of a test suite parameterised by ArmCase.
struct CaseName {
  template <class Info>
  std::string operator()(const Info& info) const {
    return info.param.name;
  }
};

inline ArmModel load(const ArmCase& c) {
  LoadOptions options;
  options.tip_frame = c.tip;
  return ArmModel::from_urdf_file(c.urdf, options);
}

inline Vector7 random_q(const ArmModel& model, std::mt19937& rng) {
  Vector7 q;
  for (int i = 0; i < kDof; ++i) {
    const JointInfo& j = model.joints()[i];
    std::uniform_real_distribution<double> d(std::max(j.lower, -M_PI), std::min(j.upper, M_PI));
    q[i] = d(rng);
  }
  return q;
}

inline Vector7 random_velocity(std::mt19937& rng, double scale = 2.0) {
  std::uniform_real_distribution<double> d(-scale, scale);
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = d(rng);
  return v;
}

inline KDL::JntArray to_kdl(const Vector7& v) {
  KDL::JntArray a(kDof);
  a.data = v;
  return a;
}

inline Eigen::Isometry3d from_kdl(const KDL::Frame& F) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    X.translation()[r] = F.p[r];
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = F.M(r, c);
  }
  return X;
}

}  // namespace selfmotion::arm::testing
