// The control-law contract: the second plugin kind, hosted by the controller component.
//
// A law has no ports. The controller gives it the arm model once (configure) and every cycle a
// ControlInput (state, references, distance witnesses, time); the law writes a ControlOutput
// (joint torques, mode, and the law's own named diagnostics, which its manifest declares).
//
// Real-time contract of update():
//   - called once per control cycle (1 kHz), on the controller's thread, never concurrently;
//   - must not allocate, lock, throw or log unthrottled; noexcept;
//   - the first update() after start() begins from the state start() was given (bumpless).
// configure() runs before the graph starts and may allocate and fail (Status with a reason that
// names the parameter). start() runs between two cycles when the law becomes active, also after
// a runtime switch; it must not allocate either (it runs between real-time cycles).
#pragma once

#include <spdlog/logger.h>

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>

#include "selfmotion/arm/arm_part.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/arm/types.hpp"
#include "selfmotion/runtime/manifest.hpp"
#include "selfmotion/runtime/status.hpp"

namespace selfmotion::control {

using arm::Vector6;
using arm::Vector7;

// The witness vocabulary the geometry library's distance query uses too (arm_part.hpp).
using arm::ArmPart;
using arm::kMaxWitnesses;

struct WitnessPair {
  Eigen::Vector3d p_B_arm = Eigen::Vector3d::Zero();       // closest point on the arm
  Eigen::Vector3d p_B_obstacle = Eigen::Vector3d::Zero();  // closest point on the obstacle
  double distance = 0.0;                                   // m
  ArmPart part = ArmPart::kOther;
};

struct ControlInput {
  double t = 0.0;  // s since the controller activated
  std::uint64_t cycle = 0;
  double dt = 1e-3;  // s, the control period
  Vector7 q = Vector7::Zero();
  Vector7 q_dot = Vector7::Zero();

  // Cartesian reference of the tool point (has_reference false: hold the current pose).
  bool has_reference = false;
  bool reference_done = false;  // the trajectory reached its end and holds
  Eigen::Vector3d p_ref_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ref_B = Eigen::Matrix3d::Identity();
  Vector6 v_ref = Vector6::Zero();  // [v; w]
  Vector6 a_ref = Vector6::Zero();  // [a; alpha]

  // Joint reference (planned paths).
  bool has_joint_reference = false;
  Vector7 q_ref = Vector7::Zero();
  Vector7 q_dot_ref = Vector7::Zero();
  Vector7 q_ddot_ref = Vector7::Zero();

  // Distance witnesses, one per distinct obstacle (has_distance false: nothing is known).
  bool has_distance = false;
  int witness_count = 0;
  std::array<WitnessPair, kMaxWitnesses> witnesses{};
  double d_min = 1e9;
};

enum class Mode : std::uint8_t {
  kNormal = 0,
  kAvoiding = 1,
  kEmergency = 2,
  kDegenerate = 3,
  kFallbackRequested = 4,
  kSafeHold = 5,
};

struct ControlOutput {
  Vector7 tau = Vector7::Zero();  // N m
  Mode mode = Mode::kNormal;
  bool request_hold = false;      // ask the trajectory to hold (time scaling)
  // What every law reports, published in ControllerStatus.
  double d_min = 0.0;      // m, the nearest witness the law used
  double repulsion = 0.0;  // N, the sum of the repulsive forces over the witnesses (0: none)
  double ee_position_error = 0.0, ee_orientation_error = 0.0;  // m, rad
  Vector7 q_ddot = Vector7::Zero();  // the joint acceleration the law commands
  // The law's own diagnostics, in the order its manifest declares them (ManifestBuilder::
  // diagnostic); the status carries them by name. The controller sets all to NaN before every
  // update(): a value the law does not write this cycle goes out as NaN.
  std::array<double, kMaxDiagnostics> diagnostics{};
};

// The value of the diagnostic `name` in `out`, by the law's manifest; NaN when the law does not
// declare it. For tests and tools (a linear search by name, not for the real-time path).
inline double diagnostic(const PluginManifest& law, const ControlOutput& out, std::string_view name) {
  for (std::size_t i = 0; i < law.diagnostics.size() && i < kMaxDiagnostics; ++i)
    if (law.diagnostics[i].name == name) return out.diagnostics[i];
  return std::numeric_limits<double>::quiet_NaN();
}

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  // `params` were validated against the law's manifest; reject combinations with their names.
  virtual Status configure(const arm::ArmModel& model, const Parameters& params, spdlog::logger& log) = 0;
  // Becomes active from `in` with the command currently applied (`tau_applied`).
  virtual void start(const ControlInput& in, const Vector7& tau_applied) noexcept = 0;
  virtual void update(const ControlInput& in, ControlOutput& out) noexcept = 0;
};

}  // namespace selfmotion::control

// In exactly one source file of a control-law plugin:  SELFMOTION_CONTROL_LAW(MyLaw);
#define SELFMOTION_CONTROL_LAW(Class) SELFMOTION_PLUGIN_ENTRY_POINTS(selfmotion::control::ControlLaw, Class)
