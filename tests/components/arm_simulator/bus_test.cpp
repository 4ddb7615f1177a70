// The simulator on the bus: a small host written here with selfmotion::ppseco's UDP transport and
// codec talks to a BusSimulator over 127.0.0.1 (the same classes the arm_simulator component
// runs on its bus thread): enumeration, enable, torque control against gravity, the joint-side
// watchdog in both clockings, fault-injection rates, a silent joint, delayed answers, and
// bit-identical lockstep runs.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <optional>
#include <random>
#include <thread>
#include <variant>
#include <vector>

#include "bus_simulator.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace {

using namespace selfmotion;
using namespace std::chrono_literals;
using ppseco::ServoState;
using sim::Vector7;

const std::string kHitArm = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";

Vector7 q0_experiment() {
  Vector7 q;
  q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  return q * M_PI / 180.0;
}

// The joint side in a thread, as the component runs it, and a host socket to talk to it.
class Rig {
 public:
  explicit Rig(const sim::FaultInjection& faults = {}, sim::Clocking clocking = sim::Clocking::kLockstep)
      : robot_(sim::load_robot(kHitArm, scene::Scene{}, "none")),
        plant_(sim::build_model(robot_, scene::Scene{}, {})),
        joints_(config()),
        sim_socket_({{"127.0.0.1", 0}, {"127.0.0.1", 9}}),
        host_({{"127.0.0.1", 0}, {"127.0.0.1", sim_socket_.local_port()}}),
        bus_(plant_, joints_, sim_socket_, faults, clocking) {
    sim_socket_.set_peer({"127.0.0.1", host_.local_port()});
    bus_.reset(q0_experiment());
    running_ = true;
    thread_ = std::thread([this, clocking] {
      if (clocking == sim::Clocking::kLockstep) {
        bus_.run_lockstep(running_);
      } else {
        bus_.run_realtime(running_);
      }
    });
  }
  ~Rig() {
    running_ = false;
    thread_.join();
  }

  const sim::RobotDescription& robot() const { return robot_; }
  sim::BusCounters counters() const { return bus_.counters(); }

  // Sends raw bytes and waits until the simulator has dealt with them.
  void send_bytes(const std::uint8_t* bytes, std::size_t size) {
    const std::uint64_t before = bus_.counters().rx_handled;
    ASSERT_EQ(host_.send({bytes, size}).status, ppseco::TransportStatus::ok);
    // An event wait; the limit (tens of seconds) only ends one that will never succeed.
    for (int i = 0; i < 400000 && bus_.counters().rx_handled == before; ++i) std::this_thread::sleep_for(50us);
    ASSERT_GT(bus_.counters().rx_handled, before) << "the simulator never handled the frame";
  }
  void send(const ppseco::EnumerationRequest& r) {
    std::uint8_t buf[ppseco::kMaxFrameSize];
    send_bytes(buf, ppseco::encode(r, buf));
  }
  void send(const ppseco::CommandFrame& f) {
    std::uint8_t buf[ppseco::kMaxFrameSize];
    send_bytes(buf, ppseco::encode(f, buf));
  }

  // The next datagram within `timeout`, raw.
  std::optional<std::vector<std::uint8_t>> receive(std::chrono::microseconds timeout = 1s) {
    std::uint8_t buf[ppseco::kMaxFrameSize + 16];
    const auto r = host_.receive(buf, timeout);
    if (r.status != ppseco::TransportStatus::ok) return std::nullopt;
    return std::vector<std::uint8_t>(buf, buf + r.size);
  }
  std::optional<ppseco::StatusFrame> receive_status(std::chrono::microseconds timeout = 1s) {
    const auto bytes = receive(timeout);
    ppseco::StatusFrame s;
    if (!bytes || ppseco::decode(*bytes, s) != ppseco::FrameStatus::ok) return std::nullopt;
    return s;
  }

 private:
  sim::JointSideConfig config() const {
    sim::JointSideConfig c;
    c.limits = robot_.limits;
    return c;
  }

