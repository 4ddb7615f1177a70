// The paper's experiment end to end, as the README's first command runs it: the baseline must
// hit the panel, every avoidance run must keep its distance and track the task, the sets must
// agree on their steady state, and the four figures must be drawn. Lockstep, so the result
// does not depend on how loaded the machine is.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/process.hpp"

namespace {

using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

// Runs `selfmotion experiment` on configs/experiments/SPEC.yaml with the DDS domains from
// `domain` on (the base plus the run's number) and returns its summary; empty when it failed.
json run_experiment(const std::string& spec, int domain, const std::string& out, double time_limit_s) {
  std::filesystem::remove_all(out);
  const auto r = run_process("SELFMOTION_DOMAIN=" + std::to_string(domain) + " " + std::string(SELFMOTION_BINARY_DIR) +
                                 "/bin/selfmotion experiment " + SELFMOTION_SOURCE_DIR + "/configs/experiments/" + spec +
                                 ".yaml --out " + out + " 2>&1",
                             time_limit_s);
  EXPECT_EQ(r.exit_code, 0) << r.out.substr(r.out.size() > 6000 ? r.out.size() - 6000 : 0);
  if (r.exit_code != 0) return json();
  return json::parse(read_file(out + "/summary.json"));
}

// The baseline hits the panel; every avoidance set keeps its distance, tracks the task, misses
// no deadline; the sets agree on their steady state.
void expect_the_papers_thresholds(const json& s) {
  const json& runs = s["runs"];
  EXPECT_TRUE(runs["baseline"]["collided"].get<bool>());
  for (const char* name : {"set1", "set2", "set3"}) {
    const json& run = runs[name];
    EXPECT_FALSE(run["collided"].get<bool>()) << name;
    EXPECT_GE(run["min_distance_m"].get<double>(), 0.045) << name;
    EXPECT_LE(run["max_ee_error_m"].get<double>(), 0.001) << name;
    EXPECT_LE(run["final_ee_error_m"].get<double>(), 0.0001) << name;
    EXPECT_EQ(run["deadline_misses"].get<int>(), 0) << name;
  }
  for (const auto& a : s["agreements"]) EXPECT_TRUE(a["ok"].get<bool>()) << a.dump();
}

TEST(Experiment, SolarPanelMeetsThePapersFigures) {
  // The runs take DDS domains 81..90: no other test uses them.
  const std::string out = "/tmp/selfmotion_experiment_test";
  const json s = run_experiment("solar_panel", 80, out, 880);
  ASSERT_FALSE(s.is_null());
  expect_the_papers_thresholds(s);
  // The panel from the two cameras' map alone: never seen farther than it is.
  const json& map_only = s["runs"]["map_only"];
  EXPECT_FALSE(map_only["collided"].get<bool>());
  EXPECT_GE(map_only["min_distance_m"].get<double>(), 0.045);
  EXPECT_EQ(map_only["perception_overstated_cycles"].get<int>(), 0);
  EXPECT_LE(map_only["perception_overstatement_max_m"].get<double>(), 0.001);
  EXPECT_LE(map_only["perception_understatement_max_m"].get<double>(), 0.00866);
  EXPECT_GT(map_only["perception_compared_cycles"].get<int>(), 5000);
  for (const char* png : {"fig5a_distance.png", "fig5b_repulsion.png", "fig5c_arm_angle.png", "fig6_ee_error.png"}) {
    const std::string bytes = read_file(out + "/" + png);
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
}

// The same experiment on a second S-R-S arm written by someone else (the KUKA iiwa 14), in its
// own scene, held to the same thresholds.
TEST(Experiment, Iiwa14PanelMeetsTheSameThresholds) {
  // The runs take DDS domains 95..98: no other test uses them.
  const json s = run_experiment("iiwa14_panel", 94, "/tmp/selfmotion_experiment_iiwa14_test", 600);
  ASSERT_FALSE(s.is_null());
  expect_the_papers_thresholds(s);
}

}  // namespace
