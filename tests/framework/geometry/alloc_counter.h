/* Counting of malloc-family calls (alloc_counter.c). */
#pragma once

#ifdef __cplusplus
extern "C" {
#endif

void alloc_counter_arm(void);
long alloc_counter_disarm(void); /* calls since arm */

#ifdef __cplusplus
}
#endif
