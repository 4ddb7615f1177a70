// The conformance suite of control-law plugins (control_law_conformance.hpp): every law, loaded
// by name through the plugin loader, must configure from its defaults, start bumpless, update
// without allocating or locking, give finite torques for random valid states, and refuse bad
// parameters by name.
#include "selfmotion/testing/control_law_conformance.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/control/control_law.hpp"
#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/lock_counter.hpp"
#include "selfmotion/testing/malloc_counter.h"

namespace selfmotion::testing {
namespace {

using control::ArmPart;
using control::ControlInput;
using control::ControlLaw;
using control::ControlOutput;

static_assert(noexcept(std::declval<ControlLaw&>().update(std::declval<const ControlInput&>(),
                                                          std::declval<ControlOutput&>())),
              "a law's update must be noexcept");

// The law's defaults, as the graph validator would resolve them.
Parameters defaults(const PluginManifest& m) {
  std::map<std::string, ParamValue> values;
  for (const auto& p : m.params) {
    if (p.default_value) values[p.name] = *p.default_value;
  }
  return Parameters(values);
}

arm::Vector7 q0() {
  arm::Vector7 q;
  q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  return q * M_PI / 180.0;
}

enum class Case { kManifest, kBumpless, kNoAllocNoLock, kFinite, kRefusesOutOfRange };

class LawConformance : public ::testing::Test {
 public:
  LawConformance(ConformanceTarget target, Case which) : target_(std::move(target)), case_(which) {}

 protected:
  void SetUp() override {
    ASSERT_FALSE(target_.urdf.empty()) << "ConformanceTarget " << target_.law << ": no urdf";
    std::vector<std::filesystem::path> dirs(target_.plugin_dirs.begin(), target_.plugin_dirs.end());
    registry_ = std::make_unique<PluginRegistry>(dirs);
    law_ = registry_->create<ControlLaw>(target_.law, PluginKind::kControlLaw);
    model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(target_.urdf));
    log_ = std::make_shared<spdlog::logger>("test");
    const auto& m = law_.library().manifest();
    ASSERT_TRUE(law_->configure(*model_, defaults(m), *log_).ok());
  }

  void TestBody() override {
    switch (case_) {
      case Case::kManifest: return loads_by_name_with_a_manifest_of_its_kind();
      case Case::kBumpless: return starts_bumpless_at_rest();
      case Case::kNoAllocNoLock: return update_allocates_nothing_and_locks_nothing();
      case Case::kFinite: return finite_torques_for_random_valid_states();
      case Case::kRefusesOutOfRange: return refuses_out_of_range_parameters_by_name();
    }
  }

 private:
  // A state at q with the reference at the current tool pose and the joint reference at q.
  ControlInput resting_input(const arm::Vector7& q) {
    arm::ArmData d(*model_);
    arm::forward_kinematics(*model_, d, q);
    ControlInput in;
    in.q = q;
    in.has_reference = true;
    in.p_ref_B = d.X_BT.translation();
    in.R_ref_B = d.X_BT.rotation();
    in.has_joint_reference = true;
    in.q_ref = q;
    return in;
  }

  arm::Vector7 gravity(const arm::Vector7& q) {
    arm::ArmData d(*model_);
    arm::forward_kinematics(*model_, d, q);
    arm::gravity_torques(*model_, d);
    return d.g;
  }

  void loads_by_name_with_a_manifest_of_its_kind() {
    const auto& m = law_.library().manifest();
    EXPECT_EQ(m.name, target_.law);
    EXPECT_EQ(m.kind, PluginKind::kControlLaw);
    EXPECT_TRUE(m.inputs.empty() && m.outputs.empty()) << "a control law has no ports";
    for (const auto& p : m.params) EXPECT_FALSE(p.description.empty()) << p.name;
  }

  void starts_bumpless_at_rest() {
    const arm::Vector7 q = q0();
    const ControlInput in = resting_input(q);
    const arm::Vector7 g = gravity(q);
    law_->start(in, g);
    ControlOutput out;
    law_->update(in, out);
    // At rest on its reference the law must command what holds the arm: gravity, to 1% of effort.
    for (int i = 0; i < arm::kDof; ++i) {
      const double effort = model_->joints()[static_cast<std::size_t>(i)].effort;
      EXPECT_NEAR(out.tau[i], g[i], 0.01 * effort) << "joint " << i + 1;
    }
  }

  void update_allocates_nothing_and_locks_nothing() {
    ControlInput in = resting_input(q0());
    in.has_distance = true;
    in.witness_count = 2;
    in.witnesses[0] = {Eigen::Vector3d(0.04, 0.22, -0.43), Eigen::Vector3d(0.02, 0.25, -0.43), 0.03, ArmPart::kForearm};
    in.witnesses[1] = {Eigen::Vector3d(0.0, 0.1, -0.3), Eigen::Vector3d(0.0, 0.1, -0.295), 0.005, ArmPart::kUpperArm};
    in.d_min = 0.005;
    law_->start(in, gravity(in.q));
    ControlOutput out;
    law_->update(in, out);  // first call outside the count: nothing lazy may hide in it either
    malloc_counter_start();
    lock_counter_start();
    for (int k = 0; k < 200; ++k) {
      in.q[6] += 1e-4;
      in.t += 1e-3;
      law_->update(in, out);
    }
    const long locks = lock_counter_stop();
    const long allocations = malloc_counter_stop();
    EXPECT_EQ(allocations, 0);
    EXPECT_EQ(locks, 0);
  }

