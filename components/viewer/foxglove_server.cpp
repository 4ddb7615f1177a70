#include "foxglove_server.hpp"

#include <civetweb.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>

#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/recording/cdr.hpp"
#include "selfmotion/recording/ros2_tf.hpp"
#include "web_server.hpp"

namespace selfmotion::viewer {

using nlohmann::json;

namespace {

constexpr const char* kJointStateSchema = "sensor_msgs/msg/JointState";
constexpr const char* kTfSchema = "tf2_msgs/msg/TFMessage";
constexpr const char* kPoseStampedSchema = "geometry_msgs/msg/PoseStamped";
constexpr std::uint8_t kMessageDataOpcode = 0x01;        // server -> client
constexpr std::uint8_t kClientMessageDataOpcode = 0x01;  // client -> server
constexpr std::size_t kMessageDataHeader = 1 + 4 + 8;    // opcode, subscription id, timestamp

// Client text may hold any bytes: never let a dump throw on invalid UTF-8.
std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

// An id field of a request: an integer in [0, 2^32).
std::optional<std::uint32_t> id_field(const json& object, const char* key) {
  if (!object.is_object() || !object.contains(key)) return std::nullopt;
  const json& v = object[key];
  if (!v.is_number_integer() && !v.is_number_unsigned()) return std::nullopt;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > 0xffffffffu) return std::nullopt;
    return static_cast<std::uint32_t>(u);
  }
  const auto i = v.get<std::int64_t>();
  if (i < 0 || i > 0xffffffffLL) return std::nullopt;
  return static_cast<std::uint32_t>(i);
}

std::string string_field(const json& object, const char* key) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_string()) return {};
  return object[key].get<std::string>();
}

template <class T>
void put_le(std::uint8_t* at, T v) {
  std::memcpy(at, &v, sizeof(T));  // the host is little endian (x86-64, aarch64), as the protocol
}

}  // namespace

FoxgloveServer::FoxgloveServer(const Options& options, std::shared_ptr<const arm::ArmModel> model,
                               std::shared_ptr<spdlog::logger> log)
    : options_(options), model_(std::move(model)), log_(std::move(log)) {
  if (!model_) throw std::runtime_error("the Foxglove endpoint needs the robot model");
  for (const arm::JointInfo& j : model_->joints()) joint_names_.push_back(j.name);
  data_ = std::make_unique<arm::ArmData>(*model_);
  session_id_ = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  frame_.reserve(4096);

  const std::string listen = options.address + ":" + std::to_string(options.port);
  // A write to a client that stopped reading gives up after request_timeout_ms, so that a stuck
  // client holds the sender thread (and the viewer's shutdown) for seconds at most.
  const char* config[] = {"listening_ports", listen.c_str(), "num_threads", "8", "websocket_timeout_ms", "3600000",
                          "request_timeout_ms", "5000", nullptr};
  ctx_ = start_civetweb(listen, config, this);
  // civetweb answers the handshake with this subprotocol when the client offers it.
  static const char* protocols[] = {kSubprotocol};
  static mg_websocket_subprotocols subprotocols{1, protocols};
  mg_set_websocket_handler_with_subprotocols(ctx_, "/", &subprotocols, &FoxgloveServer::on_connect,
                                             &FoxgloveServer::on_ready, &FoxgloveServer::on_data,
                                             &FoxgloveServer::on_close, this);
  sender_ = std::thread([this] { run_sender(); });
}

FoxgloveServer::~FoxgloveServer() {
  {
    std::lock_guard<std::mutex> lock(sample_mutex_);
    stop_ = true;
  }
  sample_ready_.notify_all();
  if (sender_.joinable()) sender_.join();
  mg_stop(ctx_);
  mg_exit_library();
}

// --- the step's side ------------------------------------------------------------------------

void FoxgloveServer::publish(const msg::JointState& state) {
  {
    std::lock_guard<std::mutex> lock(sample_mutex_);
    pending_ = state;
    fresh_ = true;
  }
  sample_ready_.notify_one();
}

bool FoxgloveServer::take_goal(msg::CartesianReference& goal) {
  std::lock_guard<std::mutex> lock(goal_mutex_);
  if (!have_goal_) return false;
  goal = goal_;
  have_goal_ = false;
  return true;
}

FoxgloveServer::Counters FoxgloveServer::counters() const {
  return {clients_seen_.load(), messages_sent_.load(), goals_received_.load(), goals_rejected_.load(),
          bad_requests_.load()};
}

int FoxgloveServer::client_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(clients_.size());
}

// --- connections (civetweb threads) ---------------------------------------------------------

