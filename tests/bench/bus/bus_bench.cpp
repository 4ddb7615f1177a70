// The PPSeCo bus at 1 kHz in real time against the arm simulator (its own process, its own 1 kHz
// clock, tests/bench/bus/sim.yaml), twice in one invocation on the same machine:
//
//   baseline  a bare loop in this process: absolute 1 ms deadlines (clock_nanosleep), and per
//             cycle the protocol work the driver does, with selfmotion::ppseco only: tick the
//             DriverStateMachine, encode and send the frame, wait up to 800 us for the answer,
//             decode it and feed it back. No component, no runtime, no DDS.
//   driver    `selfmotion run tests/bench/bus/driver.yaml`: the ppseco_driver component at
//             `rate: 1000` in the runtime, publishing JointState on DDS to a gravity-compensation
//             controller on its own thread, whose torques it sends back. Its figures come from the
//             run summary (driver.step_time_*, driver.status_timeouts, the node's deadline misses).
//
// Both count deadline misses the runtime's way (a cycle that ends after the next release counts
// the releases it skipped) and report the cycle time (wake-up to end of the cycle's work): the
// baseline exactly, the driver from its own step-time histogram (5 us bins, upper edge).
//
// The two loops alternate in slices of about 2 s (a fresh simulator each), so that the load of
// a shared machine, which changes over time, weighs on both alike.
//
// usage: bench_bus [SECONDS]   (default 10 per loop)
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/command_builder.hpp"
#include "selfmotion/ppseco/driver_state_machine.hpp"
#include "selfmotion/ppseco/link_counters.hpp"
#include "selfmotion/ppseco/udp_transport.hpp"
#include "support/process.hpp"
#include "support/udp_port.hpp"

