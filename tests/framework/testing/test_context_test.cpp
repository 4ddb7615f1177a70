// selfmotion::testing::TestContext and TestNode on a component of this test (DDS domain 195):
// parameters from the manifest's defaults and checks, the rules checked before configure(),
// ports pushed into and read back with their counts, the clock, paths, hosted laws, reports,
// stop, fault and refusal, and the captured log.
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/testing/test_context.hpp"

namespace {

using namespace selfmotion;
using selfmotion::testing::participant;
using selfmotion::testing::TestContext;
using selfmotion::testing::TestContextOptions;
using selfmotion::testing::TestNode;

constexpr std::uint32_t kDomain = 195;

// Scales the joint angles of every state by `gain` and stamps them with the context's clock;
// asks for a stop at cycle `stop_at`, faults on a state with q[0] < 0, refuses one with q[0] > 100.
class Scaler final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("scaler", PluginKind::kComponent, "scales joint states")
        .input<msg::JointState>("in", "states to scale")
        .input<msg::JointState>("spare", "never connected", false)
        .output<msg::JointState>("out", "scaled states")
        .output<msg::JointState>("echo", "the states as they came")
        .param_double("gain", 1.0, 0.0, 10.0, "", "the factor")
        .param_double("lo", 0.0, -1.0, 1.0, "", "lower bound")
        .param_double("hi", 0.5, -1.0, 1.0, "", "upper bound")
        .param_string("file", std::string("data/x.txt"), {}, "a file")
        .param_int("stop_at", -1, -1, 1000, "cycle to ask for a stop at")
        .rule_less("lo", "hi")
        .build();
  }
  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    in_ = ctx.input<msg::JointState>("in");
    out_ = ctx.output<msg::JointState>("out");
    echo_ = ctx.output<msg::JointState>("echo");
    gain_ = ctx.params().get_double("gain");
    stop_at_ = ctx.params().get_int("stop_at");
    path_ = ctx.resolve_path(ctx.params().get_string("file"));
    laws_ = ctx.hosted_laws().size();
    ctx.logger()->info("configured with gain {} in {} mode", gain_, ctx.clock_mode() == ClockMode::kLockstep ? "lockstep" : "realtime");
    ctx.logger()->debug("debug line");
    return Status::Ok();
  }
  StepResult step(const StepInfo& info) override {
    msg::JointState s;
    in_->take_each(s, [&](const msg::JointState& sample) {
      if (sample.q[0] < 0) ctx_->fault("negative q0");
      if (sample.q[0] > 100) ctx_->refuse("q0 beyond 100");
      echo_->write(sample);
      msg::JointState o = sample;
      for (double& q : o.q) q *= gain_;
      o.stamp.time_ns = ctx_->now_ns();
      out_->write(o);
    });
    if (static_cast<std::int64_t>(info.cycle) == stop_at_) ctx_->request_stop();
    return StepResult::kOk;
  }
  Status deactivate() override {
    ctx_->report(ctx_->node_name() + ".path", path_);
    ctx_->report(ctx_->node_name() + ".laws", static_cast<std::int64_t>(laws_));
    ctx_->report("graph", ctx_->graph_name());
    return Status::Ok();
  }

 private:
  Context* ctx_ = nullptr;
  InputPort<msg::JointState>* in_ = nullptr;
  OutputPort<msg::JointState>* out_ = nullptr;
  OutputPort<msg::JointState>* echo_ = nullptr;
  double gain_ = 1.0;
  std::int64_t stop_at_ = -1;
  std::string path_;
  std::size_t laws_ = 0;
};

TestContextOptions connected_in(TestContextOptions o = {}) {
  o.connected = std::vector<std::string>{"in"};
  return o;
}

msg::JointState state(double q0) {
  msg::JointState s{};
  s.q[0] = q0;
  s.q[1] = 1.0;
  return s;
}

