/* The malloc counter of selfmotion::testing (framework/include/selfmotion/testing/), for the
   tests that compile malloc_counter.c into their own binary. */
#pragma once
#include "../../framework/include/selfmotion/testing/malloc_counter.h"
