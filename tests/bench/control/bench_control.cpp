// Per-cycle cost of every control law's update (kinematics, dynamics, arm angle and the law),
// loaded through the plugin loader as the controller loads it, on a moving state with distance
// witnesses; against the 1 ms control cycle, and against the arm model's own per-cycle set in the
// same run (the part of the cost that is the model, not the law).
//
// usage: bench_control [CYCLES]   (default 200000 per law)
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/control/control_law.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace {

using namespace selfmotion;

std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

struct Figures {
  double median_us, p99_us, max_us;
};

Figures figures(std::vector<double>& samples_ns) {
  std::sort(samples_ns.begin(), samples_ns.end());
  auto at = [&](double p) { return samples_ns[static_cast<std::size_t>(p * static_cast<double>(samples_ns.size() - 1))] * 1e-3; };
  return {at(0.5), at(0.99), at(1.0)};
}

// A state moving along a slow sine in every joint, with two witnesses near the elbow.
control::ControlInput state(const arm::ArmModel& model, int k) {
  control::ControlInput in;
  arm::Vector7 q0;
  q0 << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  const double t = k * 1e-3;
  for (int i = 0; i < arm::kDof; ++i) {
    in.q[i] = q0[i] * M_PI / 180 + 0.05 * std::sin(0.7 * t + i);
    in.q_dot[i] = 0.035 * std::cos(0.7 * t + i);
  }
  arm::ArmData d(model);
  arm::forward_kinematics(model, d, in.q);
  in.t = t;
  in.has_reference = true;
  in.p_ref_B = d.X_BT.translation();
  in.R_ref_B = d.X_BT.rotation();
  in.has_joint_reference = true;
  in.q_ref = in.q;
  in.has_distance = true;
  in.witness_count = 2;
  in.witnesses[0] = {Eigen::Vector3d(0.04, 0.22, -0.43), Eigen::Vector3d(0.02, 0.26, -0.43), 0.045,
                     control::ArmPart::kForearm};
  in.witnesses[1] = {Eigen::Vector3d(0.02, 0.15, -0.3), Eigen::Vector3d(0.0, 0.19, -0.3), 0.045,
                     control::ArmPart::kUpperArm};
  in.d_min = 0.045;
  return in;
}

}  // namespace

int main(int argc, char** argv) {
  const int cycles = argc > 1 ? std::stoi(argv[1]) : 200000;
  const auto model = arm::ArmModel::from_urdf_file(std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf");
  PluginRegistry registry({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  auto log = std::make_shared<spdlog::logger>("bench");

  // Inputs prepared beforehand, so the timing holds the update alone.
  std::vector<control::ControlInput> inputs;
  inputs.reserve(1000);
  for (int k = 0; k < 1000; ++k) inputs.push_back(state(model, k));

  std::printf("per-cycle cost, %d cycles each, 1 ms control cycle\n", cycles);
  std::printf("%-44s %12s %10s %10s %12s\n", "", "median [us]", "p99 [us]", "max [us]", "median/cycle");
  std::vector<double> samples(static_cast<std::size_t>(cycles));

  {  // The model alone: what every arm-angle law computes before its own work.
    arm::ArmData d(model);
    auto ref = arm::make_arm_angle_reference(model);
    for (int k = 0; k < cycles; ++k) {
      const auto& in = inputs[static_cast<std::size_t>(k % 1000)];
      const std::int64_t t0 = now_ns();
      arm::forward_kinematics(model, d, in.q);
      arm::tip_jacobian(model, d);
      arm::tip_bias_acceleration(model, d, in.q_dot);
      arm::mass_matrix(model, d);
      arm::nonlinear_effects(model, d, in.q_dot);
      arm::update_arm_angle(model, d, ref);
      arm::arm_angle_bias(model, d, ref, in.q_dot);
      samples[static_cast<std::size_t>(k)] = static_cast<double>(now_ns() - t0);
    }
    const Figures f = figures(samples);
    std::printf("%-44s %12.2f %10.2f %10.1f %11.4f%%\n", "arm model per-cycle set (baseline)", f.median_us, f.p99_us, f.max_us,
                f.median_us / 10.0);
  }
  for (const char* name : {"nullspace_avoidance", "inverse_dynamics", "joint_trajectory"}) {
    auto law = registry.create<control::ControlLaw>(name, PluginKind::kControlLaw);
    std::map<std::string, ParamValue> values;
    for (const auto& p : law.library().manifest().params) values[p.name] = *p.default_value;
    if (!law->configure(model, Parameters(values), *log)) return 1;
    law->start(inputs[0], arm::Vector7::Zero());
    control::ControlOutput out;
    for (int k = 0; k < cycles; ++k) {
      const auto& in = inputs[static_cast<std::size_t>(k % 1000)];
      const std::int64_t t0 = now_ns();
      law->update(in, out);
      samples[static_cast<std::size_t>(k)] = static_cast<double>(now_ns() - t0);
    }
    const Figures f = figures(samples);
    std::printf("%-44s %12.2f %10.2f %10.1f %11.4f%%\n", (std::string(name) + " update").c_str(), f.median_us, f.p99_us,
                f.max_us, f.median_us / 10.0);
    if (std::string(name) == "nullspace_avoidance") {
      std::printf("  goal: median <= 10 us: %s\n", f.median_us <= 10.0 ? "met" : "NOT met");
    }
  }
  return 0;
}
