// The driver's safety promises checked over long random runs of a misbehaving bus and
// controller (frames lost, delayed, repeated; commands late or missing), against the frames
// the machine asks to send rather than against its internals.
#include <gtest/gtest.h>

#include <deque>
#include <random>

#include "driver_fixture.hpp"
#include "selfmotion/ppseco/driver_state_machine.hpp"

namespace selfmotion::ppseco {
namespace {

using test::all_joints_at;
using test::status_at;

struct RunOutcome {
  std::uint64_t torque_cycles = 0;
  std::uint64_t max_age_sent = 0;
};

struct Misbehaviour {
  double answer = 1.0;      // chance the joints answer a cycle's frame
  int answer_delay = 0;     // at most this many cycles late
  double compute = 1.0;     // chance the controller answers a state
  int compute_delay = 0;    // at most this many cycles late
  double bad_frames = 0.0;  // chance of a refused frame per cycle
};

struct InFlight {
  std::uint64_t deliver_at;
  std::uint64_t cycle;
  bool enumeration;
};

RunOutcome random_run(std::uint64_t seed, const Misbehaviour& bus, std::uint32_t k) {
  DriverLimits limits;
  limits.max_command_age_cycles = k;
  DriverStateMachine machine(limits);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> chance(0.0, 1.0);
  std::uniform_int_distribution<int> answer_delay(0, bus.answer_delay);
  std::uniform_int_distribution<int> compute_delay(0, bus.compute_delay);
  std::deque<InFlight> answers;
  std::deque<InFlight> commands;
  bool kept = false;
  std::uint64_t kept_state_cycle = 0;
  RunOutcome run;
  for (int n = 0; n < 20000; ++n) {
    const DriverDecision decision = machine.cycle_tick();
    if (decision.action == DriverAction::send_torque_command) {
      EXPECT_TRUE(kept);
      const std::uint64_t age = decision.cycle - kept_state_cycle;
      EXPECT_LE(age, k) << "torque built on a state " << age << " cycles old";
      run.max_age_sent = std::max(run.max_age_sent, age);
      ++run.torque_cycles;
    }
    if (chance(rng) < bus.answer) {
      const bool enumeration = decision.action == DriverAction::send_enumeration_request;
      answers.push_back({decision.cycle + answer_delay(rng), decision.cycle, enumeration});
    }
    if (chance(rng) < bus.bad_frames) machine.status_frame_bad();
    // Delays differ per frame, so deliver whatever is due, in whatever order it was queued.
    for (auto it = answers.begin(); it != answers.end();) {
      if (it->deliver_at > decision.cycle) {
        ++it;
        continue;
      }
      if (it->enumeration) {
        machine.enumeration_response_ok(all_joints_at(it->cycle));
      } else if (machine.status_frame_ok(status_at(it->cycle, ServoState::holding)) !=
                     DriverState::fault &&
                 chance(rng) < bus.compute) {
        commands.push_back({decision.cycle + compute_delay(rng), it->cycle, false});
      }
      it = answers.erase(it);
    }
    for (auto it = commands.begin(); it != commands.end();) {
      if (it->deliver_at > decision.cycle) {
        ++it;
        continue;
      }
      if (machine.command_received(it->cycle)) {
        kept = true;
        kept_state_cycle = it->cycle;
      }
      it = commands.erase(it);
    }
  }
  return run;
}

TEST(DriverInvariants, NoTorqueCommandIsBuiltOnAStateOlderThanK) {
  const Misbehaviour bus{0.9, 3, 0.9, 4, 0.01};
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    for (const std::uint32_t k : {1u, 3u, 6u}) {
      const RunOutcome run = random_run(seed, bus, k);
      EXPECT_LE(run.max_age_sent, k);
      if (k == 6) {
        EXPECT_GT(run.torque_cycles, 1000u) << "seed " << seed;
      }
    }
  }
}

TEST(DriverInvariants, AnIdealBusOperatesEveryCycleOnceEnabled) {
  const RunOutcome run = random_run(7, Misbehaviour{}, 3);
  EXPECT_EQ(run.torque_cycles, 20000u - 2);  // cycle 1 enumerates, cycle 2 enables
  EXPECT_EQ(run.max_age_sent, 1u);
}

TEST(DriverInvariants, ASilentControllerNeverGetsTorqueSent) {
  Misbehaviour bus;
  bus.compute = 0.0;
  EXPECT_EQ(random_run(8, bus, 3).torque_cycles, 0u);
}

}  // namespace
}  // namespace selfmotion::ppseco
