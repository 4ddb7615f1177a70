// Test support: counts the pthread mutex locks of the calling thread while it has counting on,
// by standing in for pthread_mutex_lock / trylock and forwarding to the next definition (glibc's,
// or a sanitizer's interceptor). Other threads are not counted.
#pragma once

namespace selfmotion::testing {
void lock_counter_start();  // counts this thread's locks from now on
long lock_counter_stop();   // this thread's locks since start
}  // namespace selfmotion::testing
