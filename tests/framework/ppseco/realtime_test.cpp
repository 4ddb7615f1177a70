// The calls the driver makes inside its 1 kHz loop allocate nothing: this binary replaces the
// global operator new and counts the calls made while a guard is armed.
#include <gtest/gtest.h>

#include <sys/socket.h>

#include <array>
#include <cstdlib>
#include <new>

#include "sample_frames.hpp"
#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/command_builder.hpp"
#include "selfmotion/ppseco/device_transport.hpp"
#include "selfmotion/ppseco/driver_state_machine.hpp"
#include "selfmotion/ppseco/in_process_link.hpp"
#include "selfmotion/ppseco/link_counters.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"

namespace {

// Per thread: only the thread under test is counted (nothing else can fail the test).
thread_local bool guard_armed = false;
thread_local int guarded_allocations = 0;

class AllocationGuard {
 public:
  AllocationGuard() {
    guarded_allocations = 0;
    guard_armed = true;
  }
  ~AllocationGuard() { guard_armed = false; }
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;
  int allocations() const { return guarded_allocations; }
};

}  // namespace

void* operator new(std::size_t size) {
  if (guard_armed) ++guarded_allocations;
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept {
  std::free(memory);
}
void operator delete(void* memory, std::size_t) noexcept {
  std::free(memory);
}

namespace selfmotion::ppseco {
namespace {

using namespace std::chrono_literals;

TEST(Realtime, TheGuardSeesAnAllocation) {
  AllocationGuard guard;
  void* volatile memory = ::operator new(16);  // a plain call: no new-expression to elide
  ::operator delete(memory);
  EXPECT_EQ(guard.allocations(), 1);
}

TEST(Realtime, CodecAndDriverLogicAllocateNothing) {
  test::FrameSampler sampler(51);
  const CommandFrame command = sampler.command();
  const StatusFrame status = sampler.status();
  DriverStateMachine machine;
  SequenceTracker tracker;
  LinkCounters counters;
  std::array<std::uint8_t, kMaxFrameSize> wire{};

  AllocationGuard guard;
  for (int cycle = 0; cycle < 100; ++cycle) {
    const DriverDecision decision = machine.cycle_tick();
    CommandFrame built;
    build_command_frame(decision.action, ControllerSetpoint{}, {0, decision.cycle, 5}, built);
    std::size_t size = encode(command, wire);
    CommandFrame command_back;
    FrameHeader header;
    decode_header(std::span(wire).first(size), header);
    counters.count_decode(decode(std::span(wire).first(size), command_back));
    size = encode(status, wire);
    StatusFrame status_back;
    counters.count_decode(decode(std::span(wire).first(size), status_back));
    counters.count_sequence(
        tracker.observe(status_back.sequence + static_cast<std::uint32_t>(cycle)));
    status_back.cycle = decision.cycle;
    machine.status_frame_ok(status_back);
    machine.command_received(decision.cycle);
    size = encode(EnumerationRequest{1, 2}, wire);
    EnumerationRequest request;
    decode(std::span(wire).first(size), request);
    machine.status_frame_bad();
  }
  const int allocations = guard.allocations();
  EXPECT_EQ(allocations, 0);
}

TEST(Realtime, TransportsAllocateNothingOnceOpen) {
  UdpTransport host({{"127.0.0.1", 0}, {"127.0.0.1", 1}});
  UdpTransport joints({{"127.0.0.1", 0}, {"127.0.0.1", host.local_port()}});
  host.set_peer({"127.0.0.1", joints.local_port()});
  std::array<int, 2> ends{};
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, ends.data()), 0);
  DeviceTransport device_host(ends[0], "host end");
  DeviceTransport device_joints(ends[1], "joint end");
  std::array<std::uint8_t, kMaxFrameSize> wire{};
  std::array<std::uint8_t, kMaxFrameSize> received{};
  const std::size_t size = encode(EnumerationRequest{1, 2}, wire);
  const auto link = InProcessLink::named("realtime_test");
  const auto in_process_host = link->host_end();
  const auto in_process_joints = link->joint_end();
  struct Answer final : FrameHandler {
    Transport* joints = nullptr;
    void on_frame(std::span<const std::uint8_t> frame) noexcept override { joints->send(frame); }
  } answer;
  answer.joints = in_process_joints.get();
  ASSERT_TRUE(link->attach(&answer));

  int failures = 0;  // counted, not asserted, inside the guard: a failing assertion allocates
  AllocationGuard guard;
  for (int n = 0; n < 50; ++n) {
    failures += host.send(std::span(wire).first(size)).status != TransportStatus::ok;
    failures += joints.receive(received, 2s).status != TransportStatus::ok;
    failures += device_host.send(std::span(wire).first(size)).status != TransportStatus::ok;
    failures += device_joints.receive(received, 2s).status != TransportStatus::ok;
  }
  failures += joints.receive(received, 0us).status != TransportStatus::timeout;
  // The in-process link: the host's send runs the handler, which answers through the joints' end.
  failures += in_process_host->send(std::span(wire).first(size)).status != TransportStatus::ok;
  failures += in_process_host->receive(received, 0us).status != TransportStatus::ok;
  failures += in_process_host->receive(received, 0us).status != TransportStatus::timeout;
  const int allocations = guard.allocations();
  link->detach(&answer);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace selfmotion::ppseco
