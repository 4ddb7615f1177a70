// Test support: a one-sided permutation test for benchmarks that alternate two conditions on a
// shared machine, whose stalls make per-run counts (deadline misses, say) noise around a rate.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace selfmotion::testing {

// How often a random half of `per_run` (the runs' counts, both conditions) holds at least
// `observed` in total: the chance that a condition's runs gather that many by luck alone. A small
// p (under 0.05) means the condition whose runs summed to `observed` had more than chance explains.
inline double permutation_p(std::vector<long long> per_run, long long observed, int shuffles = 100000) {
  std::mt19937 gen(20261213);
  int as_many = 0;
  for (int k = 0; k < shuffles; ++k) {
    std::shuffle(per_run.begin(), per_run.end(), gen);
    long long half = 0;
    for (std::size_t i = 0; i < per_run.size() / 2; ++i) half += per_run[i];
    as_many += half >= observed;
  }
  return static_cast<double>(as_many) / shuffles;
}

}  // namespace selfmotion::testing