namespace {

using namespace selfmotion::ppseco;
using selfmotion::testing::free_udp_port;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kBench = std::string(SELFMOTION_SOURCE_DIR) + "/tests/bench/bus/";
const std::string kUrdf = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";
const std::string kFixtures = std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/test_plugins/ppseco_driver";
constexpr std::int64_t kPeriodNs = 1000000;
constexpr std::int64_t kStatusWaitNs = 800000;

std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

struct Figures {
  std::uint64_t cycles = 0, misses = 0, timeouts = 0, operating = 0;
  double p50_us = -1, p99_us = -1, max_us = -1;
  std::string final_state = "-";
};

// The simulator in its own process for `seconds`, on joint port `sim_port`, driver port `host_port`.
std::thread start_simulator(double seconds, std::uint16_t sim_port, std::uint16_t host_port) {
  const std::string cmd = "SELFMOTION_DOMAIN=59 " + kCli + " run " + kBench + "sim.yaml --log-level warn --duration " +
                          std::to_string(seconds) + " --set sim.urdf=" + kUrdf + " --set sim.local_port=" +
                          std::to_string(sim_port) + " --set sim.peer_port=" + std::to_string(host_port);
  std::thread t([cmd, seconds] {
    const auto r = run_process(cmd, seconds + 30);
    if (r.exit_code != 0) std::fprintf(stderr, "simulator: exit %d\n%s\n", r.exit_code, r.out.c_str());
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // MuJoCo model built, socket bound
  return t;
}

// The bare loop: the driver's protocol work per cycle, nothing else.
Figures bare_loop(double seconds, std::uint16_t host_port, std::uint16_t sim_port) {
  UdpTransport link({{"127.0.0.1", host_port}, {"127.0.0.1", sim_port}});
  DriverStateMachine machine;
  SequenceTracker tracker;
  LinkCounters counters;
  ControllerSetpoint hold;
  std::array<std::uint8_t, kMaxFrameSize> tx{}, rx{};
  std::uint32_t sequence = 1;
  std::vector<double> cycle_us;
  const auto total = static_cast<std::uint64_t>(seconds * 1000);
  cycle_us.reserve(total);
  Figures f;
  std::int64_t next = now_ns();
  while (f.cycles < total) {
    next += kPeriodNs;
    const timespec deadline{static_cast<time_t>(next / 1000000000), static_cast<long>(next % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    const std::int64_t start = now_ns();
    const DriverDecision d = machine.cycle_tick();
    std::size_t size = 0;
    if (d.action == DriverAction::send_enumeration_request) {
      size = encode(EnumerationRequest{sequence++, d.cycle}, tx);
    } else {
      CommandFrame frame;
      build_command_frame(d.action, hold, {sequence++, d.cycle, kDefaultWatchdogCycles}, frame);
      size = encode(frame, tx);
    }
    link.send(std::span<const std::uint8_t>(tx.data(), size));
    bool answered = false;
    while (!answered) {
      const std::int64_t left = std::max<std::int64_t>(0, start + kStatusWaitNs - now_ns());
      const ReceiveResult r = link.receive(rx, std::chrono::microseconds(left / 1000));
      if (r.status != TransportStatus::ok) break;
      const std::span<const std::uint8_t> bytes(rx.data(), r.size);
      FrameHeader h;
      if (!counters.count_decode(decode_header(bytes, h))) continue;
      if (h.type == FrameType::status) {
        StatusFrame s;
        if (counters.count_decode(decode(bytes, s)) && counters.count_sequence(tracker.observe(s.sequence))) {
          machine.status_frame_ok(s);
          answered = s.cycle == d.cycle;
        }
      } else if (h.type == FrameType::enumeration_response) {
        EnumerationResponse e;
        if (counters.count_decode(decode(bytes, e)) && counters.count_sequence(tracker.observe(e.sequence))) {
          machine.enumeration_response_ok(e);
          answered = e.cycle == d.cycle;
        }
      }
    }
    if (!answered) ++f.timeouts;
    const std::int64_t end = now_ns();
    cycle_us.push_back(static_cast<double>(end - start) * 1e-3);
    ++f.cycles;
    f.operating += machine.state() == DriverState::enabled ? 1 : 0;  // holding: no controller here
    const std::int64_t late = end - next;
    if (late > kPeriodNs) {
      const std::int64_t missed = late / kPeriodNs;
      f.misses += static_cast<std::uint64_t>(missed);
      next += missed * kPeriodNs;
    }
  }
  // Power the joints down so the simulator ends without a watchdog fault.
  CommandFrame off;
  off.sequence = sequence++;
  off.cycle = machine.cycle() + 1;
  for (std::size_t i = 0; i < kJointCount; ++i) off.joints[i] = {static_cast<std::uint8_t>(i + 1), JointMode::disable, 0, 0, 0};
  link.send(std::span<const std::uint8_t>(tx.data(), encode(off, tx)));
  f.final_state = to_string(machine.state());
  std::sort(cycle_us.begin(), cycle_us.end());
  f.p50_us = cycle_us[cycle_us.size() / 2];
  f.p99_us = cycle_us[cycle_us.size() * 99 / 100];
  f.max_us = cycle_us.back();
  return f;
}

Figures driver_loop(double seconds, std::uint16_t host_port, std::uint16_t sim_port) {
  const std::string summary = "/tmp/bench_bus_driver.json";
  std::remove(summary.c_str());
  const auto r = run_process("SELFMOTION_DOMAIN=59 SELFMOTION_PLUGIN_PATH=" + kFixtures + " " + kCli + " run " + kBench +
                                 "driver.yaml --log-level warn --duration " + std::to_string(seconds) +
                                 " --summary " + summary + " --set driver.local_port=" + std::to_string(host_port) +
                                 " --set driver.peer_port=" + std::to_string(sim_port),
                             seconds + 30);
  Figures f;
  if (r.exit_code != 0) {
    std::fprintf(stderr, "driver graph: exit %d\n%s\n", r.exit_code, r.out.c_str());
    return f;
  }
  const auto s = nlohmann::json::parse(read_file(summary));
  f.cycles = s.value("driver.cycles", 0u);
  f.timeouts = s.value("driver.status_timeouts", 0u);
  f.operating = s.value("driver.operating_cycles", 0u);
  f.p50_us = s.value("driver.step_time_p50_s", 0.0) * 1e6;
  f.p99_us = s.value("driver.step_time_p99_s", 0.0) * 1e6;
  f.max_us = s.value("driver.step_time_max_s", 0.0) * 1e6;
  f.final_state = s.value("driver.final_state", std::string("-"));
  for (const auto& n : s["nodes"]) {
    if (n["name"] == "driver") f.misses = n["deadline_misses"].get<std::uint64_t>();
  }
  return f;
}

void print_row(const char* name, const Figures& f) {
  auto num = [](double v) { return v < 0 ? std::string("-") : std::to_string(static_cast<int>(v + 0.5)); };
  std::printf("%-34s %7llu %7llu %9llu %10llu %7s %7s %7s  %s\n", name, static_cast<unsigned long long>(f.cycles),
              static_cast<unsigned long long>(f.misses), static_cast<unsigned long long>(f.timeouts),
              static_cast<unsigned long long>(f.operating), num(f.p50_us).c_str(), num(f.p99_us).c_str(),
              num(f.max_us).c_str(), f.final_state.c_str());
}

// Sums the counts; p50 and p99 are the median of the slices' figures, max the largest.
Figures combine(const std::vector<Figures>& slices) {
  Figures f;
  std::vector<double> p50, p99;
  for (const Figures& s : slices) {
    f.cycles += s.cycles;
    f.misses += s.misses;
    f.timeouts += s.timeouts;
    f.operating += s.operating;
    f.max_us = std::max(f.max_us, s.max_us);
    p50.push_back(s.p50_us);
    p99.push_back(s.p99_us);
    f.final_state = s.final_state;
  }
  std::sort(p50.begin(), p50.end());
  std::sort(p99.begin(), p99.end());
  f.p50_us = p50[p50.size() / 2];
  f.p99_us = p99[p99.size() / 2];
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::stod(argv[1]) : 10.0;
  // The two loops alternate in slices, so a change in the machine's load hits both alike.
  const int slices = std::max(1, static_cast<int>(seconds / 2.0));
  const double slice_s = seconds / slices;
  const std::uint16_t host_port = free_udp_port();
  std::uint16_t sim_port = free_udp_port();
  while (sim_port == host_port) sim_port = free_udp_port();

  std::vector<Figures> bare, driver;
  std::printf("%-34s %7s %7s %9s %10s %7s %7s %7s  %s\n", "slice", "cycles", "misses", "timeouts", "in control",
              "p50 us", "p99 us", "max us", "final state");
  for (int i = 0; i < slices; ++i) {
    std::thread sim = start_simulator(slice_s + 2, sim_port, host_port);
    bare.push_back(bare_loop(slice_s, host_port, sim_port));
    sim.join();
    print_row("  bare loop", bare.back());
    sim = start_simulator(slice_s + 3, sim_port, host_port);
    driver.push_back(driver_loop(slice_s, host_port, sim_port));
    sim.join();
    print_row("  ppseco_driver", driver.back());
  }

  std::printf("\nPPSeCo bus at 1 kHz against arm_simulator (own process, realtime clock), %.0f s per loop in %d "
              "alternating slices, this machine\n",
              seconds, slices);
  std::printf("%-34s %7s %7s %9s %10s %7s %7s %7s  %s\n", "loop", "cycles", "misses", "timeouts", "in control",
              "p50 us", "p99 us", "max us", "last final state");
  print_row("bare loop (ppseco library only)", combine(bare));
  print_row("ppseco_driver in the runtime", combine(driver));
  std::printf("in control: cycles holding (bare loop, no controller) / operating on torques (driver)\n"
              "cycle time: wake-up to the end of the cycle's work, the status wait included; p50 and p99 are\n"
              "the median over the slices; the driver's from its step histogram (5 us bins, upper edge);\n"
              "misses counted the runtime's way in both. A final state fault: the joints' 5 ms watchdog\n"
              "tripped during a scheduling stall of this machine.\n");
  return combine(driver).cycles > 0 ? 0 : 1;
}
