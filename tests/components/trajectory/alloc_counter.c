/* Counts malloc-family calls while counting is on, by standing in for glibc's entry points and
   forwarding to its internal ones: operator new, Eigen and C libraries all end up here. */
#include <errno.h>
#include <stddef.h>

#include "alloc_counter.h"

void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

static volatile int counting = 0;
static volatile long calls = 0;

void alloc_counter_start(void) {
  calls = 0;
  counting = 1;
}

long alloc_counter_stop(void) {
  counting = 0;
  return calls;
}

static void count(void) {
  if (counting) calls = calls + 1;
}

void* malloc(size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** p, size_t alignment, size_t size) {
  count();
  *p = __libc_memalign(alignment, size);
  return *p ? 0 : ENOMEM;
}
void free(void* p) { __libc_free(p); }