  sim::RobotDescription robot_;
  sim::ArmPlant plant_;
  sim::JointSide joints_;
  ppseco::UdpTransport sim_socket_;
  ppseco::UdpTransport host_;
  sim::BusSimulator bus_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

// A host that counts its own sequence numbers.
struct Host {
  std::uint32_t sequence = 100;
  ppseco::EnumerationRequest enumeration(std::uint64_t cycle) { return {sequence++, cycle}; }
  ppseco::CommandFrame uniform(std::uint64_t cycle, ppseco::JointMode mode, std::uint16_t flags,
                               std::uint8_t watchdog = 5) {
    ppseco::CommandFrame f;
    f.sequence = sequence++;
    f.cycle = cycle;
    f.watchdog_cycles = watchdog;
    for (int j = 0; j < 7; ++j) f.joints[j] = {static_cast<std::uint8_t>(j + 1), mode, flags, 0.0, 0.0};
    return f;
  }
  ppseco::CommandFrame torque(std::uint64_t cycle, const Vector7& tau) {
    ppseco::CommandFrame f = uniform(cycle, ppseco::JointMode::torque, 0);
    for (int j = 0; j < 7; ++j) f.joints[j].torque = tau[j];
    return f;
  }
};

Vector7 q_of(const ppseco::StatusFrame& s) {
  Vector7 q;
  for (int j = 0; j < 7; ++j) q[j] = s.joints[j].q;
  return q;
}

bool all_in(const ppseco::StatusFrame& s, ServoState state) {
  for (const auto& j : s.joints) {
    if (j.state != state) return false;
  }
  return true;
}

// Enumerates (cycle 1) and enables (cycle 2); returns the status of cycle 2.
ppseco::StatusFrame bring_up(Rig& rig, Host& host, std::uint8_t watchdog = 5) {
  rig.send(host.enumeration(1));
  const auto response_bytes = rig.receive();
  EXPECT_TRUE(response_bytes.has_value());
  ppseco::EnumerationResponse response;
  EXPECT_EQ(ppseco::decode(*response_bytes, response), ppseco::FrameStatus::ok);
  rig.send(host.uniform(2, ppseco::JointMode::position_hold, ppseco::command_flags::kEnable, watchdog));
  const auto status = rig.receive_status();
  EXPECT_TRUE(status.has_value());
  return status.value_or(ppseco::StatusFrame{});
}

TEST(Bus, EnumerationListsTheSevenJointsInOrder) {
  Rig rig;
  Host host;
  rig.send(host.enumeration(7));
  const auto bytes = rig.receive();
  ASSERT_TRUE(bytes);
  ppseco::EnumerationResponse r;
  ASSERT_EQ(ppseco::decode(*bytes, r), ppseco::FrameStatus::ok);
  EXPECT_EQ(r.cycle, 7u);
  ASSERT_EQ(r.joint_count, 7);
  for (int j = 0; j < 7; ++j) EXPECT_EQ(r.joints[j].joint_id, j + 1);
}

TEST(Bus, EnableThenGravityCompensationThroughTheBusHoldsTheArm) {
  Rig rig;
  Host host;
  const ppseco::StatusFrame enabled = bring_up(rig, host);
  EXPECT_EQ(enabled.cycle, 2u);
  EXPECT_TRUE(all_in(enabled, ServoState::holding));
  for (const auto& j : enabled.joints) EXPECT_EQ(j.applied_sequence, host.sequence - 1);

  // The joint-side hold settles (its lock is a critically damped spring of 10 ms).
  ppseco::StatusFrame settled = enabled;
  for (std::uint64_t c = 3; c < 300; ++c) {
    rig.send(host.uniform(c, ppseco::JointMode::position_hold, 0));
    const auto s = rig.receive_status();
    ASSERT_TRUE(s);
    settled = *s;
  }
  EXPECT_LT((q_of(settled) - q_of(enabled)).cwiseAbs().maxCoeff(), 1e-3);  // held where enabled
  const auto& model = *rig.robot().arm;
  arm::ArmData data(model);
  ppseco::StatusFrame last = settled;
  for (std::uint64_t c = 300; c < 1300; ++c) {
    arm::forward_kinematics(model, data, q_of(last));
    arm::gravity_torques(model, data);
    rig.send(host.torque(c, data.g));
    const auto s = rig.receive_status();
    ASSERT_TRUE(s) << "cycle " << c;
    ASSERT_EQ(s->cycle, c);
    last = *s;
  }
  EXPECT_TRUE(all_in(last, ServoState::torque));
  // One second of torque control from the state of the previous cycle: still where it was.
  EXPECT_LT((q_of(last) - q_of(settled)).cwiseAbs().maxCoeff(), 1e-4);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(last.joints[j].torque, data.g[j], 1e-9);
}

TEST(Bus, InvalidFramesAreIgnoredAndNotAnswered) {
  Rig rig;
  Host host;
  bring_up(rig, host);
  std::uint8_t buf[ppseco::kMaxFrameSize];
  const std::size_t n = ppseco::encode(host.uniform(3, ppseco::JointMode::position_hold, 0), buf);
  buf[40] ^= 0x10;
  rig.send_bytes(buf, n);
  EXPECT_FALSE(rig.receive(20ms));
  EXPECT_EQ(rig.counters().rx_invalid, 1u);
}

// Lockstep: the host's cycles are the clock. N = 5: four silent cycles pass, five brake.
TEST(Bus, LockstepWatchdogBrakesAfterNSilentCycles) {
  Rig rig;
  Host host;
  bring_up(rig, host);
  const Vector7 zero = Vector7::Zero();
  rig.send(host.uniform(3, ppseco::JointMode::position_hold, 0));
  ASSERT_TRUE(rig.receive_status());
  rig.send(host.uniform(8, ppseco::JointMode::position_hold, 0));  // cycles 4..7 silent: 4
  const auto kept = rig.receive_status();
  ASSERT_TRUE(kept);
  EXPECT_TRUE(all_in(*kept, ServoState::holding));
  rig.send(host.torque(14, zero));  // cycles 9..13 silent: 5
  const auto braked = rig.receive_status();
  ASSERT_TRUE(braked);
  for (const auto& j : braked->joints) {
    EXPECT_EQ(j.state, ServoState::fault);
    EXPECT_EQ(j.faults, ppseco::fault_bits::kWatchdogExpired);
  }
  EXPECT_EQ(braked->watchdog_cycles, 5);
  // Braked, the arm stays where it is, and torque commands are ignored until a reset.
  std::optional<ppseco::StatusFrame> later;
  for (std::uint64_t c = 15; c < 515; ++c) {
    rig.send(host.torque(c, zero));
    later = rig.receive_status();
    ASSERT_TRUE(later);
  }
  EXPECT_LT((q_of(*later) - q_of(*braked)).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_TRUE(all_in(*later, ServoState::fault));
  // Operator reset: clear fault -> disabled, enable -> holding.
  rig.send(host.uniform(515, ppseco::JointMode::disable, ppseco::command_flags::kClearFault));
  const auto cleared = rig.receive_status();
  ASSERT_TRUE(cleared);
  EXPECT_TRUE(all_in(*cleared, ServoState::disabled));
  for (const auto& j : cleared->joints) EXPECT_EQ(j.faults, 0);
  rig.send(host.uniform(516, ppseco::JointMode::position_hold, ppseco::command_flags::kEnable));
  const auto holding = rig.receive_status();
  ASSERT_TRUE(holding);
  EXPECT_TRUE(all_in(*holding, ServoState::holding));
}

// Realtime: the joints' own 1 ms clock runs the watchdog while the host is quiet.
TEST(Bus, RealtimeWatchdogBrakesWhenTheHostGoesQuiet) {
  Rig rig({}, sim::Clocking::kRealtime);
  Host host;
  bring_up(rig, host, 255);  // N = 255 while this host paces loosely
  for (std::uint64_t c = 3; c < 40; ++c) {
    rig.send(host.uniform(c, ppseco::JointMode::position_hold, 0, 255));
    ASSERT_TRUE(rig.receive_status());
  }
  rig.send(host.uniform(40, ppseco::JointMode::position_hold, 0, 5));
  const auto before = rig.receive_status();
  ASSERT_TRUE(before);
  EXPECT_TRUE(all_in(*before, ServoState::holding));
  // 100 ticks without a command, N = 5: counted ticks (an event), not 100 ms of wall clock,
  // which a loaded machine may fill with fewer.
  const std::uint64_t quiet_from = rig.counters().steps;
  for (int i = 0; i < 600000 && rig.counters().steps < quiet_from + 100; ++i) std::this_thread::sleep_for(100us);
  ASSERT_GE(rig.counters().steps, quiet_from + 100) << "the joints' clock stopped";
  rig.send(host.uniform(41, ppseco::JointMode::position_hold, 0, 5));
  const auto s = rig.receive_status();
  ASSERT_TRUE(s);
  for (const auto& j : s->joints) {
    EXPECT_EQ(j.state, ServoState::fault);
    EXPECT_EQ(j.faults, ppseco::fault_bits::kWatchdogExpired);
  }
  EXPECT_GE(rig.counters().steps, 100u);
}

TEST(Bus, LockstepFollowsAHostThatRestartsItsCycles) {
  Rig rig;
  Host host;
  bring_up(rig, host, 255);
  rig.send(host.uniform(500, ppseco::JointMode::position_hold, 0, 255));
  ASSERT_TRUE(rig.receive_status());
  const std::uint64_t steps = rig.counters().steps;
  rig.send(host.uniform(3, ppseco::JointMode::position_hold, 0, 255));  // a new driver, from the start
  ASSERT_TRUE(rig.receive_status());
  rig.send(host.uniform(4, ppseco::JointMode::position_hold, 0, 255));
  const auto s = rig.receive_status();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->cycle, 4u);
  EXPECT_EQ(rig.counters().steps, steps + 2);  // one step per cycle again
  EXPECT_EQ(rig.counters().clock_resyncs, 1u);
}

TEST(Bus, TorqueSetpointsAreClampedToTheEffortLimit) {
  Rig rig;
  Host host;
  bring_up(rig, host);
  Vector7 tau = Vector7::Zero();
  tau[2] = 1000.0;  // joint 3: 100 N m in the URDF
  rig.send(host.torque(3, tau));
  const auto s = rig.receive_status();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->joints[2].state, ServoState::torque);
  EXPECT_NEAR(s->joints[2].torque, 100.0, 1e-9);
}

