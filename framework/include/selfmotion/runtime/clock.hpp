// The runtime's clock: CLOCK_MONOTONIC in nanoseconds, the time base of StepInfo::time_ns,
// Context::now_ns() (in a realtime graph) and the stamps components put on what they publish.
// One clock_gettime (served by the vDSO on Linux, no system call): no allocation, no lock, no
// exception; safe in the 1 kHz loop. std::chrono::steady_clock reads the same clock on Linux.
#pragma once

#include <time.h>

#include <cstdint>

namespace selfmotion {

inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace selfmotion
