/* Counting of malloc-family calls for the no-allocation tests (alloc_counter.c). */
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

void alloc_counter_start(void);
long alloc_counter_stop(void); /* calls since start */

#ifdef __cplusplus
}
#endif
