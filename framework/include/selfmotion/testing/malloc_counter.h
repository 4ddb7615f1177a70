/* Counting of the calling thread's malloc-family calls in the no-allocation tests (see
   malloc_counter.c): start and stop on the thread under test; other threads are not counted. */
#pragma once

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

void malloc_counter_start(void); /* counts this thread's calls from now on */
long malloc_counter_stop(void);  /* this thread's calls since start */

/* Uncounted malloc and free, for a replaced global operator new and delete. */
void* uncounted_malloc(size_t size);
void uncounted_free(void* p);

#ifdef __cplusplus
}
#endif
