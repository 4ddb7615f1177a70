// Test support: counts pthread mutex locks of the whole process while counting is on, by
// standing in for pthread_mutex_lock / trylock and forwarding to the real ones.
#pragma once

namespace selfmotion::testing {
void lock_counter_start();
long lock_counter_stop();  // locks since start
}  // namespace selfmotion::testing