// Binomial tolerance: |k/n - p| within 4.5 standard deviations.
void expect_rate(std::uint64_t k, std::uint64_t n, double p, const char* what) {
  const double tolerance = 4.5 * std::sqrt(p * (1 - p) / static_cast<double>(n));
  EXPECT_NEAR(static_cast<double>(k) / static_cast<double>(n), p, tolerance) << what << ": " << k << " of " << n;
}

TEST(Bus, InjectedFaultRatesAreObservedByTheHost) {
  sim::FaultInjection f;
  f.command_drop = 0.05;
  f.command_corrupt = 0.04;
  f.status_drop = 0.10;
  f.status_corrupt = 0.06;
  f.seed = 1234;
  Rig rig(f);
  Host host;
  constexpr int kFrames = 3000;
  int answered = 0, bad_crc = 0, good = 0;
  for (std::uint64_t c = 1; c <= kFrames; ++c) {
    const sim::BusCounters before = rig.counters();
    rig.send(host.enumeration(c));
    const sim::BusCounters after = rig.counters();
    const std::uint64_t sent = (after.tx_responses - before.tx_responses) - (after.tx_dropped - before.tx_dropped);
    ASSERT_LE(sent, 1u);
    const auto bytes = rig.receive(sent ? 1s : 0us);
    ASSERT_EQ(bytes.has_value(), sent == 1u) << "cycle " << c;
    if (!bytes) continue;
    ++answered;
    ppseco::EnumerationResponse r;
    const ppseco::FrameStatus st = ppseco::decode(*bytes, r);
    if (st == ppseco::FrameStatus::ok) {
      ++good;
    } else {
      ++bad_crc;
      EXPECT_TRUE(st == ppseco::FrameStatus::bad_crc || st == ppseco::FrameStatus::bad_magic ||
                  st == ppseco::FrameStatus::bad_version || st == ppseco::FrameStatus::bad_length ||
                  st == ppseco::FrameStatus::too_short)
          << ppseco::to_string(st);
    }
  }
  const sim::BusCounters c = rig.counters();
  // What the host saw is what the simulator says it injected, exactly.
  EXPECT_EQ(static_cast<std::uint64_t>(bad_crc), c.tx_corrupted);
  EXPECT_EQ(c.rx_invalid, c.rx_corrupted);
  // And the rates are the configured ones.
  expect_rate(c.rx_dropped, kFrames, f.command_drop, "host frames dropped");
  expect_rate(c.rx_corrupted, kFrames - c.rx_dropped, f.command_corrupt, "host frames corrupted");
  const std::uint64_t answers = c.tx_responses;
  EXPECT_EQ(answers, kFrames - c.rx_dropped - c.rx_corrupted);
  expect_rate(c.tx_dropped, answers, f.status_drop, "answers dropped");
  expect_rate(static_cast<std::uint64_t>(bad_crc), answers - c.tx_dropped, f.status_corrupt, "answers corrupted");
  expect_rate(static_cast<std::uint64_t>(answered), kFrames, (1 - 0.05) * (1 - 0.04) * (1 - 0.10),
              "frames answered");
  EXPECT_EQ(good + bad_crc, answered);
}

