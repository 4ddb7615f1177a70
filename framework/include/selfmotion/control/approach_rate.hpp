// How fast the nearest obstacle closes in, for a law's repulsion (docs/CONTROL_LAWS.md,
// "Moving obstacles: lead and acceleration bound"). The change of d_min over a window of cycles
// (at least one camera frame, since the map's distance moves in steps), low-passed with time
// constant tau_s. A law then repels on the distance lead_s ahead, d - lead_s max(0, -rate) (at
// most lead_max), so that an obstacle that comes fast is yielded to early and gently instead of
// all at once at d_safe. Only a closing distance leads; a receding one and one at rest are as
// measured. Real-time safe: a fixed array, no allocation, no lock, no throw.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace selfmotion::control {

struct ApproachRate {
  static constexpr int kMaxWindow = 2048;
  int window = 100;        // cycles, 2..kMaxWindow
  double tau_s = 0.02;     // low-pass time constant
  double lead_s = 0.0;     // 0: off, the paper's law
  double lead_max = 0.025; // m
  double range = 0.15;     // m: farther than this (or nothing seen) the history starts again, so
                           // an obstacle that comes into view is not taken for one closing in

  std::array<double, kMaxWindow> history{};
  int filled = 0, head = 0;
  double rate = 0.0;  // m/s, negative while closing in

  void reset() noexcept {
    filled = 0;
    head = 0;
    rate = 0.0;
  }
  // One cycle: d_min as the controller sees it, `present` false when there is no distance.
  // The rate needs a whole window of distances within `range`. Returns the lead [m] for repel().
  double update(double d_min, double dt, bool present) noexcept {
    if (lead_s <= 0.0) return 0.0;
    if (!present || !std::isfinite(d_min) || !(dt > 0) || d_min > range) {
      reset();
      return 0.0;
    }
    history[static_cast<std::size_t>(head)] = d_min;
    head = (head + 1) % window;
    if (filled < window) ++filled;
    if (filled == window) {
      // head is now the oldest entry, written window - 1 cycles ago.
      const double raw = (d_min - history[static_cast<std::size_t>(head)]) / ((window - 1) * dt);
      rate += std::min(1.0, dt / tau_s) * (raw - rate);
    }
    return std::min(lead_max, lead_s * std::max(0.0, -rate));
  }
};

}  // namespace selfmotion::control
