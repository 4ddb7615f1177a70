// The experiment spec's pieces that decide a result: when a run counts as failed (exit status,
// outcome, fault) and how an expectation judges a summary value. The cases are written out by
// hand, with the verdict a reader of docs/EXPERIMENT.md expects.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../../../apps/selfmotion/experiment_spec.hpp"
#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::cli::ExperimentSpec;
using selfmotion::cli::load_experiment_spec;
using selfmotion::cli::run_failure;

int exited(int code) { return W_EXITCODE(code, 0); }
int signalled(int sig) { return W_EXITCODE(0, sig); }

TEST(RunFailure, ASucceededRunHasNoReason) {
  const json done = {{"outcome", "done"}, {"fault", ""}};
  EXPECT_EQ(run_failure(exited(0), &done), "");
  // Before every graph reports an outcome: exit 0 and no fault is a success.
  const json no_outcome = {{"fault", ""}};
  EXPECT_EQ(run_failure(exited(0), &no_outcome), "");
}

TEST(RunFailure, AnOutcomeOtherThanDoneFailsEvenWithExitZero) {
  const json stalled = {{"outcome", "stalled"}, {"fault", ""}};
  EXPECT_EQ(run_failure(exited(0), &stalled), "outcome stalled");
  const json timed_out = {{"outcome", "timed_out"}, {"fault", ""}};
  EXPECT_EQ(run_failure(exited(0), &timed_out), "outcome timed_out");
}

TEST(RunFailure, AnOutcomeTheRunExpectsIsLeftToItsExpectation) {
  // A baseline that must stall names its outcome in expect:; the expectation judges it.
  const json stalled = {{"outcome", "stalled"}, {"fault", ""}};
  EXPECT_EQ(run_failure(exited(0), &stalled, true), "");
  // A fault or a non-zero exit still fails it.
  const json faulted = {{"outcome", "faulted"}, {"fault", "joint 2 faulted"}};
  EXPECT_EQ(run_failure(exited(1), &faulted, true), "exit 1, fault: joint 2 faulted");
}

TEST(RunFailure, AFaultIsNamed) {
  const json faulted = {{"outcome", "faulted"}, {"fault", "joint 2: velocity limit at cycle 812"}};
  EXPECT_EQ(run_failure(exited(1), &faulted), "exit 1, outcome faulted, fault: joint 2: velocity limit at cycle 812");
  const json fault_only = {{"fault", "driver: bus timeout"}};
  EXPECT_EQ(run_failure(exited(0), &fault_only), "fault: driver: bus timeout");
}

TEST(RunFailure, NoSummaryOrADeadProcess) {
  EXPECT_EQ(run_failure(exited(2), nullptr), "exit 2, no summary written");
  EXPECT_EQ(run_failure(signalled(9), nullptr), "killed by signal 9, no summary written");
  EXPECT_EQ(run_failure(-1, nullptr), "could not be started, no summary written");
  EXPECT_EQ(run_failure(exited(0), nullptr), "no summary written");
}

// Expectations are parsed at load; here each form judges values on both sides of its bound.
TEST(Expectation, EachFormJudgesBothSides) {
  const std::string graph = std::string(SELFMOTION_SOURCE_DIR) + "/configs/solar_panel.yaml";
  const std::string file = "/tmp/selfmotion_experiment_spec_test.yaml";
  selfmotion::testing::write_file(
      file, "runs:\n  - name: a\n    graph: " + graph +
                "\n    expect: {collided: false, d: \">= 0.045\", e: \"<= 0.001\", n: \"== 3\", m: 3, "
                "r: \"0.040 .. 0.044\", outcome: stalled}\n");
  std::vector<std::string> errors;
  const ExperimentSpec spec = load_experiment_spec(file, {}, errors);
  ASSERT_TRUE(errors.empty()) << errors.front();
  ASSERT_EQ(spec.runs.size(), 1u);
  const auto& expect = spec.runs[0].expect;
  ASSERT_EQ(expect.size(), 7u);
  auto judge = [&](const std::string& key, const json& value, std::string* why = nullptr) {
    for (const auto& e : expect) {
      if (e.key != key) continue;
      std::string w;
      const bool ok = e.check(json{{key, value}}, w);
      if (why) *why = w;
      return ok;
    }
    ADD_FAILURE() << "no expectation " << key;
    return false;
  };
  EXPECT_TRUE(judge("collided", false));
  EXPECT_FALSE(judge("collided", true));
  EXPECT_FALSE(judge("collided", 0));  // a number is not a boolean
  EXPECT_TRUE(judge("d", 0.045));
  EXPECT_TRUE(judge("d", 0.05));
  std::string why;
  EXPECT_FALSE(judge("d", 0.0449, &why));
  EXPECT_EQ(why, "d = 0.0449, expected >= 0.045");
  EXPECT_TRUE(judge("e", 0.001));
  EXPECT_FALSE(judge("e", 0.0011));
  EXPECT_TRUE(judge("n", 3));
  EXPECT_FALSE(judge("n", 4));
  EXPECT_TRUE(judge("m", 3.0));
  EXPECT_TRUE(judge("r", 0.040));
  EXPECT_TRUE(judge("r", 0.044));
  EXPECT_FALSE(judge("r", 0.0441, &why));
  EXPECT_EQ(why, "r = 0.0441, expected in [0.04, 0.044]");
  EXPECT_FALSE(judge("r", "0.042", &why));  // text is not a number
  EXPECT_EQ(why, "r = \"0.042\", expected a number 0.040 .. 0.044");
  EXPECT_TRUE(judge("outcome", "stalled"));
  EXPECT_FALSE(judge("outcome", "done", &why));
  EXPECT_EQ(why, "outcome = \"done\", expected stalled");
  EXPECT_FALSE(judge("outcome", 1));  // a number is not the word
  std::string missing;
  EXPECT_FALSE(expect[1].check(json::object(), missing));
  EXPECT_EQ(missing, "d: missing from the summary");
}

}  // namespace
