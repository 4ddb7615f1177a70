// Acceptance of issue 18: a goal published from "ROS 2" takes the tool there.
//
// configs/solar_panel_ros2.yaml (the paper's experiment in lockstep: simulator, driver,
// controller, cameras and map, trajectory, task monitor, ros2_bridge) run by the CLI on DDS domain
// 194 with bus ports 47887-47888; on the other side a plain Cyclone DDS participant of the test's
// own with the bridge's ROS 2 types (idl/ros2_msgs.idl), as rmw_cyclonedds_cpp would be. Once the
// graph's clock (rt/clock: simulated time) is 3 s into the task's motion, the test publishes two
// geometry_msgs/PoseStamped on rt/selfmotion/goal: one out of the arm's reach (refused, the task
// goes on), then one a few cm from the task's end. The tool (rt/tf, frame tool0) must end within
// 1 mm of that goal, and the run's summary must say done, with the trajectory's goal counts.
// Every wait is on a DDS event or on the run's simulated time; wall-clock limits are only failure
// bounds.
#include <gtest/gtest.h>

#include <dds/dds.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ros2_msgs.h"
#include "selfmotion/runtime/dds.hpp"
#include "ros2_side.hpp"
#include "support/process.hpp"

namespace {

using ros2_test::Ros2Side;
using selfmotion::testing::kTestTimeScale;
using selfmotion::testing::read_file;
using selfmotion::testing::spawn_process;
using selfmotion::testing::stop_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kSource = SELFMOTION_SOURCE_DIR;
constexpr int kDomain = 194;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::int64_t ns(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000 + t.nanosec;
}

TEST(Ros2GoalFollow, ThePublishedGoalIsWhereTheToolEnds) {
  Ros2Side ros(kDomain);
  ASSERT_GT(ros.participant, 0) << dds_strretcode(ros.participant);
  const dds_entity_t goal_writer =
      ros.endpoint(&geometry_msgs_msg_dds__PoseStamped__desc, "rt/selfmotion/goal", 10, true);
  dds_set_status_mask(goal_writer, DDS_PUBLICATION_MATCHED_STATUS);
  const dds_entity_t clock_reader = ros.endpoint(&rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", 100, false);
  const dds_entity_t tf_reader = ros.endpoint(&tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", 100, false);
  const dds_entity_t clock_data = dds_create_readcondition(clock_reader, DDS_ANY_STATE);
  const dds_entity_t tf_data = dds_create_readcondition(tf_reader, DDS_ANY_STATE);

  const std::string dir = std::string(SELFMOTION_BINARY_DIR) + "/test_out/ros2_goal_follow";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string summary = dir + "/summary.json";
  auto run = spawn_process("SELFMOTION_DOMAIN=" + std::to_string(kDomain) + " " + kCli + " run " + kSource +
                           "/configs/solar_panel_ros2.yaml --summary " + summary +
                           " --set recorder.output_dir=" + dir + "/recording" +
                           " --set sim.local_port=47888 --set sim.peer_port=47887" +
                           " --set driver.local_port=47887 --set driver.peer_port=47888" +
                           " --log-level warn --log-level trajectory=info --log-level task=info");
  const double bound_s = 600 * kTestTimeScale;  // failure bounds, not windows
  const auto t0 = std::chrono::steady_clock::now();
  selfmotion::testing::ProcessResult result;
  bool ended = false;

  // The bridge's goal reader matched.
  dds_publication_matched_status_t pm{};
  while (pm.current_count == 0 && !ended && seconds_since(t0) < bound_s) {
    ros.wait({goal_writer}, 1.0);
    dds_get_publication_matched_status(goal_writer, &pm);
    ended = selfmotion::testing::process_ended(run, result);
  }
  ASSERT_GT(pm.current_count, 0u) << (ended ? result.out : stop_process(run).out);

  // Simulated time: the task holds 2 s, then moves for 6 s; the goals go out 3 s into the motion.
  std::int64_t first_ns = -1, clock_ns = -1;
  while (!ended && seconds_since(t0) < bound_s && (first_ns < 0 || clock_ns - first_ns < 5000000000)) {
    if (ros.wait({clock_data}, 1.0)) {
      void* samples[100] = {nullptr};
      dds_sample_info_t infos[100];
      const dds_return_t n = dds_take(clock_reader, samples, infos, 100, 100);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const std::int64_t t = ns(static_cast<const rosgraph_msgs_msg_dds__Clock_*>(samples[i])->clock);
        if (first_ns < 0) first_ns = t;
        clock_ns = std::max(clock_ns, t);
      }
      if (n > 0) dds_return_loan(clock_reader, samples, n);
    }
    ended = selfmotion::testing::process_ended(run, result);
  }
  ASSERT_FALSE(ended) << "the run ended before the goal was sent:\n" << result.out;
  ASSERT_GE(clock_ns - first_ns, 5000000000) << stop_process(run).out;
  std::printf("goals sent at simulated t = %.3f s (%.1f s wall into the run)\n", 1e-9 * (clock_ns - first_ns),
              seconds_since(t0));

  // The task's end is (0, 0, -0.5) m, tool down (w x y z = 0 1 0 0); the goal 4.5 cm from it,
  // lower and away from the panel (which stands on the +y side, by the elbow): a goal that folds
  // the arm (up, toward the panel) leaves the elbow at d_safe, where its self-motion never rests.
  const double goal[3] = {0.0, -0.04, -0.52};
  char base[] = "base";
  geometry_msgs_msg_dds__PoseStamped_ pose{};
  pose.header.frame_id = base;
  pose.pose.orientation = {1.0, 0.0, 0.0, 0.0};  // x y z w
  pose.pose.position = {2.0, 0.0, -0.5};          // out of reach: refused
  ASSERT_EQ(dds_write(goal_writer, &pose), DDS_RETCODE_OK);
  pose.pose.position = {goal[0], goal[1], goal[2]};
  ASSERT_EQ(dds_write(goal_writer, &pose), DDS_RETCODE_OK);

  // The tool frame as ROS 2 sees it, until the run ends (the task monitor stops it once done).
  double tool[3] = {0, 0, 0};
  std::int64_t tool_ns = -1;
  int tf_messages = 0;
  while (!ended && seconds_since(t0) < bound_s) {
    if (ros.wait({tf_data}, 1.0)) {
      void* samples[100] = {nullptr};
      dds_sample_info_t infos[100];
      const dds_return_t n = dds_take(tf_reader, samples, infos, 100, 100);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* tf = static_cast<const tf2_msgs_msg_dds__TFMessage_*>(samples[i]);
        ++tf_messages;
        for (std::uint32_t k = 0; k < tf->transforms._length; ++k) {
          const auto& t = tf->transforms._buffer[k];
          if (std::string(t.child_frame_id) != "tool0" || ns(t.header.stamp) < tool_ns) continue;
          tool_ns = ns(t.header.stamp);
          tool[0] = t.transform.translation.x;
          tool[1] = t.transform.translation.y;
          tool[2] = t.transform.translation.z;
        }
      }
      if (n > 0) dds_return_loan(tf_reader, samples, n);
    }
    ended = selfmotion::testing::process_ended(run, result);
  }
  if (!ended) result = stop_process(run, SIGINT, 60);
  ASSERT_TRUE(ended) << "the run did not end within " << bound_s << " s:\n" << result.out;
  EXPECT_EQ(result.exit_code, 0) << result.out;
  ASSERT_GE(tool_ns, 0) << "no tool0 frame on rt/tf";
  const double error = std::sqrt((tool[0] - goal[0]) * (tool[0] - goal[0]) + (tool[1] - goal[1]) * (tool[1] - goal[1]) +
                                 (tool[2] - goal[2]) * (tool[2] - goal[2]));
  std::printf("last tool0 on rt/tf at simulated t = %.3f s: (%.5f, %.5f, %.5f) m, %.4f mm from the goal; %d tf "
              "messages after the goal\n",
              1e-9 * (tool_ns - first_ns), tool[0], tool[1], tool[2], error * 1e3, tf_messages);
  EXPECT_LT(error, 1e-3) << result.out;

  const auto s = nlohmann::json::parse(read_file(summary));
  EXPECT_EQ(s["outcome"], "done") << result.out;
  EXPECT_EQ(s["task_done"], true);
  EXPECT_LT(s["final_ee_error_m"].get<double>(), 1e-3);
  EXPECT_EQ(s["collided"], false);
  EXPECT_EQ(s["bridge.goals_received"].get<int>(), 2);
  EXPECT_EQ(s["trajectory.goals_received"].get<int>(), 2);
  EXPECT_EQ(s["trajectory.goals_refused"].get<int>(), 1);
  EXPECT_EQ(s["trajectory.goals_accepted"].get<int>(), 1);
  EXPECT_EQ(s["trajectory.goal_position_m"], nlohmann::json({goal[0], goal[1], goal[2]}));
  std::printf("summary: outcome %s, final_ee_error_m %.3g, min_distance_m %.4f, goal segment %.3f s (shortest "
              "feasible %.3f s), simulated_time_s %.2f\n",
              s["outcome"].get<std::string>().c_str(), s["final_ee_error_m"].get<double>(),
              s.value("min_distance_m", -1.0), s.value("trajectory.goal_duration_s", -1.0),
              s.value("trajectory.goal_shortest_duration_s", -1.0), s.value("simulated_time_s", -1.0));
  EXPECT_NE(result.out.find("m refused at t = "), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("is out of reach"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("(0.0000, -0.0400, -0.5200) m accepted at t = "), std::string::npos) << result.out;
}

}  // namespace
