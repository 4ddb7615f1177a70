// The ros2_bridge as ROS 2 sees it: graphs run by the CLI, and a plain Cyclone DDS participant of
// the test's own (the loopback configuration, the generated ROS 2 types, ROS 2's topic and type
// names and default QoS) on the other side, as rmw_cyclonedds_cpp would be.
//
//   JointStatesOnTheWire  configs/solar_panel_ros2.yaml (lockstep, domain 186, bus ports
//                         47861-47862): >= 1000 sensor_msgs/JointState samples decoded from
//                         rt/joint_states (the URDF's names, finite positions within the joint
//                         limits, starting at the graph's q0, stamps of simulated time 1/rate_hz
//                         apart), plain CDR (XCDR1) on the wire, rt/tf with every link frame,
//                         rt/clock, rt/selfmotion/status from the controller.
//   GoalFromRos2          tests/components/ros2_bridge/ping_bridge.yaml (domain 187): a
//                         geometry_msgs/PoseStamped written on rt/selfmotion/goal comes out on
//                         the bridge's goal port (sm/bridge/goal) and in its summary; one in a
//                         foreign frame is rejected.
// Every wait is on a DDS event (data, a match) or on the run's simulated time; the wall-clock
// limits are only failure bounds.
#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "ros2_msgs.h"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "ros2_side.hpp"
#include "support/process.hpp"

