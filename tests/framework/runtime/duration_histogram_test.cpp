// DurationHistogram against a brute force: the exact quantile of the sorted samples (the
// ceil(q n)-th smallest). The histogram's answer is the upper edge of that sample's bin, capped at
// the maximum: never below the exact quantile, less than a bin above it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "selfmotion/runtime/duration_histogram.hpp"

namespace {

std::int64_t exact_quantile(std::vector<std::int64_t> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))));
  return v[rank - 1];
}

TEST(DurationHistogram, QuantilesWithinABinAboveTheExactOnes) {
  constexpr std::int64_t kBin = 1000;
  selfmotion::DurationHistogram<100> h(kBin);  // 0 to 100 us, then overflow
  std::mt19937_64 gen(7);
  std::lognormal_distribution<double> d(std::log(20000.0), 0.6);  // median 20 us, a tail past 100 us
  std::vector<std::int64_t> samples;
  for (int i = 0; i < 20000; ++i) {
    samples.push_back(static_cast<std::int64_t>(d(gen)));
    h.add(samples.back());
  }
  EXPECT_EQ(h.count(), samples.size());
  EXPECT_EQ(h.max_ns(), *std::max_element(samples.begin(), samples.end()));
  for (const double q : {0.0, 0.01, 0.25, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const std::int64_t exact = exact_quantile(samples, q);
    const std::int64_t got = h.quantile_ns(q);
    if (exact >= 100 * kBin) {
      EXPECT_EQ(got, h.max_ns()) << "q " << q << ": in the overflow bin the quantile is the maximum";
    } else {
      EXPECT_GE(got, exact) << "q " << q;
      EXPECT_LT(got, exact + kBin) << "q " << q;
    }
  }
}

TEST(DurationHistogram, ExactAtBinEdgesEmptyAndCleared) {
  selfmotion::DurationHistogram<10> h(100);
  EXPECT_EQ(h.quantile_ns(0.5), 0);
  for (int i = 0; i < 4; ++i) h.add(100);  // every sample the same: the cap makes the answer exact
  EXPECT_EQ(h.quantile_ns(0.5), 100);
  EXPECT_EQ(h.quantile_ns(1.0), 100);
  h.add(-5);  // a negative duration (clocks of two hosts) counts in the first bin, not out of range
  EXPECT_EQ(h.count(), 5u);
  EXPECT_EQ(h.quantile_ns(0.2), 100);  // first bin's upper edge, capped at the maximum
  h.clear();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.max_ns(), 0);
}

}  // namespace
