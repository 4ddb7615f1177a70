#include "selfmotion/ppseco/link_counters.hpp"

namespace selfmotion::ppseco {

SequenceCheck SequenceTracker::observe(std::uint32_t sequence) noexcept {
  if (!has_last_) {
    has_last_ = true;
    last_ = sequence;
    return {SequenceVerdict::first, 0};
  }
  const std::uint32_t ahead = sequence - last_;  // modulo 2^32, so the wrap needs no special case
  if (ahead == 0 || ahead >= (1u << 31)) {
    if (++stale_in_a_row_ < kResyncAfterStale) return {SequenceVerdict::stale, 0};
    stale_in_a_row_ = 0;
    last_ = sequence;
    return {SequenceVerdict::resynchronised, 0};
  }
  stale_in_a_row_ = 0;
  last_ = sequence;
  if (ahead == 1) return {SequenceVerdict::in_order, 0};
  return {SequenceVerdict::gap, ahead - 1};
}

void SequenceTracker::reset() noexcept {
  has_last_ = false;
  last_ = 0;
  stale_in_a_row_ = 0;
}

bool LinkCounters::count_decode(FrameStatus status) noexcept {
  if (status == FrameStatus::ok) return true;
  if (status == FrameStatus::bad_crc) {
    ++crc_errors;
  } else {
    ++malformed_frames;
  }
  return false;
}

bool LinkCounters::count_sequence(const SequenceCheck& check) noexcept {
  if (!check.accepted()) {
    ++stale_frames;
    return false;
  }
  lost_frames += check.lost;
  ++frames_accepted;
  return true;
}

}  // namespace selfmotion::ppseco
