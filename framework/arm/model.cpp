#include "selfmotion/arm/model.hpp"

#include <cmath>

#include "srs_check.hpp"

namespace selfmotion::arm {
namespace {

[[noreturn]] void fail(const std::string& model, const std::string& what) {
  throw ModelError("arm '" + model + "': " + what);
}

}  // namespace

ArmModel::ArmModel(ChainDescription description) : d_(std::move(description)) {
  const std::size_t n = d_.joints.size();
  if (n == 0) fail(d_.name, "expected at least one joint, got 0");
  if (d_.bodies.size() != n + 1)
    fail(d_.name, "expected " + std::to_string(n + 1) + " bodies (base and one per joint), got " +
                      std::to_string(d_.bodies.size()));
  if (d_.frames.empty() || d_.frames.front().body != 0)
    fail(d_.name, "expected the base frame first, attached to body 0");
  for (const JointInfo& j : d_.joints)
    if (std::abs(j.axis_J.norm() - 1.0) > 1e-9)
      fail(d_.name, "joint '" + j.name + "': expected a unit axis, got norm " + std::to_string(j.axis_J.norm()));
  for (std::size_t k = 0; k < d_.bodies.size(); ++k)
    if (!(d_.bodies[k].mass >= 0.0))
      fail(d_.name, "body " + std::to_string(k) + ": expected a non-negative mass, got " +
                        std::to_string(d_.bodies[k].mass));
  for (const FrameInfo& f : d_.frames)
    if (f.body < 0 || f.body > static_cast<int>(n))
      fail(d_.name, "frame '" + f.name + "': expected a body in 0.." + std::to_string(n) + ", got " +
                        std::to_string(f.body));
  if (!d_.gravity_B.allFinite()) fail(d_.name, "expected a finite gravity vector, got a non-finite one");

  const FrameInfo* tip = find_frame(d_.tip_frame);
  if (!tip) fail(d_.name, "unknown tip frame '" + d_.tip_frame + "': expected one of the model's frames");
  tip_index_ = static_cast<std::size_t>(tip - d_.frames.data());

  // The tip at q = 0, for the wrist-to-flange length of the S-R-S report.
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  for (int k = 0; k < tip->body; ++k) X_BL = X_BL * d_.joints[k].X_PJ;
  srs_ = detail::check_srs(d_.joints, (X_BL * tip->X_LF).translation(), d_.srs_tolerance);
}

const FrameInfo* ArmModel::find_frame(std::string_view name) const {
  for (const FrameInfo& f : d_.frames)
    if (f.name == name) return &f;
  return nullptr;
}

void require_srs(const ArmModel& model) {
  if (!model.srs().is_srs) throw ModelError("arm '" + model.name() + "': " + model.srs().failure());
}

}  // namespace selfmotion::arm
