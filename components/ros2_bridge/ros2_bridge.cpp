// ros2_bridge: puts a running graph's state on DDS the way a ROS 2 node with rmw_cyclonedds_cpp
// does, on the graph's own DDS domain, so that `ros2 topic echo /joint_states`, RViz or Foxglove
// on a ROS 2 machine see the arm without any bridge process of ROS's own.
//
//   rt/joint_states          sensor_msgs/JointState   the URDF's joint names, q, q_dot, measured
//                                                     torque; at rate_hz of the samples' time
//   rt/tf                    tf2_msgs/TFMessage       every URDF link frame in the base link's
//                                                     frame (forward kinematics), with each
//                                                     published joint state
//   rt/selfmotion/status     diagnostic_msgs/DiagnosticArray  the controller's status, at
//                                                     status_rate_hz
//   rt/clock                 rosgraph_msgs/Clock      the graph's time, with each published joint
//                                                     state (ROS nodes with use_sim_time)
//   rt/selfmotion/goal  (in) geometry_msgs/PoseStamped  a tool goal from ROS 2: given out on
//                                                     the `goal` port as a CartesianReference
//
// Wire format as ROS 2's (docs/components/ros2_bridge.md): topic names with the `rt/` prefix,
// type names package::msg::dds_::Name_ (idl/ros2_msgs.idl), plain CDR (XCDR1, set on every
// writer and reader), ROS 2's default QoS (reliable, keep last 10, volatile), no partitions.
//
// The ROS 2 endpoints are made on the runtime's own participant (the one its joint_state reader
// belongs to: dds_get_participant), so they use the graph's domain and the host's network
// configuration (loopback only by default).
//
// Ports (in)  joint_state  JointState          required; triggers the step (dispatch: thread)
//             status       ControllerStatus    optional; the diagnostics
//       (out) goal         CartesianReference  the last goal received from ROS 2 (phase done)
// Params      urdf, tip, rate_hz, status_rate_hz, publish_tf, publish_clock, namespace
// Summary     <node>.joint_states_published, .tf_published, .status_published, .write_failures,
//             .clock_published, .goals_received, .goals_rejected, and of the last goal: .goal_position_m,
//             .goal_orientation_wxyz, .goal_frame_id
// Off the control loop: its own thread; the samples are built in buffers allocated in
// configure (Cyclone's write still allocates the serialised sample).
#include <dds/dds.h>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "ros2_msgs.h"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/dds.hpp"

namespace selfmotion::components {

namespace {

using JointStateMsg = sensor_msgs_msg_dds__JointState_;
using TfMsg = tf2_msgs_msg_dds__TFMessage_;
using TransformStampedMsg = geometry_msgs_msg_dds__TransformStamped_;
using DiagnosticArrayMsg = diagnostic_msgs_msg_dds__DiagnosticArray_;
using DiagnosticStatusMsg = diagnostic_msgs_msg_dds__DiagnosticStatus_;
using KeyValueMsg = diagnostic_msgs_msg_dds__KeyValue_;
using PoseStampedMsg = geometry_msgs_msg_dds__PoseStamped_;

// ROS 2's default QoS profile (rmw_qos_profile_default): reliable, keep last 10, volatile; and
// the data representation rmw_cyclonedds_cpp uses: XCDR1 only for writers. Readers also take
// XCDR2, so that a writer of another DDS stack offering it still matches.
dds_qos_t* ros2_qos(bool writer) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  const dds_data_representation_id_t both[] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
  if (writer)
    dds_qset_data_representation(q, 1, xcdr1);
  else
    dds_qset_data_representation(q, 2, both);
  return q;
}

// builtin_interfaces/Time from a stamp in ns (CLOCK_MONOTONIC in real time, simulated time in
// lockstep).
builtin_interfaces_msg_dds__Time_ ros_time(std::int64_t ns) {
  builtin_interfaces_msg_dds__Time_ t;
  std::int64_t sec = ns / 1000000000;
  std::int64_t rem = ns % 1000000000;
  if (rem < 0) {
    rem += 1000000000;
    --sec;
  }
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(rem);
  return t;
}

char* c_str(const std::string& s) { return const_cast<char*>(s.c_str()); }

// A fixed text buffer set from at most `max` characters of `src` (truncated, terminated).
template <std::size_t N>
void set_text(std::array<char, N>& dst, const char* src, std::size_t max = N) {
  const std::size_t n = std::min(strnlen(src, max), N - 1);
  std::memcpy(dst.data(), src, n);
  dst[n] = '\0';
}

const char* mode_name(std::uint8_t mode) {
  switch (mode) {
    case selfmotion_msgs_kModeNormal: return "normal";
    case selfmotion_msgs_kModeAvoiding: return "avoiding";
    case selfmotion_msgs_kModeEmergency: return "emergency";
    case selfmotion_msgs_kModeDegenerate: return "degenerate";
    case selfmotion_msgs_kModeFallbackRequested: return "fallback_requested";
    case selfmotion_msgs_kModeSafeHold: return "safe_hold";
    default: return "unknown";
  }
}

// Samples are published when their stamp reaches the next due time: a rate of the samples' own
// time (simulated in lockstep), whatever the machine's speed.
struct Decimator {
  std::int64_t period_ns = 0;
  std::int64_t next_ns = 0;
  bool started = false;
  bool due(std::int64_t t) {
    if (!started || t < next_ns - period_ns) {  // first sample, or time went back (a new run)
      started = true;
      next_ns = t + period_ns;
      return true;
    }
    if (t < next_ns) return false;
    next_ns += period_ns;
    if (next_ns <= t) next_ns = t + period_ns;  // a gap: no burst to catch up
    return true;
  }
};

}  // namespace

