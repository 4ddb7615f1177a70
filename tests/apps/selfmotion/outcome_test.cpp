// decide_outcome (apps/selfmotion/outcome.cpp) over its cases: each outcome from the facts that
// make it, and the order in which they win when several hold at once.
#include "outcome.hpp"

#include <gtest/gtest.h>

namespace {

using selfmotion::ParamValue;
using selfmotion::cli::decide_outcome;
using selfmotion::cli::Outcome;
using selfmotion::cli::RunEnd;
using Summary = std::map<std::string, ParamValue>;

// What the task monitor reports about the task.
Summary task(bool done, bool stalled, bool timed_out) {
  return {{"task_done", done}, {"stalled", stalled}, {"timed_out", timed_out}, {"min_distance_m", 0.05}};
}

const RunEnd kQuiet{};                          // a node ended the run, no fault
const RunEnd kSignal{"", false, true, false};   // Ctrl-C or SIGTERM
const RunEnd kDuration{"", false, false, true}; // --duration ran out
const RunEnd kFault{"node 'driver': joint 5 faulted: internal (fault bits 0x80) at cycle 5003", false, false, false};
const RunEnd kRefusal{"node 'controller': the start is inside an obstacle", true, false, false};

TEST(Outcome, Names) {
  EXPECT_STREQ(outcome_name(Outcome::kDone), "done");
  EXPECT_STREQ(outcome_name(Outcome::kStalled), "stalled");
  EXPECT_STREQ(outcome_name(Outcome::kFaulted), "faulted");
  EXPECT_STREQ(outcome_name(Outcome::kStopped), "stopped");
  EXPECT_STREQ(outcome_name(Outcome::kTimedOut), "timed_out");
  EXPECT_STREQ(outcome_name(Outcome::kRefused), "refused");
}

TEST(Outcome, EachFromTheFactThatMakesIt) {
  EXPECT_EQ(decide_outcome(kQuiet, task(true, false, false)), Outcome::kDone);
  EXPECT_EQ(decide_outcome(kQuiet, task(false, true, false)), Outcome::kStalled);
  EXPECT_EQ(decide_outcome(kQuiet, task(false, false, true)), Outcome::kTimedOut);
  EXPECT_EQ(decide_outcome(kSignal, task(false, false, false)), Outcome::kStopped);
  EXPECT_EQ(decide_outcome(kDuration, task(false, false, false)), Outcome::kStopped);
  EXPECT_EQ(decide_outcome(kFault, task(false, false, false)), Outcome::kFaulted);
  EXPECT_EQ(decide_outcome(kRefusal, task(false, false, false)), Outcome::kRefused);
}

TEST(Outcome, AFaultWinsWhateverElse) {
  for (bool done : {false, true}) {
    for (bool stalled : {false, true}) {
      for (bool timed_out : {false, true}) {
        RunEnd end = kFault;
        end.signalled = stalled;
        end.duration_reached = timed_out;
        EXPECT_EQ(decide_outcome(end, task(done, stalled, timed_out)), Outcome::kFaulted);
        end.refused = true;
        EXPECT_EQ(decide_outcome(end, task(done, stalled, timed_out)), Outcome::kRefused);
      }
    }
  }
}

TEST(Outcome, DoneBeforeStallsAndStops) {
  // A signal that comes as the settled task stops the run does not undo it.
  EXPECT_EQ(decide_outcome(kSignal, task(true, false, false)), Outcome::kDone);
  EXPECT_EQ(decide_outcome(kDuration, task(true, false, false)), Outcome::kDone);
}

TEST(Outcome, AStallIsSaidWhoeverEndedTheRun) {
  EXPECT_EQ(decide_outcome(kQuiet, task(false, true, true)), Outcome::kStalled);
  EXPECT_EQ(decide_outcome(kSignal, task(false, true, false)), Outcome::kStalled);
  EXPECT_EQ(decide_outcome(kDuration, task(false, true, false)), Outcome::kStalled);
}

TEST(Outcome, TimedOutBeforeStopped) {
  // The monitor's max_duration_s and the user's --duration in the same moment.
  EXPECT_EQ(decide_outcome(kDuration, task(false, false, true)), Outcome::kTimedOut);
}

TEST(Outcome, WithoutATaskMonitor) {
  const Summary none = {{"driver.cycles", std::int64_t{1000}}};
  EXPECT_EQ(decide_outcome(kSignal, none), Outcome::kStopped);
  EXPECT_EQ(decide_outcome(kDuration, none), Outcome::kStopped);
  EXPECT_EQ(decide_outcome(kFault, none), Outcome::kFaulted);
  EXPECT_EQ(decide_outcome(kQuiet, none), Outcome::kDone);  // the graph ended by itself
  // With a monitor whose task is not done, another node's stop is not done.
  EXPECT_EQ(decide_outcome(kQuiet, task(false, false, false)), Outcome::kStopped);
}

TEST(Outcome, AKeyOfTheWrongTypeIsNoWord) {
  const Summary odd = {{"task_done", std::string("true")}, {"stalled", 1.0}};
  EXPECT_EQ(decide_outcome(kSignal, odd), Outcome::kStopped);
}

}  // namespace
