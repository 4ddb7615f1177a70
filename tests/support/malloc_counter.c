/* Counts every malloc-family call of the process while counting is on, by standing in for
   glibc's entry points and forwarding to its internal ones. Eigen's heap goes through malloc,
   and so does operator new, so nothing in any library escapes it. */
#include <errno.h>
#include <stddef.h>

#include "malloc_counter.h"

void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

static volatile int counting = 0;
static volatile long count = 0;

void malloc_counter_start(void) {
  count = 0;
  counting = 1;
}

long malloc_counter_stop(void) {
  counting = 0;
  return count;
}

static void note(void) {
  if (counting) count = count + 1;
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

void* uncounted_malloc(size_t size) { return __libc_malloc(size); }

void uncounted_free(void* p) { __libc_free(p); }