class Ros2Bridge final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("ros2_bridge", PluginKind::kComponent,
                           "publishes the arm's joint states, link frames (tf) and the controller's status as ROS 2 "
                           "topics (rt/joint_states, rt/tf, rt/selfmotion/status, as rmw_cyclonedds_cpp does) and "
                           "takes a tool goal from rt/selfmotion/goal")
        .input<msg::JointState>("joint_state", "the measured joint state; triggers the step")
        .input<msg::ControllerStatus>("status", "the controller's status: rt/selfmotion/status", false)
        .output<msg::CartesianReference>("goal",
                                         "the last tool goal received on rt/selfmotion/goal (geometry_msgs/"
                                         "PoseStamped), in the base frame, phase done, no motion")
        .param_string("urdf", std::nullopt, {},
                      "robot description (relative to the graph file): the joint names and the link frames")
        .from_section("robot.urdf")
        .param_string("tip", std::string(), {}, "tool frame (empty: the end of the chain)")
        .from_section("robot.tip")
        .param_double("rate_hz", 100.0, 0.1, 1000.0, "Hz",
                      "rt/joint_states and rt/tf at most this often, of the samples' time (simulated in lockstep)")
        .param_double("status_rate_hz", 10.0, 0.1, 1000.0, "Hz", "rt/selfmotion/status at most this often")
        .param_bool("publish_tf", true, "publish rt/tf (the link frames from forward kinematics)")
        .param_bool("publish_clock", true,
                    "publish rt/clock (rosgraph_msgs/Clock, the graph's time) with each joint state, for ROS nodes "
                    "with use_sim_time; false when something else on the domain is ROS's clock")
        .param_string("namespace", std::string(), {},
                      "a ROS 2 namespace for the topics: arm gives rt/arm/joint_states (/arm/joint_states in ROS); "
                      "empty: none")
        .build();
  }

  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    log_ = ctx.logger();
    joint_state_in_ = ctx.input<msg::JointState>("joint_state");
    status_in_ = ctx.input<msg::ControllerStatus>("status");
    goal_out_ = ctx.output<msg::CartesianReference>("goal");
    const Parameters& p = ctx.params();
    js_rate_.period_ns = static_cast<std::int64_t>(std::llround(1e9 / p.get_double("rate_hz")));
    status_rate_.period_ns = static_cast<std::int64_t>(std::llround(1e9 / p.get_double("status_rate_hz")));
    publish_tf_ = p.get_bool("publish_tf");
    publish_clock_ = p.get_bool("publish_clock");
    std::string ns = p.get_string("namespace");
    while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
    while (!ns.empty() && ns.back() == '/') ns.pop_back();
    if (ns.find_first_of(" \t\"'<>") != std::string::npos)
      return Status::Invalid("parameter 'namespace' ('" + ns + "'): not a ROS 2 namespace");
    const std::string prefix = "rt/" + (ns.empty() ? std::string() : ns + "/");

    const std::string urdf = ctx.resolve_path(p.get_string("urdf"));
    try {
      arm::LoadOptions options;
      options.tip_frame = p.get_string("tip");
      model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(urdf, options));
      data_ = std::make_unique<arm::ArmData>(*model_);
    } catch (const std::exception& e) {
      return Status::Invalid("parameter 'urdf' (" + urdf + "): " + e.what());
    }
    if (model_->dof() != msg::kJoints)
      return Status::Invalid("parameter 'urdf' (" + urdf + "): expected 7 joints, got " +
                             std::to_string(model_->dof()));
    build_samples();

    // The runtime's participant: the one the joint_state reader was made in.
    if (!joint_state_in_->connected()) return Status::Invalid("input 'joint_state' is not connected");
    const dds_entity_t participant = dds_get_participant(joint_state_in_->reader());
    if (participant < 0) return Status::Error("no DDS participant: " + dds::error_text(participant));
    auto make_topic = [&](const dds_topic_descriptor_t* desc, const std::string& name, dds::Entity& out) {
      const dds_entity_t t = dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr);
      if (t < 0) throw std::runtime_error("topic " + name + ": " + dds::error_text(t));
      out = dds::Entity(t);
      topic_names_.push_back(name + " [" + desc->m_typename + "]");
    };
    try {
      make_topic(&sensor_msgs_msg_dds__JointState__desc, prefix + "joint_states", js_topic_);
      if (publish_tf_) make_topic(&tf2_msgs_msg_dds__TFMessage__desc, prefix + "tf", tf_topic_);
      // ROS 2 has one clock per domain, /clock, whatever the node's namespace.
      if (publish_clock_) make_topic(&rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", clock_topic_);
      make_topic(&diagnostic_msgs_msg_dds__DiagnosticArray__desc, prefix + "selfmotion/status", status_topic_);
      make_topic(&geometry_msgs_msg_dds__PoseStamped__desc, prefix + "selfmotion/goal", goal_topic_);
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    // A publisher and a subscriber of their own: no partitions (ROS 2 uses none).
    publisher_ = dds::Entity(dds_create_publisher(participant, nullptr, nullptr));
    subscriber_ = dds::Entity(dds_create_subscriber(participant, nullptr, nullptr));
    if (!publisher_ || !subscriber_) return Status::Error("cannot create the ROS 2 publisher and subscriber");
    dds_qos_t* wq = ros2_qos(true);
    dds_qos_t* rq = ros2_qos(false);
    auto writer = [&](const dds::Entity& topic, dds::Entity& out) {
      if (!topic) return;
      out = dds::Entity(dds_create_writer(publisher_.get(), topic.get(), wq, nullptr));
    };
    writer(js_topic_, js_writer_);
    writer(tf_topic_, tf_writer_);
    writer(clock_topic_, clock_writer_);
    writer(status_topic_, status_writer_);
    goal_reader_ = dds::Entity(dds_create_reader(subscriber_.get(), goal_topic_.get(), rq, nullptr));
    dds_delete_qos(wq);
    dds_delete_qos(rq);
    if (!js_writer_ || (publish_tf_ && !tf_writer_) || (publish_clock_ && !clock_writer_) || !status_writer_ || !goal_reader_)
      return Status::Error("cannot create the ROS 2 writers and reader");
    dds_domainid_t domain = 0;
    dds_get_domainid(participant, &domain);
    std::string list;
    for (const auto& t : topic_names_) list += (list.empty() ? "" : ", ") + t;
    log_->info("ROS 2 topics on DDS domain {} (ROS_DOMAIN_ID={}): {}", domain, domain, list);
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    msg::JointState js;
    joint_state_in_->take_each(js, [this](const msg::JointState& j) {
      last_stamp_ = j.stamp;
      have_stamp_ = true;
      if (js_rate_.due(j.stamp.time_ns)) publish_joint_state(j);
    });
    msg::ControllerStatus s;
    if (status_in_->connected() && status_in_->take(s) && status_rate_.due(s.stamp.time_ns)) publish_status(s);
    take_goals();
    return StepResult::kOk;
  }

  Status deactivate() override {
    const std::string n = ctx_->node_name() + ".";
    auto count = [](std::uint64_t v) { return static_cast<std::int64_t>(v); };
    ctx_->report(n + "joint_states_published", count(js_published_));
    ctx_->report(n + "tf_published", count(tf_published_));
    ctx_->report(n + "status_published", count(status_published_));
    ctx_->report(n + "clock_published", count(clock_published_));
    ctx_->report(n + "write_failures", count(write_failures_));
    ctx_->report(n + "goals_received", count(goals_received_));
    ctx_->report(n + "goals_rejected", count(goals_rejected_));
    if (goals_received_ > 0) {
      ctx_->report(n + "goal_position_m", std::vector<double>(last_goal_.p_B, last_goal_.p_B + 3));
      ctx_->report(n + "goal_orientation_wxyz", std::vector<double>(last_goal_.quat_B, last_goal_.quat_B + 4));
      ctx_->report(n + "goal_frame_id", last_goal_frame_);
    }
    log_->info("summary: {} joint states, {} tf, {} statuses published ({} failed writes); {} goals received, {} "
               "rejected",
               js_published_, tf_published_, status_published_, write_failures_, goals_received_, goals_rejected_);
    return Status::Ok();
  }

  Status cleanup() override {
    // Endpoints before their topics.
    goal_reader_.reset();
    js_writer_.reset();
    tf_writer_.reset();
    clock_writer_.reset();
    status_writer_.reset();
    publisher_.reset();
    subscriber_.reset();
    js_topic_.reset();
    tf_topic_.reset();
    clock_topic_.reset();
    status_topic_.reset();
    goal_topic_.reset();
    return Status::Ok();
  }

 private:
  // Every sample's strings and sequences point into buffers owned here, made once.
  void build_samples() {
    joint_names_.clear();
    for (const auto& j : model_->joints()) joint_names_.push_back(j.name);
    joint_name_ptrs_.clear();
    for (const auto& name : joint_names_) joint_name_ptrs_.push_back(c_str(name));
    empty_ = std::string();
    js_ = JointStateMsg{};
    js_.header.frame_id = c_str(empty_);
    auto seq = [](auto& s, auto* buffer, std::uint32_t n) {
      s._maximum = s._length = n;
      s._buffer = buffer;
      s._release = false;
    };
    seq(js_.name, joint_name_ptrs_.data(), msg::kJoints);
    seq(js_.position, position_.data(), msg::kJoints);
    seq(js_.velocity, velocity_.data(), msg::kJoints);
    seq(js_.effort, effort_.data(), msg::kJoints);

    // tf: each moving body's frame (the child link of its joint), then every other named frame
    // (links hung on fixed joints, the tool), all in the base link's frame.
    base_frame_ = model_->base().name;
    frames_.clear();
    for (int k = 1; k <= model_->dof(); ++k)
      frames_.push_back({model_->joints()[static_cast<std::size_t>(k - 1)].child_link, k, Eigen::Isometry3d::Identity()});
    for (std::size_t i = 1; i < model_->frames().size(); ++i) {
      const auto& f = model_->frames()[i];
      const bool known = std::any_of(frames_.begin(), frames_.end(), [&](const Frame& g) { return g.name == f.name; });
      if (!known && f.name != base_frame_) frames_.push_back({f.name, f.body, f.X_LF});
    }
    transforms_.assign(frames_.size(), TransformStampedMsg{});
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      transforms_[i].header.frame_id = c_str(base_frame_);
      transforms_[i].child_frame_id = c_str(frames_[i].name);
    }
    tf_ = TfMsg{};
    seq(tf_.transforms, transforms_.data(), static_cast<std::uint32_t>(transforms_.size()));

    // Diagnostics: one status, the fixed keys first, then the law's diagnostics under their own
    // names (SI units, as the law's manifest declares them); keys and values are fixed buffers.
    status_name_ = "selfmotion/" + ctx_->graph_name() + "/controller";
    hardware_id_ = model_->name();
    static constexpr std::array<const char*, kFixedStatusKeys> kKeys = {
        "mode", "law", "repulsion_N", "d_min_m", "ee_position_error_m", "ee_orientation_error_rad",
        "rejected_inputs", "cycle"};
    for (std::size_t i = 0; i < kStatusKeys; ++i) {
      key_names_[i].fill('\0');
      if (i < kFixedStatusKeys) set_text(key_names_[i], kKeys[i]);
      values_[i].fill('\0');
      key_values_[i].key = key_names_[i].data();
      key_values_[i].value = values_[i].data();
    }
    message_.fill('\0');
    diag_status_ = DiagnosticStatusMsg{};
    diag_status_.name = c_str(status_name_);
    diag_status_.message = message_.data();
    diag_status_.hardware_id = c_str(hardware_id_);
    seq(diag_status_.values, key_values_.data(), static_cast<std::uint32_t>(kStatusKeys));
    diag_ = DiagnosticArrayMsg{};
    diag_.header.frame_id = c_str(empty_);
    seq(diag_.status, &diag_status_, 1u);
  }

  void count_write(dds_return_t rc, std::uint64_t& published) {
    if (rc == DDS_RETCODE_OK)
      ++published;
    else if (write_failures_++ == 0)
      log_->warn("a ROS 2 write failed: {} (counted from now on)", dds::error_text(rc));
  }

  void publish_joint_state(const msg::JointState& j) {
    const auto stamp = ros_time(j.stamp.time_ns);
    js_.header.stamp = stamp;
    for (int i = 0; i < msg::kJoints; ++i) {
      position_[static_cast<std::size_t>(i)] = j.q[i];
      velocity_[static_cast<std::size_t>(i)] = j.q_dot[i];
      effort_[static_cast<std::size_t>(i)] = j.tau_measured[i];
    }
    count_write(dds_write(js_writer_.get(), &js_), js_published_);
    if (publish_clock_) {
      const rosgraph_msgs_msg_dds__Clock_ clock{stamp};
      count_write(dds_write(clock_writer_.get(), &clock), clock_published_);
    }
    if (!publish_tf_) return;
    arm::Vector7 q;
    for (int i = 0; i < msg::kJoints; ++i) q[i] = j.q[i];
    arm::forward_kinematics(*model_, *data_, q);
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const Eigen::Isometry3d X = data_->X_BL[static_cast<std::size_t>(frames_[i].body)] * frames_[i].X_LF;
      const Eigen::Quaterniond r(X.linear());
      auto& t = transforms_[i];
      t.header.stamp = stamp;
      t.transform.translation.x = X.translation().x();
      t.transform.translation.y = X.translation().y();
      t.transform.translation.z = X.translation().z();
      t.transform.rotation.x = r.x();
      t.transform.rotation.y = r.y();
      t.transform.rotation.z = r.z();
      t.transform.rotation.w = r.w();
    }
    count_write(dds_write(tf_writer_.get(), &tf_), tf_published_);
  }

  void publish_status(const msg::ControllerStatus& s) {
    diag_.header.stamp = ros_time(s.stamp.time_ns);
    std::uint8_t level = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_OK;
    switch (s.mode) {
      case selfmotion_msgs_kModeNormal:
      case selfmotion_msgs_kModeAvoiding: break;
      case selfmotion_msgs_kModeSafeHold: level = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_ERROR; break;
      default: level = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_WARN; break;
    }
    if (s.errors != 0 && level == diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_OK)
      level = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_WARN;
    diag_status_.level = level;
    std::snprintf(message_.data(), message_.size(), "%s, law %.31s%s", mode_name(s.mode), s.law,
                  s.errors != 0 ? ", inputs rejected" : "");
    auto put = [this](std::size_t i, const char* fmt, auto v) { std::snprintf(values_[i].data(), kValueSize, fmt, v); };
    put(0, "%s", mode_name(s.mode));
    std::snprintf(values_[1].data(), kValueSize, "%.31s", s.law);
    put(2, "%.6g", s.repulsion);
    put(3, "%.6g", s.d_min);
    put(4, "%.6g", s.ee_position_error);
    put(5, "%.6g", s.ee_orientation_error);
    put(6, "0x%" PRIx32, s.errors);
    put(7, "%" PRIu64, s.stamp.cycle);
    const std::size_t n = std::min<std::size_t>(s.diagnostic_count, kStatusKeys - kFixedStatusKeys);
    for (std::size_t k = 0; k < n; ++k) {
      set_text(key_names_[kFixedStatusKeys + k], s.diagnostics[k].name, sizeof(s.diagnostics[k].name));
      put(kFixedStatusKeys + k, "%.6g", s.diagnostics[k].value);  // nan: the active law does not compute it
    }
    diag_status_.values._length = static_cast<std::uint32_t>(kFixedStatusKeys + n);
    count_write(dds_write(status_writer_.get(), &diag_), status_published_);
  }

  // Goals from ROS 2 (rare: a loaned take, Cyclone's memory). Valid ones go out on `goal`.
  void take_goals() {
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    while (dds_take(goal_reader_.get(), samples, &info, 1, 1) > 0) {
      const auto* g = static_cast<const PoseStampedMsg*>(samples[0]);
      if (info.valid_data) absorb_goal(*g);
      dds_return_loan(goal_reader_.get(), samples, 1);
      samples[0] = nullptr;
    }
  }

  void absorb_goal(const PoseStampedMsg& g) {
    const auto& p = g.pose.position;
    const auto& o = g.pose.orientation;
    const std::string frame = g.header.frame_id ? g.header.frame_id : "";
    const double norm = std::sqrt(o.w * o.w + o.x * o.x + o.y * o.y + o.z * o.z);
    const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(norm);
    std::string why;
    if (!finite) why = "not finite";
    else if (norm < 1e-6) why = "orientation is not a rotation (zero quaternion)";
    else if (!frame.empty() && frame != base_frame_) why = "frame '" + frame + "' is not the base frame '" + base_frame_ + "'";
    if (!why.empty()) {
      ++goals_rejected_;
      log_->warn("goal on rt/selfmotion/goal rejected: {}", why);
      return;
    }
    msg::CartesianReference r{};
    r.stamp = have_stamp_ ? last_stamp_ : msg::Stamp{ctx_->now_ns(), 0};
    r.p_B[0] = p.x;
    r.p_B[1] = p.y;
    r.p_B[2] = p.z;
    r.quat_B[0] = o.w / norm;
    r.quat_B[1] = o.x / norm;
    r.quat_B[2] = o.y / norm;
    r.quat_B[3] = o.z / norm;
    r.progress = 1.0;
    r.phase = selfmotion_msgs_kPhaseDone;
    goal_out_->write(r);
    last_goal_ = r;
    last_goal_frame_ = frame;
    ++goals_received_;
    log_->info("goal from ROS 2: p = ({:.4f}, {:.4f}, {:.4f}) m, q_wxyz = ({:.4f}, {:.4f}, {:.4f}, {:.4f}), frame '{}'",
               r.p_B[0], r.p_B[1], r.p_B[2], r.quat_B[0], r.quat_B[1], r.quat_B[2], r.quat_B[3], frame);
  }

  struct Frame {
    std::string name;
    int body = 0;
    Eigen::Isometry3d X_LF = Eigen::Isometry3d::Identity();
  };
  static constexpr std::size_t kFixedStatusKeys = 8;
  static constexpr std::size_t kStatusKeys = kFixedStatusKeys + 8;  // and ControllerStatus's diagnostics
  static constexpr std::size_t kValueSize = 48;

  Context* ctx_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;
  InputPort<msg::JointState>* joint_state_in_ = nullptr;
  InputPort<msg::ControllerStatus>* status_in_ = nullptr;
  OutputPort<msg::CartesianReference>* goal_out_ = nullptr;
  std::unique_ptr<arm::ArmModel> model_;
  std::unique_ptr<arm::ArmData> data_;
  bool publish_tf_ = true;
  bool publish_clock_ = true;
  Decimator js_rate_, status_rate_;

  dds::Entity js_topic_, tf_topic_, clock_topic_, status_topic_, goal_topic_;
  dds::Entity publisher_, subscriber_;
  dds::Entity js_writer_, tf_writer_, clock_writer_, status_writer_, goal_reader_;
  std::vector<std::string> topic_names_;

  // sample buffers
  std::string empty_, base_frame_, status_name_, hardware_id_;
  std::vector<std::string> joint_names_;
  std::vector<char*> joint_name_ptrs_;
  std::array<double, msg::kJoints> position_{}, velocity_{}, effort_{};
  JointStateMsg js_{};
  std::vector<Frame> frames_;
  std::vector<TransformStampedMsg> transforms_;
  TfMsg tf_{};
  std::array<std::array<char, 32>, kStatusKeys> key_names_{};
  std::array<std::array<char, kValueSize>, kStatusKeys> values_{};
  std::array<KeyValueMsg, kStatusKeys> key_values_{};
  std::array<char, 96> message_{};
  DiagnosticStatusMsg diag_status_{};
  DiagnosticArrayMsg diag_{};

  msg::Stamp last_stamp_{};
  bool have_stamp_ = false;
  std::uint64_t js_published_ = 0, tf_published_ = 0, clock_published_ = 0, status_published_ = 0, write_failures_ = 0;
  std::uint64_t goals_received_ = 0, goals_rejected_ = 0;
  msg::CartesianReference last_goal_{};
  std::string last_goal_frame_;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::Ros2Bridge);
