// The driver's step() allocates nothing: this binary replaces the global operator new and counts
// the calls the stepping thread makes while a guard is armed around step(), in the steady
// operating loop, in safe hold and while frames are dropped (and logged, unthrottled here).
// The plugin is loaded by the real PluginRegistry and talks to FakeJoints over UDP on 127.0.0.1
// (domain 53). Cyclone DDS (C) allocates with malloc, which this does not count; every C++
// allocation, ours, spdlog's and fmt's, is counted.
#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <thread>

#include "fake_joints.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"
#include "support/udp_port.hpp"

namespace {

// Per thread: FakeJoints and Cyclone's threads allocate as they like.
thread_local bool guard_armed = false;
std::atomic<long> guarded_allocations{0};

}  // namespace

// GCC cannot see that the replaced operator new below takes its memory from malloc.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  if (guard_armed) guarded_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }

namespace {

using namespace selfmotion;
using namespace selfmotion::testing;

constexpr std::uint32_t kDomain = 53;

const PluginRegistry& registry() {
  static PluginRegistry r({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  return r;
}

// Input "command" reads sm/ctl/command; relative paths from the source tree; the logger's sink
// is replaced by a null sink below.
TestContextOptions driver_options() {
  TestContextOptions o;
  o.input_prefix = "sm/ctl/";
  o.test_depth = 100000;
  o.base_dir = SELFMOTION_SOURCE_DIR;
  o.log_to = LogTo::kCapture;
  o.log_level = spdlog::level::debug;
  return o;
}

TEST(PpsecoDriverRealtime, TheGuardSeesAnAllocation) {
  guarded_allocations = 0;
  guard_armed = true;
  void* volatile memory = ::operator new(16);
  guard_armed = false;
  ::operator delete(memory);
  EXPECT_EQ(guarded_allocations.load(), 1);
}

TEST(PpsecoDriverRealtime, StepsAllocateNothing) {
  FakeJoints peer({});
  const std::uint16_t driver_port = free_udp_port();
  peer.connect(driver_port);
  auto library = registry().find("ppseco_driver", PluginKind::kComponent);
  PluginInstance<Component> driver(library, static_cast<Component*>(library->create()));
  TestContext ctx(library->manifest(),
                  {{"urdf", std::string("configs/robots/hit_arm.urdf")},
                   {"local_port", static_cast<std::int64_t>(driver_port)},
                   {"peer_port", static_cast<std::int64_t>(peer.port())},
                   {"health_rate_hz", 100.0},
                   {"log_throttle_s", 0.0}},
                  participant(kDomain), driver_options());
  ctx.logger()->sinks().clear();
  ctx.logger()->sinks().push_back(std::make_shared<spdlog::sinks::null_sink_mt>());
  ASSERT_TRUE(driver->configure(ctx).ok());
  ASSERT_TRUE(driver->activate().ok());
  peer.start();

  long allocations = 0;
  std::uint32_t last_state = 0;
  std::array<int, 6> cycles_in{};
  // n steps at 1 kHz (or, with until_state, until the driver reports that state, at most n).
  auto run = [&](int n, bool answer, std::uint32_t until_state = 0) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < n; ++k) {
      if (until_state != 0 && last_state == until_state) return;
      std::this_thread::sleep_until(t0 + std::chrono::microseconds(1000 * k));
      guarded_allocations = 0;
      guard_armed = true;
      driver->step(StepInfo{0, static_cast<std::uint64_t>(k), 1000000, false});
      guard_armed = false;
      allocations += guarded_allocations.load();
      const auto fresh = ctx.published<msg::JointState>("joint_state");
      if (fresh.empty()) continue;
      last_state = fresh.back().driver_state;
      ++cycles_in[last_state];
      if (!answer) continue;
      msg::JointCommand c{};
      c.state_cycle = fresh.back().stamp.cycle;
      c.mode = selfmotion_msgs_kCommandModeTorque;
      for (std::size_t i = 0; i < 7; ++i) c.tau[i] = FakeJoints::tau_of(i, fresh.back().q[i]);
      ctx.push("command", c);
    }
  };
  // Enumeration, enable, first logs: allocations allowed. Waits for the event (operating), not
  // for a number of wall-clock cycles: on a loaded machine a late command sends the driver to a
  // safe hold first, and it comes back.
  run(20000, true, 3u);
  ASSERT_EQ(last_state, 3u);
  allocations = 0;
  cycles_in = {};
  run(500, true);
  // Whatever states a loaded machine's late commands caused (operating, safe hold and back),
  // none allocated; operating was among them.
  EXPECT_EQ(allocations, 0) << "operating";
  EXPECT_GT(cycles_in[3], 0);
  peer.set_drops(0.05, 0.05);
  run(500, true);
  EXPECT_EQ(allocations, 0) << "operating with lost frames, counted and logged";
  peer.set_drops(0, 0);
  run(100, false);  // the controller falls silent
  EXPECT_EQ(last_state, 4u);
  EXPECT_EQ(allocations, 0) << "safe hold";
  driver->deactivate();
  driver->cleanup();
}

}  // namespace
