// FakeJoints: a small joint side for the driver's tests, written against docs/PPSECO.md with
// selfmotion::ppseco, independent of the arm simulator. It answers every valid frame at once
// (command: joint rules 1-5, then a status frame; request: an enumeration response) from its own
// thread, over UDP on 127.0.0.1 or any Transport, and records what reached it.
//
// It has no physics: joint i reports q_i = q_of(i, c), a code of the cycle c of the command
// frame it last applied, and a controller that answers q with tau_i = tau_of(q_i) lets the peer
// read back, from each torque frame, the cycle of the state the torque was computed from.
// Faults on demand: dropped commands or statuses, corrupted statuses (CRC fails), a joint that
// stops answering (its entry repeats its last values, applied_sequence included).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "selfmotion/ppseco/frames.hpp"
#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::testing {

struct FakeJointsOptions {
  double command_drop = 0.0;    // a command frame is lost before the joints see it
  double status_drop = 0.0;     // a status frame is lost on its way back
  double status_corrupt = 0.0;  // a status frame arrives with q of joint 1 overwritten (CRC fails)
  int silent_joint = 0;         // 1..7: stops answering after silent_after_commands commands
  std::uint64_t silent_after_commands = 0;
  int enumerated_joints = 7;    // joints listed in enumeration responses
  std::uint64_t seed = 7;
};

struct ReceivedCommand {
  ppseco::CommandFrame frame;
  std::uint64_t newest_status_sent = 0;  // cycle of the newest status sent before it arrived
};

class FakeJoints {
 public:
  static constexpr double kCorruptedQ = 99.0;

  // Joint i's position code for cycle c, and the torque a test controller answers it with:
  // tau_of(q_of(i, c)) = 1e-3 c N m, so state_cycle_of_torque(tau) = c.
  static double q_of(std::size_t i, std::uint64_t cycle) { return 0.01 * static_cast<double>(i + 1) + 1e-6 * static_cast<double>(cycle); }
  static double tau_of(std::size_t i, double q) { return (q - 0.01 * static_cast<double>(i + 1)) * 1e3; }
  static std::uint64_t state_cycle_of_torque(double tau) { return static_cast<std::uint64_t>(std::llround(tau * 1e3)); }

  // UDP on 127.0.0.1 with a kernel-chosen port; connect() names the driver's port.
  explicit FakeJoints(const FakeJointsOptions& options);
  // Any transport (e.g. a pty master for the device transport).
  FakeJoints(const FakeJointsOptions& options, std::unique_ptr<ppseco::Transport> transport);
  ~FakeJoints();

  std::uint16_t port() const { return port_; }
  void connect(std::uint16_t driver_port);
  void start();
  void stop();

  // From now on joint `joint` (1..7) stops answering; 0: every joint answers again.
  void set_silent(int joint);
  void set_drops(double command_drop, double status_drop);
  // Joint `joint` (1..7) latches a fault with these fault bits; clear_fault clears it.
  void inject_fault(int joint, std::uint16_t faults);

  std::vector<ReceivedCommand> commands() const;
  std::uint64_t statuses_sent() const { return statuses_sent_; }
  std::uint64_t statuses_corrupted() const { return statuses_corrupted_; }
  std::uint64_t statuses_dropped() const { return statuses_dropped_; }
  std::uint64_t commands_dropped() const { return commands_dropped_; }
  // The drops (the frame itself, or its answer) of the last command frame that arrived, when it
  // told every joint to disable: the driver's power-down frame at deactivate, which it sends
  // without awaiting an answer. 0 when the last frame was any other.
  std::uint64_t drops_of_last_power_down() const { return last_was_power_down_ ? last_frame_drops_.load() : 0; }
  std::uint64_t enumeration_requests() const { return enumeration_requests_; }

 private:
  struct Joint {
    ppseco::ServoState state = ppseco::ServoState::disabled;
    std::uint16_t faults = 0;
    std::uint32_t applied_sequence = 0;
    std::uint64_t applied_cycle = 0;
    double torque = 0.0;
  };

  void run();
  void handle(const std::uint8_t* bytes, std::size_t size);
  void apply(const ppseco::CommandFrame& frame);
  void answer_status(std::uint64_t cycle);
  void answer_enumeration(std::uint64_t cycle);
  bool chance(double p);

  FakeJointsOptions options_;
  std::unique_ptr<ppseco::Transport> transport_;
  std::uint16_t port_ = 0;
  std::thread thread_;
  std::atomic<bool> running_{false};
  mutable std::mutex mutex_;
  std::array<Joint, ppseco::kJointCount> joints_{};
  int silent_ = 0;
  std::uint64_t applied_commands_ = 0;
  std::uint32_t sequence_ = 1000;
  std::uint64_t newest_status_sent_ = 0;
  std::mt19937_64 rng_;
  double command_drop_ = 0.0;
  double status_drop_ = 0.0;
  std::vector<ReceivedCommand> commands_;
  std::atomic<bool> last_was_power_down_{false};
  std::atomic<std::uint64_t> last_frame_drops_{0};
  std::atomic<std::uint64_t> statuses_sent_{0}, statuses_corrupted_{0}, statuses_dropped_{0}, commands_dropped_{0},
      enumeration_requests_{0};
};

}  // namespace selfmotion::testing
