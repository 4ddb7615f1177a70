// Private to selfmotion_ppseco: waiting on a descriptor until an absolute steady-clock deadline.
#pragma once

#include <poll.h>

#include <chrono>

namespace selfmotion::ppseco::detail {

enum class WaitResult { ready, timeout, hangup, error };

// Waits until `fd` has `events` (POLLIN or POLLOUT) or the deadline passes; EINTR restarts.
WaitResult wait_for(int fd, short events, std::chrono::steady_clock::time_point deadline) noexcept;

}  // namespace selfmotion::ppseco::detail