TEST(TestContext, ParametersAreTheDefaultsWithTheValuesSetCheckedByTheirSpecs) {
  TestContext ctx(Scaler::manifest(), {{"gain", 2.5}}, participant(kDomain));
  EXPECT_EQ(ctx.params().get_double("gain"), 2.5);
  EXPECT_EQ(ctx.params().get_double("hi"), 0.5);
  EXPECT_EQ(ctx.params().get_string("file"), "data/x.txt");
  try {
    TestContext bad(Scaler::manifest(), {{"gain", 11.0}}, participant(kDomain));
    ADD_FAILURE() << "out of range accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("parameter gain: "), std::string::npos) << e.what();
  }
  EXPECT_THROW(TestContext(Scaler::manifest(), {{"gian", 1.0}}, participant(kDomain)), std::invalid_argument);
  EXPECT_THROW(TestContext(Scaler::manifest(), {{"gain", std::string("x")}}, participant(kDomain)), std::invalid_argument);
  PluginManifest required = ManifestBuilder("r", PluginKind::kComponent, "")
                                .param_double("k", std::nullopt, 0, 1, "", "a required one")
                                .build();
  try {
    TestContext bad(required, {}, participant(kDomain));
    ADD_FAILURE() << "a missing required parameter accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("parameter k: required"), std::string::npos) << e.what();
  }
}

TEST(TestNode, ChecksTheRulesBeforeConfigureAsTheRuntimeDoes) {
  {
    TestNode node(std::make_unique<Scaler>(), Scaler::manifest(), {{"lo", 0.8}}, participant(kDomain));
    EXPECT_FALSE(node.context().rules().ok());
    const Status s = node.configure();
    EXPECT_TRUE(s.invalid());
    EXPECT_NE(s.reason().find("parameter 'lo'"), std::string::npos) << s.reason();
    EXPECT_FALSE(node.configured());
  }
  TestContextOptions o;
  o.check_rules = false;  // the component's own checks under test: straight to configure()
  TestNode node(std::make_unique<Scaler>(), Scaler::manifest(), {{"lo", 0.8}}, participant(kDomain), o);
  EXPECT_TRUE(node.configure().ok());
}

TEST(TestNode, PushedSamplesAreSteppedAndWhatTheOutputsPublishedIsReadWithCounts) {
  TestContextOptions o = connected_in();
  o.node_name = "scale";
  o.unwired = {"echo"};
  TestNode node(std::make_unique<Scaler>(), Scaler::manifest(), {{"gain", 2.0}}, participant(kDomain), o);
  TestContext& ctx = node.context();
  EXPECT_EQ(ctx.input_topic("in"), "sm/src/in");
  EXPECT_EQ(ctx.output_topic("out"), "sm/scale/out");
  EXPECT_FALSE(ctx.input_port("spare").connected());
  EXPECT_THROW(ctx.push("spare", state(1)), std::invalid_argument);
  EXPECT_THROW(ctx.push("in", msg::ControllerStatus{}), std::invalid_argument);  // another type
  ASSERT_TRUE(node.start().ok());
  ctx.set_now_ns(1000);
  ASSERT_TRUE(ctx.push("in", state(1.0)));
  ASSERT_TRUE(ctx.push("in", state(3.0)));
  ASSERT_TRUE(ctx.wait_for_input("in", 2));
  node.step(0);
  EXPECT_EQ(ctx.received("in"), 2u);
  EXPECT_EQ(ctx.sent("out"), 2u);
  EXPECT_EQ(ctx.failed("echo"), 2u);  // unwired: the writes fail and are counted
  const auto out = ctx.published<msg::JointState>("out");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].q[0], 2.0);
  EXPECT_EQ(out[1].q[0], 6.0);
  EXPECT_EQ(out[1].q[1], 2.0);
  EXPECT_EQ(out[0].stamp.time_ns, 1000);
  EXPECT_TRUE(ctx.published<msg::JointState>("out").empty());  // taken
  EXPECT_THROW(ctx.published<msg::JointState>("echo"), std::invalid_argument);
  ctx.advance_ns(500);
  ASSERT_TRUE(ctx.push("in", state(0.5)));
  ASSERT_TRUE(ctx.wait_for_input("in"));
  node.step(1);
  int n = 0;
  ctx.take_published<msg::JointState>("out", [&](const msg::JointState& s) {
    EXPECT_EQ(s.stamp.time_ns, 1500);
    ++n;
  });
  EXPECT_EQ(n, 1);
  EXPECT_FALSE(ctx.stop_requested());
}

