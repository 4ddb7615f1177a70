/* Counts the malloc-family calls of the calling thread while it has counting on. Eigen's heap
   goes through malloc, and so does operator new, so nothing in any library escapes it; other
   threads (Cyclone's, a component's own) allocate as they like and are not counted, so they
   cannot fail a test of the thread under test.

   A plain build stands in for glibc's entry points and forwards to its internal ones. A build
   with ASan or TSan must not: the sanitizer owns malloc, and a replacement would hand its
   pointers to glibc (and runs before TSan has started, which crashes it). There the count comes
   from the sanitizer's own allocation hook, which sees every allocation of its allocator. */
#include <errno.h>
#include <stddef.h>

#include "../include/selfmotion/testing/malloc_counter.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SELFMOTION_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SELFMOTION_SANITIZER_ALLOCATOR 1
#endif
#endif

/* Thread-local and zero-initialised: no constructor, no allocation to reach them (static TLS of
   the executable), so they can be read inside malloc itself. */
static _Thread_local int counting = 0;
static _Thread_local long count = 0;

void malloc_counter_start(void) {
  count = 0;
  counting = 1;
}

long malloc_counter_stop(void) {
  counting = 0;
  return count;
}

#ifdef SELFMOTION_SANITIZER_ALLOCATOR

#include <stdlib.h>

/* From the sanitizers' public <sanitizer/allocator_interface.h>, which GCC does not install. */
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                              void (*free_hook)(const volatile void*));

static _Thread_local int uncounted = 0;

static void on_malloc(const volatile void* p, size_t size) {
  (void)p;
  (void)size;
  if (counting && !uncounted) count = count + 1;
}

static void on_free(const volatile void* p) { (void)p; }

/* Runs when the test binary is loaded, after the sanitizer's own start-up. */
__attribute__((constructor)) static void install_hooks(void) {
  __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}

void* uncounted_malloc(size_t size) {
  uncounted = 1;
  void* p = malloc(size);
  uncounted = 0;
  return p;
}

void uncounted_free(void* p) { free(p); }

#else

void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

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

#endif
