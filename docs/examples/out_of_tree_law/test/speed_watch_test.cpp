// speed_watch through the real plugin loader, driven in process with selfmotion::testing:
// samples pushed into its input, what it published read back, its fault and its summary.
#include <gtest/gtest.h>

#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"

namespace {

using namespace selfmotion;
using selfmotion::testing::TestContextOptions;
using selfmotion::testing::TestNode;

// A DDS domain of this test's own (tests running side by side must not share one).
constexpr std::uint32_t kDomain = 196;

std::shared_ptr<PluginLibrary> speed_watch() {
  static const PluginRegistry registry({PLUGIN_DIR});
  return registry.find("speed_watch", PluginKind::kComponent);
}

msg::JointState moving(std::uint64_t cycle, int joint, double speed) {
  msg::JointState s{};
  s.stamp.cycle = cycle;
  s.q_dot[joint] = speed;
  return s;
}

TEST(SpeedWatch, PublishesThePeakOfEveryJointAndReportsTheFastest) {
  TestNode node(speed_watch(), {}, selfmotion::testing::participant(kDomain));
  ASSERT_TRUE(node.start().ok());
  auto& ctx = node.context();
  ASSERT_TRUE(ctx.push("joint_state", moving(1, 2, 0.5)));
  ASSERT_TRUE(ctx.push("joint_state", moving(2, 2, -0.25)));
  ASSERT_TRUE(ctx.push("joint_state", moving(3, 6, -1.5)));
  ASSERT_TRUE(ctx.wait_for_input("joint_state", 3));
  node.step(0);
  EXPECT_EQ(ctx.received("joint_state"), 3u);
  EXPECT_EQ(ctx.sent("peak"), 3u);
  const auto peaks = ctx.published<msg::JointState>("peak");
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_EQ(peaks[1].stamp.cycle, 2u);
  EXPECT_EQ(peaks[1].q_dot[2], 0.5);  // the peak, not the last speed
  EXPECT_EQ(peaks[2].q_dot[6], 1.5);
  EXPECT_TRUE(ctx.faults().empty());
  node.stop();
  EXPECT_EQ(std::get<double>(ctx.reported().at("dut.peak_joint_speed_rad_s")), 1.5);
}

TEST(SpeedWatch, FaultsTheRunOnceBeyondTheLimit) {
  TestContextOptions o;
  o.node_name = "watch";
  TestNode node(speed_watch(), {{"limit_rad_s", 1.0}}, selfmotion::testing::participant(kDomain), o);
  ASSERT_TRUE(node.start().ok());
  auto& ctx = node.context();
  ASSERT_TRUE(ctx.push("joint_state", moving(1, 0, 0.9)));
  ASSERT_TRUE(ctx.wait_for_input("joint_state"));
  node.step(0);
  EXPECT_FALSE(ctx.stop_requested());
  ASSERT_TRUE(ctx.push("joint_state", moving(2, 3, 1.2)));
  ASSERT_TRUE(ctx.push("joint_state", moving(3, 3, 1.3)));
  ASSERT_TRUE(ctx.wait_for_input("joint_state", 2));
  node.step(1);
  ASSERT_EQ(ctx.faults().size(), 1u);
  EXPECT_EQ(ctx.faults()[0].rfind("joint 4 at 1.2", 0), 0u) << ctx.faults()[0];
  EXPECT_TRUE(ctx.stop_requested());  // a fault stops the graph
  node.stop();
  EXPECT_EQ(std::get<double>(ctx.reported().at("watch.peak_joint_speed_rad_s")), 1.3);
}

TEST(SpeedWatch, RefusesAnOutOfRangeLimitByName) {
  try {
    TestNode node(speed_watch(), {{"limit_rad_s", 1000.0}}, selfmotion::testing::participant(kDomain));
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("limit_rad_s"), std::string::npos) << e.what();
  }
}

}  // namespace