  void finite_torques_for_random_valid_states() {
    const auto& diagnostics = law_.library().manifest().diagnostics;
    const std::size_t declared = diagnostics.size();
    std::array<bool, kMaxDiagnostics> written{};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int trial = 0; trial < 300; ++trial) {
      arm::Vector7 q;
      for (int i = 0; i < arm::kDof; ++i) {
        const auto& j = model_->joints()[static_cast<std::size_t>(i)];
        q[i] = 0.5 * (j.lower + j.upper) + 0.45 * (j.upper - j.lower) * unit(rng);
      }
      ControlInput in = resting_input(q);
      for (int i = 0; i < arm::kDof; ++i) in.q_dot[i] = 0.5 * unit(rng);
      in.p_ref_B += 0.01 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      in.v_ref << 0.1 * unit(rng), 0.1 * unit(rng), 0.1 * unit(rng), 0, 0, 0;
      in.has_distance = true;
      in.witness_count = 1;
      const double d = 0.002 + 0.06 * (unit(rng) + 1) / 2;
      in.witnesses[0] = {Eigen::Vector3d(0.05, 0.2, -0.4), Eigen::Vector3d(0.05, 0.2 + d, -0.4), d, ArmPart::kForearm};
      in.d_min = d;
      law_->start(in, gravity(q));
      ControlOutput out;
      for (int k = 0; k < 3; ++k) {
        out.diagnostics.fill(std::numeric_limits<double>::quiet_NaN());  // as the controller does
        law_->update(in, out);
      }
      ASSERT_TRUE(out.tau.allFinite()) << "trial " << trial << " q = " << q.transpose();
      for (std::size_t i = 0; i < out.diagnostics.size(); ++i) {
        if (i < declared) {
          written[i] = written[i] || std::isfinite(out.diagnostics[i]);
        } else {
          EXPECT_TRUE(std::isnan(out.diagnostics[i]))
              << "trial " << trial << ": diagnostics[" << i << "] written, but the manifest declares " << declared;
        }
      }
    }
    // Every diagnostic the manifest declares is computed in some of the trials.
    for (std::size_t i = 0; i < declared; ++i)
      EXPECT_TRUE(written[i]) << "diagnostic '" << diagnostics[i].name << "' never written in 300 trials";
  }

  void refuses_out_of_range_parameters_by_name() {
    // Through the graph validator, as a user would meet it: the first numeric parameter set far
    // beyond its range.
    const auto& m = law_.library().manifest();
    const ParamSpec* target = nullptr;
    for (const auto& p : m.params) {
      if (p.type == ParamType::kDouble && std::isfinite(p.max)) {
        target = &p;
        break;
      }
    }
    ASSERT_NE(target, nullptr);
    const std::string& law = target_.law;
    const std::string file = "/tmp/selfmotion_conformance_" + law + "_" + std::to_string(::getpid()) + ".yaml";
    std::ofstream(file) << "nodes:\n  c:\n    plugin: controller\n    trigger: [joint_state]\n    params: {urdf: "
                        << target_.urdf << ", law: " << law << "}\n    laws:\n      " << law << ": {" << target->name
                        << ": " << (target->max * 10 + 1) << "}\n";
    Diagnostics diag;
    GraphSpec g = load_graph_file(file, diag);
    validate_graph(g, *registry_, diag);
    std::filesystem::remove(file);
    ASSERT_FALSE(diag.empty());
    EXPECT_NE(diag.str().find("law '" + law + "' parameter '" + target->name + "'"), std::string::npos) << diag.str();
  }

  ConformanceTarget target_;
  Case case_;
  std::unique_ptr<PluginRegistry> registry_;
  PluginInstance<ControlLaw> law_;
  std::unique_ptr<arm::ArmModel> model_;
  std::shared_ptr<spdlog::logger> log_;
};

// The counters must be able to fail: they see an allocation and a lock.
class CountersSeeAnAllocationAndALock : public ::testing::Test {
 public:
  void TestBody() override {
    malloc_counter_start();
    auto* v = new std::vector<double>(100);
    const long allocations = malloc_counter_stop();
    delete v;
    EXPECT_GE(allocations, 1);
    std::mutex m;
    lock_counter_start();
    m.lock();
    m.unlock();
    EXPECT_EQ(lock_counter_stop(), 1);
  }
};

}  // namespace

bool register_control_law_conformance(const std::vector<ConformanceTarget>& targets) {
  static std::once_flag counters;
  std::call_once(counters, [] {
    ::testing::RegisterTest("ConformanceCounters", "SeeAnAllocationAndALock", nullptr, nullptr, __FILE__, __LINE__,
                            []() -> ::testing::Test* { return new CountersSeeAnAllocationAndALock(); });
  });
  static const std::pair<Case, const char*> kCases[] = {
      {Case::kManifest, "LoadsByNameWithAManifestOfItsKind"},
      {Case::kBumpless, "StartsBumplessAtRest"},
      {Case::kNoAllocNoLock, "UpdateAllocatesNothingAndLocksNothing"},
      {Case::kFinite, "FiniteTorquesForRandomValidStates"},
      {Case::kRefusesOutOfRange, "RefusesOutOfRangeParametersByName"},
  };
  for (const auto& target : targets) {
    const std::string suite = "ControlLawConformance/" + target.law;
    for (const auto& [which, name] : kCases) {
      ::testing::RegisterTest(suite.c_str(), name, nullptr, target.law.c_str(), __FILE__, __LINE__,
                              [target, which = which]() -> LawConformance* { return new LawConformance(target, which); });
    }
  }
  return true;
}

}  // namespace selfmotion::testing