TEST(Bus, DelayedAnswersArriveTheConfiguredCyclesLater) {
  sim::FaultInjection f;
  f.status_delay = 1.0;
  f.status_delay_cycles = 2;
  Rig rig(f);
  Host host;
  rig.send(host.enumeration(1));
  EXPECT_FALSE(rig.receive(20ms));
  rig.send(host.enumeration(2));
  EXPECT_FALSE(rig.receive(20ms));
  rig.send(host.enumeration(3));  // the tick of cycle 3 releases the answer of cycle 1
  const auto bytes = rig.receive();
  ASSERT_TRUE(bytes);
  ppseco::EnumerationResponse r;
  ASSERT_EQ(ppseco::decode(*bytes, r), ppseco::FrameStatus::ok);
  EXPECT_EQ(r.cycle, 1u);
  EXPECT_EQ(rig.counters().tx_delayed, 3u);
}

TEST(Bus, SilentJointFreezesItsEntryAndLeavesTheEnumeration) {
  sim::FaultInjection f;
  f.silent_joint = 3;
  f.silent_after_cycles = 100;
  Rig rig(f);
  Host host;
  bring_up(rig, host);
  std::optional<ppseco::StatusFrame> s;
  std::uint32_t frozen_sequence = 0;
  for (std::uint64_t c = 3; c < 300; ++c) {
    rig.send(host.uniform(c, ppseco::JointMode::position_hold, 0));
    s = rig.receive_status();
    ASSERT_TRUE(s);
    if (c == 150) frozen_sequence = s->joints[2].applied_sequence;
  }
  EXPECT_EQ(s->joints[2].applied_sequence, frozen_sequence);  // joint 3 stopped answering
  EXPECT_EQ(s->joints[2].state, ServoState::holding);        // as it last said
  EXPECT_EQ(s->joints[1].applied_sequence, host.sequence - 1);
  EXPECT_EQ(s->joints[3].applied_sequence, host.sequence - 1);
  rig.send(host.enumeration(300));
  ppseco::EnumerationResponse r;
  const auto bytes = rig.receive();
  ASSERT_TRUE(bytes);
  ASSERT_EQ(ppseco::decode(*bytes, r), ppseco::FrameStatus::ok);
  ASSERT_EQ(r.joint_count, 6);
  EXPECT_EQ(r.joints[2].joint_id, 4);
}

