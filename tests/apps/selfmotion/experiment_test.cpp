// The paper's experiment end to end, as the README's first command runs it: every obstacle from
// the cameras' map, the baseline must hit the panel, every avoidance run must keep its distance
// and track the task, perception must never overstate the distance, the sets must agree as the
// spec says, and the four figures must be drawn. Lockstep, so the result does not depend on how
// loaded the machine is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>
#include <vector>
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
// no deadline; the sets agree as the spec says.
void expect_the_papers_thresholds(const json& s, std::initializer_list<const char*> avoiding) {
  const json& runs = s["runs"];
  EXPECT_TRUE(runs["baseline"]["collided"].get<bool>());
  for (const char* name : avoiding) {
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
  // The runs take DDS domains 81..93: no other test uses them.
  const std::string out = std::string(SELFMOTION_BINARY_DIR) + "/test_out/experiment_solar_panel";
  const json s = run_experiment("solar_panel", 80, out, 1500);
  ASSERT_FALSE(s.is_null());
  const auto sensed = {"set1", "set2", "set3", "observer_set1", "observer_set2", "observer_set3", "speed_bound_set1",
                       "stiff20_set1", "stiff20_set2", "stiff20_set3"};
  expect_the_papers_thresholds(s, sensed);
  expect_the_papers_thresholds(s, {"known_fixture_set1"});
  // The panel from the two cameras' map alone: never seen farther than it is, every cloud fused.
  for (const char* name : sensed) {
    const json& run = s["runs"][name];
    EXPECT_EQ(run["perception_overstated_cycles"].get<int>(), 0) << name;
    EXPECT_LE(run["perception_overstatement_max_m"].get<double>(), 0.001) << name;
    EXPECT_LE(run["perception_understatement_max_m"].get<double>(), 0.00866) << name;
    EXPECT_GT(run["perception_compared_cycles"].get<int>(), 5000) << name;
    EXPECT_EQ(run["fusion.clouds_lost"].get<int>(), 0) << name;
    EXPECT_GT(run["fusion.clouds_fused"].get<int>(), 200) << name;
  }
  // The ground-truth row: the monitor measures the known panel as the simulator does.
  const json& known = s["runs"]["known_fixture_set1"];
  EXPECT_LE(known["perception_overstatement_max_m"].get<double>(), 0.0005);
  EXPECT_LE(known["perception_understatement_max_m"].get<double>(), 0.0005);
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
  const json s = run_experiment("iiwa14_panel", 94, std::string(SELFMOTION_BINARY_DIR) + "/test_out/experiment_iiwa14",
                                600);
  ASSERT_FALSE(s.is_null());
  expect_the_papers_thresholds(s, {"set1", "set2", "set3"});
}

// Things that move, from the three cameras' map in lockstep (configs/experiments/
// moving_obstacles.yaml): every run meets its expectations (avoided by self-motion, the tool
// held short of a ball in its own path, the map cleared of what has gone), and the plots exist.
// The oracle of "cleared": the simulator's truth says the obstacle is beyond d_max (0.2 m) from
// the arm; the controller must see nothing within d_max by three frames (300 ms) later.
TEST(Experiment, MovingObstaclesAreAvoidedHeldForAndCleared) {
  // The runs take DDS domains 161..165: no other test uses them.
  const std::string out = std::string(SELFMOTION_BINARY_DIR) + "/test_out/experiment_moving_obstacles";
  const json s = run_experiment("moving_obstacles", 160, out, 600);
  ASSERT_FALSE(s.is_null());
  for (const char* name : {"ball_cross", "ball_cross_30hz", "capsule_sweep", "ball_in_tool_path", "panel_removed"}) {
    const json& run = s["runs"][name];
    EXPECT_EQ(run["outcome"], "done") << name;
    EXPECT_FALSE(run["collided"].get<bool>()) << name;
    EXPECT_EQ(run["fusion.clouds_lost"].get<int>(), 0) << name;
  }
  EXPECT_GT(s["runs"]["ball_in_tool_path"]["emergency_cycles"].get<int>(), 1000);
  for (const char* name : {"capsule_sweep", "ball_in_tool_path", "panel_removed"}) {
    const auto column = [&](const std::string& file, const char* key) {
      std::vector<std::pair<double, double>> rows;
      std::istringstream in(read_file(out + "/" + name + "/" + file));
      std::string line;
      std::getline(in, line);
      std::vector<std::string> names;
      for (std::stringstream h(line); std::getline(h, line, ',');) names.push_back(line);
      const auto at = std::find(names.begin(), names.end(), key) - names.begin();
      for (std::string row; std::getline(in, row);) {
        std::vector<std::string> cells;
        for (std::stringstream r(row); std::getline(r, line, ',');) cells.push_back(line);
        rows.emplace_back(1e-9 * std::stod(cells[0]), std::stod(cells[static_cast<std::size_t>(at)]));
      }
      return rows;
    };
    const auto truth = column("truth.csv", "min_distance");
    const auto seen = column("distance.csv", "min_distance");
    ASSERT_GT(truth.size(), 10000u) << name;
    // The last time the truth came from within d_max to beyond it: the obstacle has gone.
    double gone = -1;
    for (std::size_t k = 1; k < truth.size(); ++k)
      if (truth[k - 1].second < 0.2 && truth[k].second >= 0.2) gone = truth[k].first;
    ASSERT_GT(gone, 0) << name;
    double clear = -1;
    for (const auto& [t, d] : seen)
      if (t >= gone && d >= 0.2 - 1e-9) {
        clear = t;
        break;
      }
    ASSERT_GT(clear, 0) << name << ": never cleared";
    std::printf("%s: gone at %.3f s, the map clear of it at %.3f s\n", name, gone, clear);
    EXPECT_LE(clear - gone, 0.3 + 1e-9) << name;
  }
  for (const char* png : {"distance.png", "distance_seen.png", "repulsion.png", "arm_angle.png", "ee_error.png"}) {
    const std::string bytes = read_file(out + "/" + png);
    ASSERT_GT(bytes.size(), 1000u) << png;
  }
}

}  // namespace
