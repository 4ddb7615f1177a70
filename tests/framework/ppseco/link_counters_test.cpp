#include "selfmotion/ppseco/link_counters.hpp"

#include <gtest/gtest.h>

#include "printers.hpp"

namespace selfmotion::ppseco {
namespace {

TEST(SequenceTracker, AcceptsTheFirstAndThenSuccessors) {
  SequenceTracker tracker;
  EXPECT_EQ(tracker.observe(10).verdict, SequenceVerdict::first);
  EXPECT_EQ(tracker.observe(11).verdict, SequenceVerdict::in_order);
  EXPECT_EQ(tracker.observe(12).verdict, SequenceVerdict::in_order);
}

TEST(SequenceTracker, WrapsAroundWithoutAGap) {
  SequenceTracker tracker;
  tracker.observe(0xFFFFFFFEu);
  EXPECT_EQ(tracker.observe(0xFFFFFFFFu).verdict, SequenceVerdict::in_order);
  const SequenceCheck wrapped = tracker.observe(0);
  EXPECT_EQ(wrapped.verdict, SequenceVerdict::in_order);
  EXPECT_EQ(wrapped.lost, 0u);
  EXPECT_EQ(tracker.observe(1).verdict, SequenceVerdict::in_order);
}

TEST(SequenceTracker, CountsAGapAcrossTheWrap) {
  SequenceTracker tracker;
  tracker.observe(0xFFFFFFFDu);
  const SequenceCheck check = tracker.observe(2);  // skipped FFFFFFFE, FFFFFFFF, 0, 1
  EXPECT_EQ(check.verdict, SequenceVerdict::gap);
  EXPECT_EQ(check.lost, 4u);
  EXPECT_TRUE(check.accepted());
}

TEST(SequenceTracker, RefusesRepeatsAndOlderFramesAcrossTheWrap) {
  SequenceTracker tracker;
  tracker.observe(1);
  EXPECT_EQ(tracker.observe(1).verdict, SequenceVerdict::stale);
  EXPECT_EQ(tracker.observe(0).verdict, SequenceVerdict::stale);
  EXPECT_EQ(tracker.observe(0xFFFFFFFFu).verdict,
            SequenceVerdict::stale);  // older, before the wrap
  EXPECT_FALSE(tracker.observe(0xFFFFFFF0u).accepted());
  EXPECT_EQ(tracker.observe(2).verdict, SequenceVerdict::in_order);  // refused frames moved nothing
}

TEST(SequenceTracker, HalfTheSpaceAheadIsTheBoundary) {
  SequenceTracker tracker;
  tracker.observe(0);
  const SequenceCheck far_gap = tracker.observe(0x7FFFFFFFu);
  EXPECT_EQ(far_gap.verdict, SequenceVerdict::gap);
  EXPECT_EQ(far_gap.lost, 0x7FFFFFFEu);
  SequenceTracker other;
  other.observe(0);
  EXPECT_EQ(other.observe(0x80000000u).verdict, SequenceVerdict::stale);
}

TEST(SequenceTracker, ResynchronisesWhenThePeerRestarts) {
  SequenceTracker tracker;
  tracker.observe(5000);
  for (std::uint32_t s = 0; s + 1 < SequenceTracker::kResyncAfterStale; ++s) {
    EXPECT_EQ(tracker.observe(s).verdict, SequenceVerdict::stale) << s;
  }
  EXPECT_EQ(tracker.observe(SequenceTracker::kResyncAfterStale - 1).verdict,
            SequenceVerdict::resynchronised);
  EXPECT_EQ(tracker.observe(SequenceTracker::kResyncAfterStale).verdict, SequenceVerdict::in_order);
}

TEST(SequenceTracker, AnAcceptedFrameBreaksAStaleRun) {
  SequenceTracker tracker;
  tracker.observe(100);
  for (std::uint32_t s = 0; s + 1 < SequenceTracker::kResyncAfterStale; ++s) tracker.observe(1);
  EXPECT_EQ(tracker.observe(101).verdict, SequenceVerdict::in_order);
  EXPECT_EQ(tracker.observe(1).verdict, SequenceVerdict::stale);
}

TEST(SequenceTracker, ResetForgetsTheLastSequence) {
  SequenceTracker tracker;
  tracker.observe(100);
  tracker.reset();
  EXPECT_EQ(tracker.observe(3).verdict, SequenceVerdict::first);
}

TEST(LinkCounters, CountDecodeFailuresByKind) {
  LinkCounters counters;
  EXPECT_TRUE(counters.count_decode(FrameStatus::ok));
  EXPECT_FALSE(counters.count_decode(FrameStatus::bad_crc));
  EXPECT_FALSE(counters.count_decode(FrameStatus::bad_crc));
  EXPECT_FALSE(counters.count_decode(FrameStatus::too_short));
  EXPECT_FALSE(counters.count_decode(FrameStatus::non_finite_value));
  counters.count_timeout();
  EXPECT_EQ(counters.crc_errors, 2u);
  EXPECT_EQ(counters.malformed_frames, 2u);
  EXPECT_EQ(counters.timeouts, 1u);
  EXPECT_EQ(counters.frames_accepted, 0u);  // accepted only once the sequence is checked too
}

TEST(LinkCounters, CountSequenceOutcomes) {
  LinkCounters counters;
  SequenceTracker tracker;
  for (const std::uint32_t s : {1u, 2u, 5u, 5u, 3u, 6u})
    counters.count_sequence(tracker.observe(s));
  EXPECT_EQ(counters.frames_accepted, 4u);
  EXPECT_EQ(counters.lost_frames, 2u);
  EXPECT_EQ(counters.stale_frames, 2u);
}

}  // namespace
}  // namespace selfmotion::ppseco
