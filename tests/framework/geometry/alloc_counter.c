/* Counts malloc-family calls while armed, by standing in for glibc's entry points and
   forwarding to its internal ones; operator new goes through malloc, so it is counted too. */
#include <errno.h>
#include <stddef.h>

#include "alloc_counter.h"

void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

static volatile int armed = 0;
static volatile long calls = 0;

void alloc_counter_arm(void) {
  calls = 0;
  armed = 1;
}

long alloc_counter_disarm(void) {
  armed = 0;
  return calls;
}

static void note(void) {
  if (armed) calls = calls + 1;
}

void* malloc(size_t size) {
  note();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  note();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** p, size_t alignment, size_t size) {
  note();
  *p = __libc_memalign(alignment, size);
  return *p ? 0 : ENOMEM;
}
void free(void* p) { __libc_free(p); }
