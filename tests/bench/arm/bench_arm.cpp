// The per-cycle arm computation against KDL's equivalents on the same configurations.
//
// Ours: forward kinematics, tip Jacobian, J_dot q_dot, M, C q_dot + g, and the arm angle (psi,
// J_N, n_q). KDL's: ChainFkSolverPos_recursive, ChainJntToJacSolver, ChainJntToJacDotSolver,
// ChainDynParam (mass, Coriolis, gravity); it has nothing for the arm angle. Every cycle is
// timed on its own, so the median and p99 are of single cycles, not of batch means.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>

#include <benchmark/benchmark.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "arm_cases.hpp"
#include "kdl_chain.hpp"
#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::arm {
namespace {

using namespace testing;
using Clock = std::chrono::steady_clock;

constexpr int kStates = 1000;

struct Arm {
  explicit Arm(const ArmCase& c)
      : model(load(c)), chain(kdl_chain_from_urdf_file(c.urdf, model.tip().name)) {
    std::mt19937 rng(17);
    for (int i = 0; i < kStates; ++i) {
      q.push_back(random_q(model, rng));
      q_dot.push_back(random_velocity(rng));
    }
  }
  ArmModel model;
  KDL::Chain chain;
  std::vector<Vector7> q, q_dot;
};

const Arm& arm(int index) {
  static const std::vector<std::shared_ptr<Arm>> arms = [] {
    std::vector<std::shared_ptr<Arm>> a;
    for (const ArmCase& c : arm_cases()) a.push_back(std::make_shared<Arm>(c));
    return a;
  }();
  return *arms[index];
}

struct Summary {
  double median_ns = 0.0, p99_ns = 0.0;
};
std::map<std::string, Summary>& summaries() {
  static std::map<std::string, Summary> s;
  return s;
}

// Times `cycle(i)` once per benchmark iteration and reports the median and p99 of those times.
template <class Cycle>
void time_cycles(benchmark::State& state, const std::string& name, Cycle&& cycle) {
  std::vector<double> ns;
  ns.reserve(static_cast<std::size_t>(state.max_iterations));
  int i = 0;
  for (auto _ : state) {
    const Clock::time_point start = Clock::now();
    cycle(i);
    ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - start).count());
    i = (i + 1) % kStates;
  }
  std::sort(ns.begin(), ns.end());
  const Summary s{ns[ns.size() / 2], ns[std::min(ns.size() - 1, ns.size() * 99 / 100)]};
  state.counters["median_ns"] = s.median_ns;
  state.counters["p99_ns"] = s.p99_ns;
  summaries()[name] = s;
}

void BM_SelfmotionCycle(benchmark::State& state, int index) {
  const Arm& a = arm(index);
  ArmData data(a.model);
  ArmAngleReference reference = make_arm_angle_reference(a.model);
  time_cycles(state, "selfmotion/" + arm_cases()[index].name, [&](int i) {
    forward_kinematics(a.model, data, a.q[i]);
    tip_jacobian(a.model, data);
    tip_bias_acceleration(a.model, data, a.q_dot[i]);
    mass_matrix(a.model, data);
    nonlinear_effects(a.model, data, a.q_dot[i]);
    update_arm_angle(a.model, data, reference);
    benchmark::DoNotOptimize(data.arm_angle.n_q.data());
  });
}

// The same set without the arm angle, which KDL has no counterpart of.
void BM_SelfmotionCycleWithoutArmAngle(benchmark::State& state, int index) {
  const Arm& a = arm(index);
  ArmData data(a.model);
  time_cycles(state, "selfmotion_no_arm_angle/" + arm_cases()[index].name, [&](int i) {
    forward_kinematics(a.model, data, a.q[i]);
    tip_jacobian(a.model, data);
    tip_bias_acceleration(a.model, data, a.q_dot[i]);
    mass_matrix(a.model, data);
    nonlinear_effects(a.model, data, a.q_dot[i]);
    benchmark::DoNotOptimize(data.nle.data());
  });
}

void BM_KdlCycle(benchmark::State& state, int index) {
  const Arm& a = arm(index);
  KDL::ChainFkSolverPos_recursive fk(a.chain);
  KDL::ChainJntToJacSolver jac(a.chain);
  KDL::ChainJntToJacDotSolver jac_dot(a.chain);
  KDL::ChainDynParam dyn(a.chain, KDL::Vector(0, 0, -9.81));
  KDL::JntArray q(7), q_dot(7), coriolis(7), gravity(7);
  KDL::Frame X;
  KDL::Jacobian J(7);
  KDL::Twist bias;
  KDL::JntSpaceInertiaMatrix M(7);
  time_cycles(state, "kdl/" + arm_cases()[index].name, [&](int i) {
    q.data = a.q[i];
    q_dot.data = a.q_dot[i];
    fk.JntToCart(q, X);
    jac.JntToJac(q, J);
    jac_dot.JntToJacDot(KDL::JntArrayVel(q, q_dot), bias);
    dyn.JntToMass(q, M);
    dyn.JntToCoriolis(q, q_dot, coriolis);
    dyn.JntToGravity(q, gravity);
    benchmark::DoNotOptimize(gravity.data.data());
  });
}

void register_benchmarks() {
  const std::vector<ArmCase> cases = arm_cases();
  for (int i = 0; i < static_cast<int>(cases.size()); ++i) {
    const std::string arm_name = "/" + cases[i].name;
    benchmark::RegisterBenchmark(("selfmotion" + arm_name).c_str(), BM_SelfmotionCycle, i)->MinTime(0.5);
    benchmark::RegisterBenchmark(("selfmotion_no_arm_angle" + arm_name).c_str(), BM_SelfmotionCycleWithoutArmAngle, i)
        ->MinTime(0.5);
    benchmark::RegisterBenchmark(("kdl" + arm_name).c_str(), BM_KdlCycle, i)->MinTime(0.5);
  }
}

// One line per arm and computation: median and p99 of single cycles, and KDL's median over ours.
void print_summary() {
  std::printf("\n%-46s %9s %9s %9s\n", "per-cycle set, single cycles", "median", "p99", "KDL/this");
  for (const auto& [name, s] : summaries()) {
    const auto kdl = summaries().find("kdl" + name.substr(name.find('/')));
    std::printf("%-46s %7.0fns %7.0fns", name.c_str(), s.median_ns, s.p99_ns);
    if (name.rfind("kdl/", 0) != 0 && kdl != summaries().end())
      std::printf(" %8.1fx", kdl->second.median_ns / s.median_ns);
    std::printf("\n");
  }
}

}  // namespace
}  // namespace selfmotion::arm

int main(int argc, char** argv) {
  selfmotion::arm::register_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  selfmotion::arm::print_summary();
  return 0;
}