namespace {

using ros2_test::ros2_qos;
using ros2_test::Ros2Side;
using selfmotion::testing::kTestTimeScale;
using selfmotion::testing::read_file;
using selfmotion::testing::spawn_process;
using selfmotion::testing::stop_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kSource = SELFMOTION_SOURCE_DIR;

std::vector<std::string> urdf_joint_names() {
  const auto model = selfmotion::arm::ArmModel::from_urdf_file(kSource + "/configs/robots/hit_arm.urdf");
  std::vector<std::string> names;
  for (const auto& j : model.joints()) names.push_back(j.name);
  return names;
}

TEST(Ros2Bridge, JointStatesOnTheWire) {
  constexpr int kWanted = 1000;
  Ros2Side tp(186);
  ASSERT_GT(tp.participant, 0) << dds_strretcode(tp.participant);
  const dds_entity_t js_reader =
      tp.endpoint(&sensor_msgs_msg_dds__JointState__desc, "rt/joint_states", 2000, false);
  // The same topic once more, taken as serialised data: the encapsulation header on the wire.
  const dds_entity_t js_topic = dds_get_topic(js_reader);
  ASSERT_GT(js_topic, 0);
  dds_qos_t* q = ros2_qos(10);
  const dds_entity_t cdr_reader = dds_create_reader(tp.participant, js_topic, q, nullptr);
  dds_delete_qos(q);
  const dds_entity_t tf_reader = tp.endpoint(&tf2_msgs_msg_dds__TFMessage__desc, "rt/tf", 100, false);
  const dds_entity_t status_reader =
      tp.endpoint(&diagnostic_msgs_msg_dds__DiagnosticArray__desc, "rt/selfmotion/status", 100, false);
  const dds_entity_t clock_reader = tp.endpoint(&rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", 10, false);
  const dds_entity_t js_cond = dds_create_readcondition(js_reader, DDS_ANY_STATE);

  const std::string dir = std::string(SELFMOTION_BINARY_DIR) + "/test_out/ros2_bridge_joint_states";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string summary = dir + "/summary.json";
  // 500 Hz: the samples come from the run's first seconds (the start hold and the task's start).
  auto run = spawn_process("SELFMOTION_DOMAIN=186 " + kCli + " run " + kSource + "/configs/solar_panel_ros2.yaml" +
                           " --summary " + summary + " --set recorder.output_dir=" + dir + "/recording" +
                           " --set sim.local_port=47862 --set sim.peer_port=47861" +
                           " --set driver.local_port=47861 --set driver.peer_port=47862" +
                           " --set bridge.rate_hz=500 --log-level warn");

  const std::vector<std::string> names = urdf_joint_names();
  ASSERT_EQ(names.size(), 7u);
  const double q0_deg[7] = {100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3};
  const auto model = selfmotion::arm::ArmModel::from_urdf_file(kSource + "/configs/robots/hit_arm.urdf");

  std::vector<std::int64_t> stamps;
  std::vector<std::array<double, 7>> positions;
  int bad_names = 0, bad_sizes = 0, not_finite = 0, outside_limits = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const double bound_s = 300 * kTestTimeScale;  // a failure bound, not a window
  selfmotion::testing::ProcessResult early;
  bool ended = false;
  while (static_cast<int>(stamps.size()) < kWanted) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > bound_s) break;
    if (selfmotion::testing::process_ended(run, early)) {
      ended = true;
      break;
    }
    if (!tp.wait({js_cond}, 1.0)) continue;
    void* samples[64] = {nullptr};
    dds_sample_info_t infos[64];
    const dds_return_t n = dds_take(js_reader, samples, infos, 64, 64);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* js = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
      if (js->name._length != 7 || js->position._length != 7 || js->velocity._length != 7 ||
          js->effort._length != 7) {
        ++bad_sizes;
        continue;
      }
      std::array<double, 7> p{};
      for (std::size_t k = 0; k < 7; ++k) {
        if (names[k] != js->name._buffer[k]) ++bad_names;
        p[k] = js->position._buffer[k];
        if (!std::isfinite(p[k]) || !std::isfinite(js->velocity._buffer[k]) || !std::isfinite(js->effort._buffer[k]))
          ++not_finite;
        const auto& j = model.joints()[k];
        if (p[k] < j.lower - 1e-3 || p[k] > j.upper + 1e-3) ++outside_limits;
      }
      EXPECT_STREQ(js->header.frame_id, "");
      stamps.push_back(static_cast<std::int64_t>(js->header.stamp.sec) * 1000000000 + js->header.stamp.nanosec);
      positions.push_back(p);
    }
    if (n > 0) dds_return_loan(js_reader, samples, n);
  }
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The wire format: one serialised sample's encapsulation header, CDR little endian (XCDR1:
  // 0x00 0x01; XCDR2 would be 0x00 0x07 or 0x00 0x09).
  struct ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  unsigned char header[4] = {0xff, 0xff, 0xff, 0xff};
  dds_return_t got_cdr = 0;
  for (int attempt = 0; attempt < 2 && got_cdr <= 0; ++attempt) {
    got_cdr = dds_takecdr(cdr_reader, &sd, 1, &info, DDS_ANY_STATE);
    if (got_cdr <= 0 && !ended) tp.wait({dds_create_readcondition(cdr_reader, DDS_ANY_STATE)}, 10);
  }
  if (got_cdr > 0) {
    ddsi_serdata_to_ser(sd, 0, 4, header);
    ddsi_serdata_unref(sd);
  }

  // tf and the status: what has come in meanwhile (both flow while joint states do).
  std::set<std::string> tf_children;
  std::set<std::string> tf_parents;
  std::uint32_t tf_size = 0;
  int tf_messages = 0;
  double tool_distance = -1;
  {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(tf_reader, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* tf = static_cast<const tf2_msgs_msg_dds__TFMessage_*>(samples[i]);
      ++tf_messages;
      tf_size = tf->transforms._length;
      for (std::uint32_t k = 0; k < tf->transforms._length; ++k) {
        const auto& t = tf->transforms._buffer[k];
        tf_children.insert(t.child_frame_id);
        tf_parents.insert(t.header.frame_id);
        const auto& r = t.transform.rotation;
        EXPECT_NEAR(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w, 1.0, 1e-9);
        if (std::string(t.child_frame_id) == "tool0") {
          const auto& v = t.transform.translation;
          tool_distance = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
        }
      }
    }
    if (n > 0) dds_return_loan(tf_reader, samples, n);
  }
  std::map<std::string, std::string> status_values;
  int status_messages = 0;
  std::uint8_t status_level = 255;
  {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(status_reader, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* d = static_cast<const diagnostic_msgs_msg_dds__DiagnosticArray_*>(samples[i]);
      ++status_messages;
      if (d->status._length != 1) continue;
      status_level = d->status._buffer[0].level;
      for (std::uint32_t k = 0; k < d->status._buffer[0].values._length; ++k)
        status_values[d->status._buffer[0].values._buffer[k].key] = d->status._buffer[0].values._buffer[k].value;
    }
    if (n > 0) dds_return_loan(status_reader, samples, n);
  }

  // The clock: the graph's (simulated) time, as the joint states' stamps. The bridge writes a
  // step's clock after its joint state, on another topic, so the clock of the last joint state
  // taken may still be on its way: wait for it (an event; the bound only fails the test).
  std::int64_t clock_ns = -1;
  const dds_entity_t clock_cond = dds_create_readcondition(clock_reader, DDS_ANY_STATE);
  for (int round = 0; round < 30 && (stamps.empty() || clock_ns < stamps.back()); ++round) {
    void* samples[10] = {nullptr};
    dds_sample_info_t infos[10];
    const dds_return_t n = dds_take(clock_reader, samples, infos, 10, 10);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* c = static_cast<const rosgraph_msgs_msg_dds__Clock_*>(samples[i]);
      clock_ns = std::max(clock_ns, static_cast<std::int64_t>(c->clock.sec) * 1000000000 + c->clock.nanosec);
    }
    if (n > 0) dds_return_loan(clock_reader, samples, n);
    if (n <= 0 && !stamps.empty() && clock_ns < stamps.back()) tp.wait({clock_cond}, 1.0);
  }

  selfmotion::testing::ProcessResult r = ended ? early : stop_process(run, SIGINT, 60);
  ASSERT_GE(static_cast<int>(stamps.size()), kWanted)
      << "after " << waited_s << " s; run ended early: " << ended << "\n" << r.out;
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::printf("decoded %zu JointState samples in %.1f s; %d tf messages of %u frames; %d statuses\n", stamps.size(),
              waited_s, tf_messages, tf_size, status_messages);

  EXPECT_EQ(bad_sizes, 0);
  EXPECT_EQ(bad_names, 0) << "names are the URDF's joints";
  EXPECT_EQ(not_finite, 0);
  EXPECT_EQ(outside_limits, 0);
  // The first sample is the start pose of the graph (robot.q0_deg), held for 2 s.
  for (std::size_t k = 0; k < 7; ++k) EXPECT_NEAR(positions.front()[k], q0_deg[k] * M_PI / 180.0, 0.01) << k;
  // Stamps: simulated time, one every 2 ms (rate_hz 500), none twice and none out of order.
  int steps_of_2ms = 0;
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    ASSERT_GT(stamps[i], stamps[i - 1]) << i;
    if (stamps[i] - stamps[i - 1] == 2000000) ++steps_of_2ms;
  }
  EXPECT_GE(steps_of_2ms, static_cast<int>(stamps.size()) * 9 / 10) << "stamps 2 ms apart";
  std::printf("stamps %.3f .. %.3f s; %d of %zu steps exactly 2 ms\n", stamps.front() * 1e-9, stamps.back() * 1e-9,
              steps_of_2ms, stamps.size() - 1);

  ASSERT_GT(got_cdr, 0) << "no serialised sample to look at";
  EXPECT_EQ(header[0], 0x00);
  EXPECT_EQ(header[1], 0x01) << "CDR_LE (XCDR1) expected, got 0x" << std::hex << int(header[1]);

  EXPECT_GE(clock_ns, stamps.back()) << "rt/clock runs with the joint states";
  EXPECT_EQ((clock_ns - stamps.front()) % 2000000, 0) << "a published joint state's stamp";

  EXPECT_GT(tf_messages, 0);
  EXPECT_EQ(tf_size, 8u);
  const std::set<std::string> frames = {"link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "link_7", "tool0"};
  EXPECT_EQ(tf_children, frames);
  EXPECT_EQ(tf_parents, std::set<std::string>{"base"});
  EXPECT_GT(tool_distance, 0.2);
  EXPECT_LT(tool_distance, 1.5);

  EXPECT_GT(status_messages, 0);
  EXPECT_EQ(status_values["law"], "nullspace_avoidance");
  EXPECT_TRUE(status_values.count("d_min_m"));
  // The law's diagnostics under their own names, the arm angle in rad (a real number).
  for (const char* name : {"psi", "x_N", "f_N", "Q"}) EXPECT_TRUE(status_values.count(name)) << name;
  if (status_values.count("psi")) {
    EXPECT_LT(std::abs(std::stod(status_values["psi"])), M_PI);
  }
  EXPECT_LE(status_level, 2);

  const auto s = nlohmann::json::parse(read_file(summary));
  EXPECT_GE(s["bridge.joint_states_published"].get<std::int64_t>(), static_cast<std::int64_t>(stamps.size()));
  EXPECT_EQ(s["bridge.write_failures"].get<std::int64_t>(), 0);
}

