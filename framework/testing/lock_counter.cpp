#include "selfmotion/testing/lock_counter.hpp"

#include <dlfcn.h>
#include <pthread.h>

namespace {
// Thread-local, constant-initialised: readable inside pthread_mutex_lock without a guard.
thread_local bool counting = false;
thread_local long locks = 0;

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
  return locks;
}
}  // namespace selfmotion::testing

extern "C" int pthread_mutex_lock(pthread_mutex_t* m) {
  static auto real = next<int (*)(pthread_mutex_t*)>("pthread_mutex_lock");
  if (counting) ++locks;
  return real(m);
}

extern "C" int pthread_mutex_trylock(pthread_mutex_t* m) {
  static auto real = next<int (*)(pthread_mutex_t*)>("pthread_mutex_trylock");
  if (counting) ++locks;
  return real(m);
}