int FoxgloveServer::on_connect(const mg_connection* conn, void*) {
  // A client that does not speak the protocol is refused at the handshake (non-zero: reject).
  const mg_request_info* info = mg_get_request_info(conn);
  const bool speaks = info && info->acceptedWebSocketSubprotocol &&
                      std::strcmp(info->acceptedWebSocketSubprotocol, kSubprotocol) == 0;
  return speaks ? 0 : 1;
}

void FoxgloveServer::on_ready(mg_connection* conn, void* self) {
  auto* s = static_cast<FoxgloveServer*>(self);
  std::lock_guard<std::mutex> lock(s->mutex_);
  auto client = std::make_unique<Client>();
  client->conn = conn;
  s->clients_.push_back(std::move(client));
  s->clients_seen_.fetch_add(1);
  s->send_text(conn, s->server_info());
  s->send_text(conn, s->advertisement());
}

int FoxgloveServer::on_data(mg_connection* conn, int bits, char* data, std::size_t len, void* self) {
  auto* s = static_cast<FoxgloveServer*>(self);
  const int opcode = bits & 0x0f;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  if (opcode == MG_WEBSOCKET_OPCODE_PING || opcode == MG_WEBSOCKET_OPCODE_PONG) return 1;
  std::lock_guard<std::mutex> lock(s->mutex_);
  Client* client = s->find(conn);
  if (!client) return 1;
  if (opcode == MG_WEBSOCKET_OPCODE_TEXT) s->handle_text(*client, std::string(data, len));
  else if (opcode == MG_WEBSOCKET_OPCODE_BINARY) s->handle_binary(*client, reinterpret_cast<const std::uint8_t*>(data), len);
  else s->reject(*client, "fragmented WebSocket messages are not supported; send each message in one frame");
  return 1;
}

void FoxgloveServer::on_close(const mg_connection* conn, void* self) {
  auto* s = static_cast<FoxgloveServer*>(self);
  std::lock_guard<std::mutex> lock(s->mutex_);
  std::erase_if(s->clients_, [conn](const std::unique_ptr<Client>& c) { return c->conn == conn; });
}

FoxgloveServer::Client* FoxgloveServer::find(const mg_connection* conn) {
  for (auto& c : clients_) {
    if (c->conn == conn) return c.get();
  }
  return nullptr;
}

bool FoxgloveServer::send_text(mg_connection* conn, const std::string& text) {
  return mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size()) > 0;
}

void FoxgloveServer::send_status(Client& client, int level, const std::string& message) {
  if (level >= 2) bad_requests_.fetch_add(1);
  send_text(client.conn, dump({{"op", "status"}, {"level", level}, {"message", message}}));
}

void FoxgloveServer::warn_throttled(const std::string& message) {
  std::lock_guard<std::mutex> lock(warn_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_warn_ < std::chrono::seconds(1)) {
    ++warnings_suppressed_;
    return;
  }
  last_warn_ = now;
  if (warnings_suppressed_ > 0) log_->warn("foxglove: {} ({} similar warnings suppressed)", message, warnings_suppressed_);
  else log_->warn("foxglove: {}", message);
  warnings_suppressed_ = 0;
}

std::string FoxgloveServer::server_info() const {
  return dump({{"op", "serverInfo"},
               {"name", options_.name},
               {"capabilities", json::array({"clientPublish"})},
               {"supportedEncodings", json::array({"cdr"})},
               {"metadata", {{"graph", options_.graph}, {"base_frame", model_->base().name}}},
               {"sessionId", session_id_}});
}

std::string FoxgloveServer::advertisement() const {
  auto channel = [](std::uint32_t id, const char* topic, const char* schema_name, const char* schema) {
    return json{{"id", id},         {"topic", topic},   {"encoding", "cdr"},
                {"schemaName", schema_name}, {"schema", schema}, {"schemaEncoding", "ros2msg"}};
  };
  return dump({{"op", "advertise"},
               {"channels", json::array({channel(kJointStatesChannel, "/joint_states", kJointStateSchema,
                                                 recording::kRosJointStateDefinition),
                                         channel(kTfChannel, "/tf", kTfSchema, recording::kRosTfMessageDefinition)})}});
}

// --- requests (civetweb threads, mutex_ held) -----------------------------------------------

void FoxgloveServer::handle_text(Client& client, const std::string& text) {
  const json request = json::parse(text, nullptr, false);
  if (request.is_discarded()) return reject(client, "the message is not valid JSON");
  const std::string op = string_field(request, "op");
  if (op.empty()) return reject(client, "expected a JSON object with a string field 'op'");
  if (op == "subscribe") handle_subscribe(client, request);
  else if (op == "unsubscribe") handle_unsubscribe(client, request);
  else if (op == "advertise") handle_client_advertise(client, request);
  else if (op == "unadvertise") handle_client_unadvertise(client, request);
  else reject(client, "op '" + op + "' is not supported (this server's capabilities: clientPublish)");
}