TEST(Ros2Bridge, GoalFromRos2) {
  Ros2Side tp(187);
  ASSERT_GT(tp.participant, 0) << dds_strretcode(tp.participant);
  // The ROS 2 side: a writer of geometry_msgs/PoseStamped on rt/selfmotion/goal.
  const dds_entity_t writer = tp.endpoint(&geometry_msgs_msg_dds__PoseStamped__desc, "rt/selfmotion/goal", 10, true);
  ASSERT_GT(writer, 0);
  dds_set_status_mask(writer, DDS_PUBLICATION_MATCHED_STATUS);
  // The graph side: the bridge's goal port, as the trajectory would read it.
  const dds_entity_t out_topic = dds_create_topic(tp.participant, &selfmotion_msgs_CartesianReference_desc,
                                                  "sm/bridge/goal", nullptr, nullptr);
  ASSERT_GT(out_topic, 0);
  selfmotion::dds::Qos out_qos;
  out_qos.depth = 10;
  dds_qos_t* rq = selfmotion::dds::make_qos(out_qos);
  const dds_entity_t out_reader = dds_create_reader(tp.participant, out_topic, rq, nullptr);
  dds_delete_qos(rq);
  ASSERT_GT(out_reader, 0);
  dds_set_status_mask(out_reader, DDS_SUBSCRIPTION_MATCHED_STATUS);

  const std::string summary = std::string(SELFMOTION_BINARY_DIR) + "/test_out/ros2_bridge_goal_summary.json";
  std::filesystem::create_directories(std::filesystem::path(summary).parent_path());
  std::filesystem::remove(summary);
  auto run = spawn_process("SELFMOTION_DOMAIN=187 " + kCli + " run " + kSource +
                           "/tests/components/ros2_bridge/ping_bridge.yaml --summary " + summary);

  // Both ends matched: the bridge's goal reader, and its goal port's writer.
  const double bound_s = 60 * kTestTimeScale;
  dds_publication_matched_status_t pm{};
  dds_subscription_matched_status_t sm{};
  const auto t0 = std::chrono::steady_clock::now();
  while (pm.current_count == 0 || sm.current_count == 0) {
    ASSERT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), bound_s)
        << "no match: " << stop_process(run).out;
    tp.wait({writer, out_reader}, 1.0);
    dds_get_publication_matched_status(writer, &pm);
    dds_get_subscription_matched_status(out_reader, &sm);
  }

  geometry_msgs_msg_dds__PoseStamped_ goal{};
  char world[] = "world", base[] = "base";
  // A goal in a frame the bridge does not know: rejected. Then one in the base frame.
  goal.header.frame_id = world;
  goal.pose.orientation.w = 1.0;
  ASSERT_EQ(dds_write(writer, &goal), DDS_RETCODE_OK);
  goal.header.frame_id = base;
  goal.header.stamp.sec = 12;
  goal.pose.position.x = 0.1;
  goal.pose.position.y = -0.05;
  goal.pose.position.z = -0.45;
  goal.pose.orientation = {0.0, 2.0, 0.0, 0.0};  // x y z w, not normalised: the bridge normalises
  ASSERT_EQ(dds_write(writer, &goal), DDS_RETCODE_OK);

  const dds_entity_t cond = dds_create_readcondition(out_reader, DDS_ANY_STATE);
  selfmotion_msgs_CartesianReference ref{};
  bool received = false;
  const auto t1 = std::chrono::steady_clock::now();
  while (!received && std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count() < bound_s) {
    if (!tp.wait({cond}, 1.0)) continue;
    void* ptr = &ref;
    dds_sample_info_t info;
    while (dds_take(out_reader, &ptr, &info, 1, 1) > 0) received = received || info.valid_data;
  }
  const auto r = stop_process(run, SIGINT, 60);
  ASSERT_TRUE(received) << r.out;
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_DOUBLE_EQ(ref.p_B[0], 0.1);
  EXPECT_DOUBLE_EQ(ref.p_B[1], -0.05);
  EXPECT_DOUBLE_EQ(ref.p_B[2], -0.45);
  EXPECT_DOUBLE_EQ(ref.quat_B[0], 0.0);  // w x y z
  EXPECT_DOUBLE_EQ(ref.quat_B[1], 0.0);
  EXPECT_DOUBLE_EQ(ref.quat_B[2], 1.0);
  EXPECT_DOUBLE_EQ(ref.quat_B[3], 0.0);
  EXPECT_EQ(ref.phase, selfmotion_msgs_kPhaseDone);
  EXPECT_GT(ref.stamp.time_ns, 0) << "stamped with the graph's time";

  const auto s = nlohmann::json::parse(read_file(summary));
  EXPECT_EQ(s["bridge.goals_received"].get<int>(), 1);
  EXPECT_EQ(s["bridge.goals_rejected"].get<int>(), 1);
  EXPECT_EQ(s["bridge.goal_frame_id"].get<std::string>(), "base");
  EXPECT_EQ(s["bridge.goal_position_m"], nlohmann::json({0.1, -0.05, -0.45}));
  EXPECT_NE(r.out.find("goal on rt/selfmotion/goal rejected: frame 'world' is not the base frame 'base'"),
            std::string::npos)
      << r.out;
}

}  // namespace
