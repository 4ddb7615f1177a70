#include "selfmotion/ppseco/transport.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <ctime>

#include "poll_wait.hpp"

namespace selfmotion::ppseco {

const char* to_string(TransportStatus status) noexcept {
  switch (status) {
    case TransportStatus::ok: return "ok";
    case TransportStatus::timeout: return "timeout";
    case TransportStatus::would_block: return "would_block";
    case TransportStatus::truncated: return "truncated";
    case TransportStatus::too_large: return "too_large";
    case TransportStatus::closed: return "closed";
    case TransportStatus::io_error: return "io_error";
  }
  return "unknown";
}

namespace detail {

WaitResult wait_for(int fd, short events, std::chrono::steady_clock::time_point deadline) noexcept {
  for (;;) {
    const auto remaining = deadline - std::chrono::steady_clock::now();
    const std::int64_t nanoseconds = std::max<std::int64_t>(
        0, std::chrono::duration_cast<std::chrono::nanoseconds>(remaining).count());
    const timespec wait{static_cast<time_t>(nanoseconds / 1'000'000'000),
                        static_cast<long>(nanoseconds % 1'000'000'000)};
    pollfd descriptor{fd, events, 0};
    const int ready = ppoll(&descriptor, 1, &wait, nullptr);
    if (ready < 0) {
      if (errno == EINTR) continue;
      return WaitResult::error;
    }
    if (ready == 0) return WaitResult::timeout;
    const bool wanted = (descriptor.revents & events) != 0;
    const bool broken = (descriptor.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0;
    return !wanted && broken ? WaitResult::hangup : WaitResult::ready;
  }
}

}  // namespace detail
}  // namespace selfmotion::ppseco