void FoxgloveServer::handle_subscribe(Client& client, const json& request) {
  if (!request.contains("subscriptions") || !request["subscriptions"].is_array()) {
    return reject(client, "subscribe: expected an array 'subscriptions'");
  }
  for (const json& s : request["subscriptions"]) {
    const auto id = id_field(s, "id");
    const auto channel = id_field(s, "channelId");
    if (!id || !channel) {
      reject(client, "subscribe: expected {\"id\": uint32, \"channelId\": uint32}, got " + dump(s));
      continue;
    }
    if (*channel != kJointStatesChannel && *channel != kTfChannel) {
      reject(client, "subscribe: unknown channel id " + std::to_string(*channel) + " (advertised: 1 /joint_states, 2 /tf)");
      continue;
    }
    const auto& subs = client.subscriptions;
    if (std::any_of(subs.begin(), subs.end(), [&](const Subscription& x) { return x.id == *id; })) {
      reject(client, "subscribe: subscription id " + std::to_string(*id) + " is in use");
      continue;
    }
    if (std::any_of(subs.begin(), subs.end(), [&](const Subscription& x) { return x.channel == *channel; })) {
      reject(client, "subscribe: already subscribed to channel " + std::to_string(*channel));
      continue;
    }
    client.subscriptions.push_back({*id, *channel});
  }
}

void FoxgloveServer::handle_unsubscribe(Client& client, const json& request) {
  if (!request.contains("subscriptionIds") || !request["subscriptionIds"].is_array()) {
    return reject(client, "unsubscribe: expected an array 'subscriptionIds'");
  }
  for (const json& v : request["subscriptionIds"]) {
    const auto id = id_field(json{{"id", v}}, "id");
    const auto gone = id ? std::erase_if(client.subscriptions, [&](const Subscription& s) { return s.id == *id; }) : 0;
    if (gone == 0) reject(client, "unsubscribe: no subscription " + dump(v));
  }
}

void FoxgloveServer::handle_client_advertise(Client& client, const json& request) {
  if (!request.contains("channels") || !request["channels"].is_array()) {
    return reject(client, "advertise: expected an array 'channels'");
  }
  for (const json& c : request["channels"]) {
    const auto id = id_field(c, "id");
    const std::string topic = string_field(c, "topic");
    const std::string encoding = string_field(c, "encoding");
    const std::string schema = string_field(c, "schemaName");
    std::string why;
    if (!id) why = "expected an uint32 'id'";
    else if (topic != kGoalTopic) why = "topic '" + topic + "': clients may publish on " + kGoalTopic + " only";
    else if (encoding != "cdr") why = "encoding '" + encoding + "': expected cdr";
    else if (schema != kPoseStampedSchema) why = "schemaName '" + schema + "': expected " + kPoseStampedSchema;
    else if (std::find(client.goal_channels.begin(), client.goal_channels.end(), *id) != client.goal_channels.end())
      why = "channel id " + std::to_string(*id) + " is advertised already";
    if (!why.empty()) {
      reject(client, "advertise: " + why);
      continue;
    }
    client.goal_channels.push_back(*id);
  }
}

void FoxgloveServer::handle_client_unadvertise(Client& client, const json& request) {
  if (!request.contains("channelIds") || !request["channelIds"].is_array()) {
    return reject(client, "unadvertise: expected an array 'channelIds'");
  }
  for (const json& v : request["channelIds"]) {
    const auto id = id_field(json{{"id", v}}, "id");
    const auto gone = id ? std::erase(client.goal_channels, *id) : 0;
    if (gone == 0) reject(client, "unadvertise: no client channel " + dump(v));
  }
}

void FoxgloveServer::handle_binary(Client& client, const std::uint8_t* data, std::size_t len) {
  if (len == 0) return reject(client, "empty binary message");
  if (data[0] != kClientMessageDataOpcode) {
    return reject(client, "binary opcode " + std::to_string(data[0]) + " is not supported (client message data is 1)");
  }
  if (len < 5) return reject(client, "client message data of " + std::to_string(len) + " bytes: expected at least 5");
  std::uint32_t channel = 0;
  std::memcpy(&channel, data + 1, 4);
  const auto& ours = client.goal_channels;
  if (std::find(ours.begin(), ours.end(), channel) == ours.end()) {
    return reject(client, "client message data on unknown channel id " + std::to_string(channel) + ": advertise it first");
  }
  handle_goal(client, data + 5, len - 5);
}

