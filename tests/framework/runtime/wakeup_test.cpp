// The runtime's wake-up signal (selfmotion/runtime/wakeup.hpp): a notify before the wait is kept,
// notifies coalesce into one, a wait without one times out, and a notify from another thread
// wakes a sleeping waiter. Nothing here waits on a wall-clock window to pass or fail: the timeouts
// are either met at once or far longer than any scheduling delay (and then not reached).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "selfmotion/runtime/wakeup.hpp"

using selfmotion::detail::Wakeup;

TEST(Wakeup, ANotifyBeforeTheWaitIsKeptAndTakenOnce) {
  Wakeup w;
  w.notify();
  w.notify();  // coalesces with the first
  EXPECT_TRUE(w.wait_for(0));
  EXPECT_FALSE(w.wait_for(0));  // taken: nothing left
}

TEST(Wakeup, AWaitWithoutANotifyTimesOut) {
  Wakeup w;
  EXPECT_FALSE(w.wait_for(1'000'000));  // 1 ms, sleeping on the futex
  w.notify();                           // and the signal still works after a timeout
  EXPECT_TRUE(w.wait_for(0));
}

TEST(Wakeup, ANotifyFromAnotherThreadWakesASleepingWaiter) {
  for (int round = 0; round < 200; ++round) {
    Wakeup w;
    std::atomic<bool> woken{false};
    std::thread waiter([&] { woken = w.wait_for(60'000'000'000); });  // 60 s: never reached
    if (round % 2) std::this_thread::yield();  // the notify before and after the waiter sleeps
    w.notify();
    waiter.join();
    ASSERT_TRUE(woken) << "round " << round;
  }
}
