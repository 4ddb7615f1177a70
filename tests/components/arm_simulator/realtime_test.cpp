// The simulator's 1 kHz path allocates nothing: a lockstep bus cycle (decode, joint side, MuJoCo
// step, status frame, UDP send, fault injection) and the ground truth. Counts C++ allocations
// (this binary's global operator new) and MuJoCo's own (mju_user_malloc) while a guard is armed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "bus_simulator.hpp"
#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace {
// Per thread: only the thread under test is counted (nothing else can fail the test).
thread_local bool guard_armed = false;
thread_local int guarded_allocations = 0;

void* counting_mujoco_malloc(std::size_t size) {
  if (guard_armed) ++guarded_allocations;
  return std::aligned_alloc(64, (size + 63) / 64 * 64);  // MuJoCo expects 64-byte alignment
}
}  // namespace

void* operator new(std::size_t size) {
  if (guard_armed) ++guarded_allocations;
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }

namespace {

using namespace selfmotion;

struct Guard {
  Guard() {
    guarded_allocations = 0;
    guard_armed = true;
  }
  ~Guard() { guard_armed = false; }
  int allocations() const { return guarded_allocations; }
};

TEST(Realtime, GuardCountsBothKindsOfAllocation) {
  mju_user_malloc = counting_mujoco_malloc;
  mju_user_free = std::free;
  Guard guard;
  void* volatile a = ::operator new(16);
  ::operator delete(a);
  void* b = mju_malloc(16);
  mju_free(b);
  EXPECT_EQ(guard.allocations(), 2);
}

TEST(Realtime, BusCycleAndTruthAllocateNothing) {
  mju_user_malloc = counting_mujoco_malloc;  // before any model exists, so every free matches
  mju_user_free = std::free;
  const scene::Scene scene = scene::load_scene_file(std::string(SELFMOTION_SOURCE_DIR) + "/configs/scenes/solar_panel.yaml");
  const sim::RobotDescription robot = sim::load_robot("", scene, "");
  sim::ModelOptions mo;
  mo.coulomb_friction = 0.3;
  mo.viscous_friction = 0.5;
  sim::ArmPlant plant(sim::build_model(robot, scene, mo));
  sim::JointSideConfig jc;
  jc.limits = robot.limits;
  sim::JointSide joints(jc);
  ppseco::UdpTransport sink({{"127.0.0.1", 0}, {"127.0.0.1", 9}});
  ppseco::UdpTransport socket({{"127.0.0.1", 0}, {"127.0.0.1", sink.local_port()}});
  sim::FaultInjection f;
  f.command_corrupt = 0.05;
  f.status_corrupt = 0.05;
  f.status_delay = 0.05;
  f.status_drop = 0.05;
  f.silent_joint = 4;
  f.silent_after_cycles = 500;
  sim::BusSimulator bus(plant, joints, socket, f, sim::Clocking::kLockstep);
  sim::Vector7 q0;
  q0 << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  bus.reset(q0 * M_PI / 180.0);

  std::uint8_t frame[ppseco::kMaxFrameSize], drained[ppseco::kMaxFrameSize];
  ppseco::CommandFrame command;
  command.watchdog_cycles = 50;
  sim::Truth truth;
  int allocations = 0;
  for (std::uint64_t c = 1; c <= 2000; ++c) {
    command.sequence = static_cast<std::uint32_t>(c);
    command.cycle = c;
    for (int j = 0; j < 7; ++j) {
      command.joints[j] = {static_cast<std::uint8_t>(j + 1),
                           c < 1000 ? ppseco::JointMode::position_hold : ppseco::JointMode::torque,
                           static_cast<std::uint16_t>(c == 1 ? ppseco::command_flags::kEnable : 0), 0.5, 0.0};
    }
    const std::size_t n = ppseco::encode(command, frame);
    {
      Guard guard;
      bus.on_datagram({frame, n});
      plant.compute_truth(truth);
      allocations += guard.allocations();
    }
    while (sink.receive(drained, std::chrono::microseconds(0)).status == ppseco::TransportStatus::ok) {
    }
  }
  {
    Guard guard;
    for (int k = 0; k < 100; ++k) bus.tick();  // the realtime clock's path
    allocations += guard.allocations();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(bus.counters().steps, 2100u);
  EXPECT_GT(bus.counters().tx_delayed, 0u);
}

}  // namespace