void FoxgloveServer::handle_goal(Client& client, const std::uint8_t* payload, std::size_t len) {
  recording::RosPoseStamped g;
  std::string why = recording::decode_ros_pose_stamped(payload, len, g);
  const double* p = g.position;
  const double* o = g.orientation_xyzw;
  const double norm = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3]);
  const std::string& base = model_->base().name;
  if (!why.empty()) why = "not a CDR geometry_msgs/msg/PoseStamped: " + why;
  else if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || !std::isfinite(norm)) why = "not finite";
  else if (norm < 1e-6) why = "orientation is not a rotation (zero quaternion)";
  else if (!g.frame_id.empty() && g.frame_id != base) why = "frame '" + g.frame_id + "' is not the base frame '" + base + "'";
  if (!why.empty()) {
    goals_rejected_.fetch_add(1);
    warn_throttled("rejected a goal on " + std::string(kGoalTopic) + ": " + why);
    return reject(client, std::string(kGoalTopic) + ": goal rejected: " + why);
  }
  msg::CartesianReference r{};
  for (int i = 0; i < 3; ++i) r.p_B[i] = p[i];
  r.quat_B[0] = o[3] / norm;  // ours is w x y z
  r.quat_B[1] = o[0] / norm;
  r.quat_B[2] = o[1] / norm;
  r.quat_B[3] = o[2] / norm;
  r.progress = 1.0;
  r.phase = selfmotion_msgs_kPhaseDone;
  {
    std::lock_guard<std::mutex> lock(goal_mutex_);
    goal_ = r;
    have_goal_ = true;
  }
  const auto n = goals_received_.fetch_add(1) + 1;
  char text[160];
  std::snprintf(text, sizeof(text), "goal %llu received: p = (%.4f, %.4f, %.4f) m in %s",
                static_cast<unsigned long long>(n), p[0], p[1], p[2], base.c_str());
  log_->info("foxglove: {}", text);
  send_status(client, 0, text);
}

// --- the sender thread ----------------------------------------------------------------------

void FoxgloveServer::run_sender() {
  msg::JointState state{};
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(sample_mutex_);
      sample_ready_.wait(lock, [this] { return stop_ || fresh_; });
      if (stop_) return;
      state = pending_;
      fresh_ = false;
    }
    send_sample(state);
  }
}

void FoxgloveServer::send_sample(const msg::JointState& state) {
  bool want_joint_states = false, want_tf = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& c : clients_) {
      for (const Subscription& s : c->subscriptions) {
        want_joint_states = want_joint_states || s.channel == kJointStatesChannel;
        want_tf = want_tf || s.channel == kTfChannel;
      }
    }
  }
  const auto t_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, state.stamp.time_ns));
  if (want_joint_states) {
    recording::encode_ros_joint_state(joint_state_cdr_, state, joint_names_);
    send_channel(kJointStatesChannel, t_ns, joint_state_cdr_);
  }
  bool finite = true;
  for (double q : state.q) finite = finite && std::isfinite(q);
  if (want_tf && finite) {
    encode_tf(state);
    send_channel(kTfChannel, t_ns, tf_cdr_);
  }
}

// TFMessage: every frame of the URDF after the base, in the base frame, as the recorder writes it.
void FoxgloveServer::encode_tf(const msg::JointState& state) {
  arm::Vector7 q;
  for (int i = 0; i < arm::kDof; ++i) q[i] = state.q[i];
  arm::forward_kinematics(*model_, *data_, q);
  recording::CdrWriter w(tf_cdr_);
  recording::put_arm_tf_message(w, *model_, *data_, state.stamp.time_ns);
}

void FoxgloveServer::send_channel(std::uint32_t channel, std::uint64_t t_ns, const std::vector<std::uint8_t>& payload) {
  frame_.resize(kMessageDataHeader + payload.size());
  frame_[0] = kMessageDataOpcode;
  put_le(frame_.data() + 5, t_ns);
  std::memcpy(frame_.data() + kMessageDataHeader, payload.data(), payload.size());
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& c : clients_) {
    for (const Subscription& s : c->subscriptions) {
      if (s.channel != channel) continue;
      put_le(frame_.data() + 1, s.id);
      const auto* bytes = reinterpret_cast<const char*>(frame_.data());
      if (mg_websocket_write(c->conn, MG_WEBSOCKET_OPCODE_BINARY, bytes, frame_.size()) > 0) messages_sent_.fetch_add(1);
    }
  }
}

}  // namespace selfmotion::viewer
