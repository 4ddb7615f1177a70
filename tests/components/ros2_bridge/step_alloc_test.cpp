// The ros2_bridge plugin through the real loader, configured and stepped in-process with its
// ports on DDS (domain 188): a step that publishes a joint state, its tf, the clock and a status
// allocates no more than Cyclone's four dds_write calls of the same ROS 2 samples do on their own (the
// samples are built in buffers made in configure).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "ros2_msgs.h"
#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"
#include "support/malloc_counter.h"

namespace {

using namespace selfmotion;
using selfmotion::testing::Endpoint;
using selfmotion::testing::TestContext;
using selfmotion::testing::TestContextOptions;

const std::string kPluginDir = std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins";
const std::string kUrdf = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";

dds::Participant& participant() {
  static dds::Participant p(188, dds::loopback_config_xml());
  return p;
}

// A reader of a ROS 2 topic in the test's participant, to get a sample the bridge wrote.
dds_entity_t ros_reader(const dds_topic_descriptor_t* desc, const char* name) {
  const dds_entity_t topic = dds_create_topic(participant().get(), desc, name, nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  const dds_entity_t r = dds_create_reader(participant().get(), topic, q, nullptr);
  dds_delete_qos(q);
  return r;
}

// What 1000 dds_write of `sample` cost on a writer of its own (topic "baseline/<name>").
long write_cost(const dds_topic_descriptor_t* desc, const std::string& name, const void* sample) {
  const dds_entity_t topic = dds_create_topic(participant().get(), desc, ("baseline/" + name).c_str(), nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  const dds_entity_t w = dds_create_writer(participant().get(), topic, q, nullptr);
  dds_delete_qos(q);
  for (int k = 0; k < 100; ++k) dds_write(w, sample);
  malloc_counter_start();
  for (int k = 0; k < 1000; ++k) dds_write(w, sample);
  const long n = malloc_counter_stop();
  dds_delete(w);
  return n;
}

TEST(Ros2BridgePlugin, StepAllocatesNothingBeyondCycloneWrites) {
  PluginRegistry registry({kPluginDir});
  auto library = registry.find("ros2_bridge", PluginKind::kComponent);
  PluginInstance<Component> instance(library, static_cast<Component*>(library->create()));
  TestContextOptions options;
  options.clock = ClockMode::kLockstep;
  options.connected = std::vector<std::string>{"joint_state", "status"};
  options.observe_outputs = false;  // the test reads the ROS 2 topics with readers of its own
  TestContext ctx(library->manifest(), {{"urdf", kUrdf}, {"rate_hz", 1000.0}, {"status_rate_hz", 1000.0}},
                  participant(), options);
  Endpoint<msg::JointState> joint_state(participant(), "sm/src/joint_state", true);
  Endpoint<msg::ControllerStatus> status(participant(), "sm/src/status", true);
  ASSERT_TRUE(instance->configure(ctx).ok());
  ASSERT_TRUE(instance->activate().ok());
  const dds_entity_t js_reader = ros_reader(&sensor_msgs_msg_dds__JointState__desc, "rt/joint_states");
  const dds_entity_t tf_reader = ros_reader(&tf2_msgs_msg_dds__TFMessage__desc, "rt/tf");
  const dds_entity_t diag_reader = ros_reader(&diagnostic_msgs_msg_dds__DiagnosticArray__desc, "rt/selfmotion/status");

  // One step per millisecond of the samples' time: every step publishes all three.
  auto feed = [&](std::uint64_t k) {
    msg::JointState js{};
    js.stamp = {static_cast<std::int64_t>(k) * 1000000, k};
    for (int i = 0; i < 7; ++i) js.q[i] = 0.3 * std::sin(0.001 * static_cast<double>(k) + i);
    ASSERT_TRUE(joint_state.write(js));
    msg::ControllerStatus s{};
    s.stamp = js.stamp;
    std::snprintf(s.law, sizeof s.law, "nullspace_avoidance");
    s.d_min = 0.1;
    s.diagnostic_count = 4;  // nullspace_avoidance's: 8 fixed keys and 4 named values
    for (std::uint32_t d = 0; d < 4; ++d) {
      copy_bounded(s.diagnostics[d].name, std::array{"psi", "x_N", "f_N", "Q"}[d]);
      s.diagnostics[d].value = 0.1 * d;
    }
    ASSERT_TRUE(status.write(s));
  };
  for (std::uint64_t k = 0; k < 100; ++k) {
    feed(k);
    instance->step(StepInfo{0, k, 0, false});
  }
  long steps = 0;
  for (std::uint64_t k = 100; k < 1100; ++k) {
    feed(k);
    malloc_counter_start();
    instance->step(StepInfo{0, k, 0, false});
    steps += malloc_counter_stop();
  }

  // The same samples written by writers of the test's own: the cost of Cyclone's writes.
  void* js_sample[1] = {nullptr};
  void* tf_sample[1] = {nullptr};
  void* diag_sample[1] = {nullptr};
  dds_sample_info_t info;
  ASSERT_EQ(dds_read(js_reader, js_sample, &info, 1, 1), 1);
  ASSERT_EQ(dds_read(tf_reader, tf_sample, &info, 1, 1), 1);
  ASSERT_EQ(dds_read(diag_reader, diag_sample, &info, 1, 1), 1);
  const auto* js = static_cast<const sensor_msgs_msg_dds__JointState_*>(js_sample[0]);
  const auto* tf = static_cast<const tf2_msgs_msg_dds__TFMessage_*>(tf_sample[0]);
  const auto* diag = static_cast<const diagnostic_msgs_msg_dds__DiagnosticArray_*>(diag_sample[0]);
  EXPECT_EQ(js->header.stamp.sec, 1);
  EXPECT_EQ(js->header.stamp.nanosec, 99000000u);  // the last sample, 1099 ms
  EXPECT_EQ(tf->transforms._length, 8u);
  ASSERT_EQ(diag->status._length, 1u);
  ASSERT_EQ(diag->status._buffer[0].values._length, 12u);
  EXPECT_STREQ(diag->status._buffer[0].values._buffer[8].key, "psi");
  EXPECT_STREQ(diag->status._buffer[0].values._buffer[11].key, "Q");
  EXPECT_STREQ(diag->status._buffer[0].values._buffer[9].value, "0.1");
  const rosgraph_msgs_msg_dds__Clock_ clock{js->header.stamp};
  const long writes = write_cost(&sensor_msgs_msg_dds__JointState__desc, "js", js) +
                      write_cost(&rosgraph_msgs_msg_dds__Clock__desc, "clock", &clock) +
                      write_cost(&tf2_msgs_msg_dds__TFMessage__desc, "tf", tf) +
                      write_cost(&diagnostic_msgs_msg_dds__DiagnosticArray__desc, "diag", diag);
  dds_return_loan(js_reader, js_sample, 1);
  dds_return_loan(tf_reader, tf_sample, 1);
  dds_return_loan(diag_reader, diag_sample, 1);
  std::printf("1000 steps (joint state, tf, clock, status each): %ld allocations; 4 x 1000 dds_write of the same samples: "
              "%ld\n",
              steps, writes);
  EXPECT_LE(steps, writes);

  ASSERT_TRUE(instance->deactivate().ok());
  EXPECT_EQ(std::get<std::int64_t>(ctx.reported().at("dut.joint_states_published")), 1100);
  EXPECT_EQ(std::get<std::int64_t>(ctx.reported().at("dut.status_published")), 1100);
  ASSERT_TRUE(instance->cleanup().ok());
}

}  // namespace
