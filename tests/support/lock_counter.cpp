#include "support/lock_counter.hpp"

#include <dlfcn.h>
#include <pthread.h>

#include <atomic>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> locks{0};

template <class F>
F next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}
}  // namespace

namespace selfmotion::testing {
void lock_counter_start() {
  locks = 0;
  counting = true;
}
long lock_counter_stop() {
  counting = false;
  return locks.load();
}
}  // namespace selfmotion::testing

extern "C" int pthread_mutex_lock(pthread_mutex_t* m) {
  static auto real = next<int (*)(pthread_mutex_t*)>("pthread_mutex_lock");
  if (counting.load(std::memory_order_relaxed)) locks.fetch_add(1, std::memory_order_relaxed);
  return real(m);
}

extern "C" int pthread_mutex_trylock(pthread_mutex_t* m) {
  static auto real = next<int (*)(pthread_mutex_t*)>("pthread_mutex_trylock");
  if (counting.load(std::memory_order_relaxed)) locks.fetch_add(1, std::memory_order_relaxed);
  return real(m);
}