TEST(Bus, SilentJointCanBeMarkedFaulted) {
  sim::FaultInjection f;
  f.silent_joint = 5;
  f.silent_mode = sim::SilentMode::kInternalFault;
  Rig rig(f);
  Host host;
  rig.send(host.enumeration(1));
  ppseco::EnumerationResponse r;
  const auto bytes = rig.receive();
  ASSERT_TRUE(bytes);
  ASSERT_EQ(ppseco::decode(*bytes, r), ppseco::FrameStatus::ok);
  EXPECT_EQ(r.joint_count, 6);
  rig.send(host.uniform(2, ppseco::JointMode::position_hold, ppseco::command_flags::kEnable));
  const auto s = rig.receive_status();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->joints[4].state, ServoState::fault);
  EXPECT_EQ(s->joints[4].faults, ppseco::fault_bits::kInternal);
  EXPECT_EQ(s->joints[3].state, ServoState::holding);
}

// One scripted session: bring-up, then 1500 cycles of torques with faults injected; every
// datagram the host receives, byte for byte. The commands do not depend on the answers, so two
// sessions send the same bytes however the machine schedules them.
std::vector<std::vector<std::uint8_t>> scripted_session() {
  sim::FaultInjection f;
  f.command_drop = 0.02;
  f.status_drop = 0.02;
  f.status_corrupt = 0.02;
  f.status_delay = 0.02;
  f.seed = 99;
  Rig rig(f);
  Host host;
  std::vector<std::vector<std::uint8_t>> frames;
  const auto drain = [&](std::chrono::microseconds timeout) {
    while (const auto bytes = rig.receive(timeout)) frames.push_back(*bytes);
  };
  const auto& model = *rig.robot().arm;
  arm::ArmData data(model);
  arm::forward_kinematics(model, data, q0_experiment());
  arm::gravity_torques(model, data);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> wiggle(-1.0, 1.0);
  rig.send(host.enumeration(1));
  rig.send(host.uniform(2, ppseco::JointMode::position_hold, ppseco::command_flags::kEnable, 20));
  for (std::uint64_t c = 3; c < 1503; ++c) {
    Vector7 tau = data.g;
    for (int j = 0; j < 7; ++j) tau[j] += wiggle(rng);
    ppseco::CommandFrame frame = host.torque(c, tau);
    frame.watchdog_cycles = 20;
    rig.send(frame);
    drain(0us);
  }
  drain(200ms);
  return frames;
}

TEST(Bus, LockstepRunsAreBitIdentical) {
  const auto first = scripted_session();
  const auto second = scripted_session();
  ASSERT_GT(first.size(), 1300u);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) ASSERT_EQ(first[i], second[i]) << "datagram " << i;
}

}  // namespace