TEST(TestNode, StopFaultRefusalAndReportsAreKept) {
  TestContextOptions o = connected_in();
  o.graph_name = "g";
  o.base_dir = "/data/root";
  o.clock = ClockMode::kLockstep;
  TestNode node(std::make_unique<Scaler>(), Scaler::manifest(), {{"stop_at", std::int64_t{2}}}, participant(kDomain), o);
  TestContext& ctx = node.context();
  EXPECT_EQ(ctx.resolve_path("/abs/p"), "/abs/p");
  EXPECT_EQ(ctx.resolve_path("rel/p"), "/data/root/rel/p");
  EXPECT_EQ(ctx.clock_mode(), ClockMode::kLockstep);
  ASSERT_TRUE(node.start().ok());
  node.step(0);
  node.step(1);
  EXPECT_FALSE(ctx.stop_requested());
  node.step(2);
  EXPECT_TRUE(ctx.stop_requested());
  EXPECT_FALSE(ctx.stopping());  // the test's to set
  ctx.set_stopping(true);
  EXPECT_TRUE(ctx.stopping());
  ASSERT_TRUE(ctx.push("in", state(-1.0)));
  ASSERT_TRUE(ctx.push("in", state(200.0)));
  ASSERT_TRUE(ctx.wait_for_input("in", 2));
  node.step(3);
  EXPECT_EQ(ctx.faults(), std::vector<std::string>{"negative q0"});
  EXPECT_EQ(ctx.refusals(), std::vector<std::string>{"q0 beyond 100"});
  node.stop();
  const auto r = ctx.reported();
  EXPECT_EQ(std::get<std::string>(r.at("dut.path")), "/data/root/data/x.txt");
  EXPECT_EQ(std::get<std::int64_t>(r.at("dut.laws")), 0);
  EXPECT_EQ(std::get<std::string>(r.at("graph")), "g");
}

TEST(TestContext, CapturesTheLogAtItsLevel) {
  TestContextOptions o;
  o.log_to = selfmotion::testing::LogTo::kCapture;
  TestNode node(std::make_unique<Scaler>(), Scaler::manifest(), {}, participant(kDomain), o);
  ASSERT_TRUE(node.configure().ok());
  EXPECT_NE(node.context().log().find("configured with gain 1 in realtime mode"), std::string::npos);
  EXPECT_EQ(node.context().log().find("debug line"), std::string::npos);
  o.log_level = spdlog::level::debug;
  TestNode verbose(std::make_unique<Scaler>(), Scaler::manifest(), {}, participant(kDomain), o);
  ASSERT_TRUE(verbose.configure().ok());
  EXPECT_NE(verbose.context().log().find("debug line"), std::string::npos);
}

TEST(TestContext, HostsLawsWithTheirParametersChecked) {
  const PluginRegistry registry({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  auto law = registry.find("inverse_dynamics", PluginKind::kControlLaw);
  TestNode node(std::make_unique<Scaler>(), Scaler::manifest(), {}, participant(kDomain));
  const ParamSpec& first = law->manifest().params.front();
  EXPECT_THROW(node.context().host_law(law, {{"no_such_parameter", 1.0}}), std::invalid_argument);
  node.context().host_law(law);
  const auto hosted = node.context().hosted_laws();
  ASSERT_EQ(hosted.size(), 1u);
  EXPECT_EQ(hosted[0].name, "inverse_dynamics");
  ASSERT_NE(hosted[0].params, nullptr);
  EXPECT_TRUE(hosted[0].params->has(first.name));
  ASSERT_TRUE(node.start().ok());
  node.stop();
  EXPECT_EQ(std::get<std::int64_t>(node.context().reported().at("dut.laws")), 1);
}

}  // namespace
