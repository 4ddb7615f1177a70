// DurationHistogram: durations in fixed bins, for the quantiles a component reports at the end of
// a run (the driver's step times, the controller's frame latency). Real-time safe: add() is a
// few integer operations on storage the object owns; nothing allocates, locks or throws.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace selfmotion {

// Bins bins of bin_ns each from 0, and one overflow bin for everything longer.
template <int Bins>
class DurationHistogram {
 public:
  explicit DurationHistogram(std::int64_t bin_ns) noexcept : bin_ns_(bin_ns) {}

  void add(std::int64_t duration_ns) noexcept {
    const std::int64_t bin = std::clamp<std::int64_t>(duration_ns / bin_ns_, 0, Bins);
    ++counts_[static_cast<std::size_t>(bin)];
    ++count_;
    max_ns_ = count_ == 1 ? duration_ns : std::max(max_ns_, duration_ns);
  }

  void clear() noexcept {
    counts_.fill(0);
    count_ = 0;
    max_ns_ = 0;
  }

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t max_ns() const noexcept { return max_ns_; }

  // The q-quantile as the upper edge of its bin (never below the true quantile); an overflow
  // quantile is the maximum. 0 when empty.
  std::int64_t quantile_ns(double q) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
    std::uint64_t seen = 0;
    for (int b = 0; b < Bins; ++b) {
      seen += counts_[static_cast<std::size_t>(b)];
      if (seen >= rank) return std::min<std::int64_t>((static_cast<std::int64_t>(b) + 1) * bin_ns_, max_ns_);
    }
    return max_ns_;
  }

 private:
  std::int64_t bin_ns_;
  std::array<std::uint32_t, Bins + 1> counts_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace selfmotion
