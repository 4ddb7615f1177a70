/* The malloc counter of selfmotion::testing compiled into the test binary itself (the tests
   that do not link selfmotion::conformance, which carries it). */
#include "../../framework/testing/malloc_counter.c"
