/* Counting of malloc-family calls in the no-allocation test (see malloc_counter.c). */
#pragma once

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

void malloc_counter_start(void);
long malloc_counter_stop(void); /* calls since start */

/* Uncounted malloc and free, for a replaced global operator new and delete. */
void* uncounted_malloc(size_t size);
void uncounted_free(void* p);

#ifdef __cplusplus
}
#endif
