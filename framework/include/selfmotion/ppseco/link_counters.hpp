// Bookkeeping a PPSeCo receiver keeps per direction: which frames were lost, repeated or late
// (by sequence number, across the 2^32 wrap), and how many were refused and why. The counters
// feed the Health message (crc_errors, timeouts, dropped, rejected). No I/O, no clock, no
// allocation; not thread-safe (one instance belongs to one receiving loop).
#pragma once

#include <cstdint>

#include "selfmotion/ppseco/codec.hpp"

namespace selfmotion::ppseco {

enum class SequenceVerdict : std::uint8_t {
  first,           // nothing seen before (or after reset()): accepted
  in_order,        // exactly the successor of the last accepted sequence
  gap,             // newer than expected: accepted, `lost` frames were skipped
  stale,           // the last accepted sequence again, or older: refuse the frame
  resynchronised,  // kResyncAfterStale stale frames in a row: the peer restarted, accepted
};

struct SequenceCheck {
  SequenceVerdict verdict = SequenceVerdict::first;
  std::uint32_t lost = 0;  // frames missing between the last accepted one and this one
  bool accepted() const noexcept { return verdict != SequenceVerdict::stale; }
};

class SequenceTracker {
 public:
  // A peer that restarts counts from 0 again; this many refused frames in a row means it did.
  static constexpr std::uint32_t kResyncAfterStale = 8;

  // Serial-number arithmetic (RFC 1982): a sequence less than 2^31 ahead is newer.
  SequenceCheck observe(std::uint32_t sequence) noexcept;
  void reset() noexcept;

 private:
  bool has_last_ = false;
  std::uint32_t last_ = 0;
  std::uint32_t stale_in_a_row_ = 0;
};

struct LinkCounters {
  std::uint64_t frames_accepted = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t malformed_frames = 0;  // refused by the decoder for any reason but the CRC
  std::uint64_t lost_frames = 0;       // skipped sequence numbers
  std::uint64_t stale_frames = 0;      // repeated or out-of-order sequence numbers
  std::uint64_t timeouts = 0;          // cycles in which the expected frame did not arrive

  // Counts one decoder verdict; returns whether the frame may be used.
  bool count_decode(FrameStatus status) noexcept;
  // Counts one sequence check; returns whether the frame may be used.
  bool count_sequence(const SequenceCheck& check) noexcept;
  void count_timeout() noexcept { ++timeouts; }
};

}  // namespace selfmotion::ppseco
