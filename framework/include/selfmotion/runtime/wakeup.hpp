// A binary wake-up signal from any number of notifying threads to one waiting thread (a node's
// thread, or a component's own thread handing work to its step), on a Linux futex.
//
// notify() makes a system call only when the waiter sleeps. A node whose own step triggers it
// again (the lockstep driver: its command comes back inline on its own thread) or that is still
// busy costs one atomic exchange. std::counting_semaphore::release (libstdc++ 12) makes the futex
// call every time: some 1.2 us a cycle on this project's test machine, on the loop's path.
#pragma once

#include <linux/futex.h>
#include <sched.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>

#include "selfmotion/runtime/clock.hpp"

namespace selfmotion::detail {

class Wakeup {
 public:
  // Sets the signal; wakes the waiter if it sleeps. Any thread; no allocation, no lock.
  void notify() noexcept {
    if (word_.exchange(kSignalled, std::memory_order_acq_rel) == kSleeping) futex(FUTEX_WAKE_PRIVATE, 1, nullptr);
  }

  // The waiting thread only: waits until the signal is set or `timeout_ns` have passed; true
  // (the signal taken, cleared) or false (timed out).
  bool wait_for(std::int64_t timeout_ns) noexcept {
    // A short spin first, as libstdc++'s waits do: a signal that comes within a few microseconds
    // is taken without sleeping and being woken.
    for (int i = 0; i < 16; ++i) {
      std::uint32_t v = kSignalled;
      if (word_.compare_exchange_strong(v, kIdle, std::memory_order_acq_rel)) return true;
      if (i >= 12) sched_yield();
#if defined(__x86_64__) || defined(__i386__)
      else __builtin_ia32_pause();
#endif
    }
    const std::int64_t deadline = monotonic_ns() + timeout_ns;
    for (;;) {
      std::uint32_t v = word_.load(std::memory_order_acquire);
      if (v == kSignalled) {
        if (word_.compare_exchange_strong(v, kIdle, std::memory_order_acq_rel)) return true;
        continue;
      }
      if (v == kIdle && !word_.compare_exchange_strong(v, kSleeping, std::memory_order_acq_rel)) continue;
      const std::int64_t left = deadline - monotonic_ns();
      if (left <= 0) {
        std::uint32_t sleeping = kSleeping;
        if (word_.compare_exchange_strong(sleeping, kIdle, std::memory_order_acq_rel)) return false;
        continue;  // notified meanwhile
      }
      const timespec relative{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
      futex(FUTEX_WAIT_PRIVATE, kSleeping, &relative);  // returns at once if the word moved on
    }
  }

 private:
  static constexpr std::uint32_t kIdle = 0, kSignalled = 1, kSleeping = 2;  // kSleeping: not signalled
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                std::atomic<std::uint32_t>::is_always_lock_free);

  void futex(int op, std::uint32_t value, const timespec* timeout) noexcept {
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word_), op, value, timeout, nullptr, 0);
  }

  std::atomic<std::uint32_t> word_{kIdle};
};

}  // namespace selfmotion::detail
