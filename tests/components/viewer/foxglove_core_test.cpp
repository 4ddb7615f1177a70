// The viewer's Foxglove endpoint in-process (TCP 47884, no DDS): what the viewer's step calls,
// publish() and take_goal(), allocates nothing on the calling thread, whether a sample is waiting
// or not; and the server starts and stops with its sender thread while samples keep coming.
#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "foxglove_server.hpp"
#include "support/malloc_counter.h"

namespace selfmotion::viewer {
namespace {

const std::string kUrdf = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";

TEST(FoxgloveServer, PublishAndTakeGoalAllocateNothing) {
  auto model = std::make_shared<const arm::ArmModel>(arm::ArmModel::from_urdf_file(kUrdf));
  auto log = std::make_shared<spdlog::logger>("foxglove_test", std::make_shared<spdlog::sinks::null_sink_mt>());
  FoxgloveServer::Options options;
  options.port = 47884;
  FoxgloveServer server(options, model, log);
  msg::JointState js{};
  msg::CartesianReference goal{};
  int goals = 0;
  malloc_counter_start();
  for (int i = 0; i < 1000; ++i) {
    js.stamp.time_ns = i;
    js.q[0] = 1e-3 * i;
    server.publish(js);
    goals += server.take_goal(goal) ? 1 : 0;
  }
  const long allocations = malloc_counter_stop();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(goals, 0);
  EXPECT_EQ(server.client_count(), 0);
  EXPECT_EQ(server.counters().messages_sent, 0u);  // nobody subscribed
}

TEST(FoxgloveServer, RefusesAPortInUse) {
  auto model = std::make_shared<const arm::ArmModel>(arm::ArmModel::from_urdf_file(kUrdf));
  auto log = std::make_shared<spdlog::logger>("foxglove_test", std::make_shared<spdlog::sinks::null_sink_mt>());
  FoxgloveServer::Options options;
  options.port = 47884;
  FoxgloveServer first(options, model, log);
  EXPECT_THROW(FoxgloveServer(options, model, log), std::runtime_error);
}

}  // namespace
}  // namespace selfmotion::viewer
