// FoxgloveServer: the viewer's Foxglove WebSocket endpoint (subprotocol foxglove.websocket.v1),
// so that Foxglove Studio ("Open connection", Foxglove WebSocket) shows a running graph live.
// Its own civetweb listener on its own port, apart from the page's WebServer.
//
// Channels (server advertised, encoding cdr, schema encoding ros2msg; the same as the
// recorder's MCAP file, from selfmotion/recording/cdr.hpp):
//   1  /joint_states  sensor_msgs/msg/JointState  the URDF's joint names, q, q_dot, measured torque
//   2  /tf            tf2_msgs/msg/TFMessage      every URDF frame in the base frame (forward kinematics)
// Client publish (capability clientPublish, encoding cdr):
//   /selfmotion/goal  geometry_msgs/msg/PoseStamped  a tool goal in the base frame; valid ones are
//                     kept for take_goal(), bad ones counted, logged (throttled) and answered
//                     with an error status
// Everything else a client sends that the protocol does not allow (malformed JSON, unknown ops,
// bad binary frames, unknown channel or subscription ids) is answered with a status message of
// level error and changes nothing.
//
// Threading: civetweb's threads read the sockets (one per connection) and answer requests; one
// sender thread of this class encodes and sends the samples. publish() and take_goal() are for
// the viewer's step: they copy a fixed-size sample under a short mutex, allocate nothing and
// never touch a socket. The client list is guarded by a mutex that the close callback also
// takes, so a connection is never freed while a send is on it. A slow client blocks only the
// sender thread and its own civetweb thread.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/runtime/messages.hpp"

struct mg_context;
struct mg_connection;

namespace spdlog {
class logger;
}

namespace selfmotion::viewer {

class FoxgloveServer {
 public:
  struct Options {
    std::string address = "127.0.0.1";  // the viewer always keeps it on loopback (goals come in here)
    int port = 0;
    std::string name = "selfmotion viewer";  // serverInfo's name
    std::string graph;                        // in serverInfo's metadata
  };
  // Counts since the start, for the node's summary.
  struct Counters {
    std::uint64_t clients = 0;          // connections accepted
    std::uint64_t messages_sent = 0;    // message data frames sent (all clients, all channels)
    std::uint64_t goals_received = 0;   // valid /selfmotion/goal messages
    std::uint64_t goals_rejected = 0;   // /selfmotion/goal messages that did not decode or validate
    std::uint64_t bad_requests = 0;     // anything else answered with an error status
  };
  static constexpr std::uint32_t kJointStatesChannel = 1;
  static constexpr std::uint32_t kTfChannel = 2;
  static constexpr const char* kSubprotocol = "foxglove.websocket.v1";
  static constexpr const char* kGoalTopic = "/selfmotion/goal";

  // The model gives the joint names, the frames of /tf and the base frame goals must be in.
  // Starts listening and the sender thread; throws std::runtime_error ("cannot listen on A:P: ...").
  FoxgloveServer(const Options& options, std::shared_ptr<const arm::ArmModel> model,
                 std::shared_ptr<spdlog::logger> log);
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  // The newest joint state, for the sender thread (an unsent older one is replaced).
  // From the viewer's step: no allocation, no socket.
  void publish(const msg::JointState& state);
  // The newest valid goal since the last call, as a reference in the base frame (phase done,
  // stamp unset: the caller stamps it); false if none. From the viewer's step: no allocation.
  bool take_goal(msg::CartesianReference& goal);

  Counters counters() const;
  int client_count() const;

 private:
  struct Subscription {
    std::uint32_t id = 0;
    std::uint32_t channel = 0;
  };
  struct Client {
    mg_connection* conn = nullptr;
    std::vector<Subscription> subscriptions;
    std::vector<std::uint32_t> goal_channels;  // the client's advertised /selfmotion/goal channel ids
  };

  static int on_connect(const mg_connection* conn, void* self);
  static void on_ready(mg_connection* conn, void* self);
  static int on_data(mg_connection* conn, int bits, char* data, std::size_t len, void* self);
  static void on_close(const mg_connection* conn, void* self);

  // With mutex_ held: the client of conn (nullptr once closed).
  Client* find(const mg_connection* conn);
  void handle_text(Client& client, const std::string& text);
  void handle_binary(Client& client, const std::uint8_t* data, std::size_t len);
  void handle_subscribe(Client& client, const nlohmann::json& request);
  void handle_unsubscribe(Client& client, const nlohmann::json& request);
  void handle_client_advertise(Client& client, const nlohmann::json& request);
  void handle_client_unadvertise(Client& client, const nlohmann::json& request);
  void handle_goal(Client& client, const std::uint8_t* payload, std::size_t len);
  // Status messages (level 0 info, 1 warning, 2 error); errors are counted as bad requests.
  void send_status(Client& client, int level, const std::string& message);
  void reject(Client& client, const std::string& message) { send_status(client, 2, message); }
  bool send_text(mg_connection* conn, const std::string& text);
  void warn_throttled(const std::string& message);

  std::string server_info() const;
  std::string advertisement() const;

  // The sender thread: waits for publish(), encodes /joint_states and /tf, sends to subscribers.
  void run_sender();
  void send_sample(const msg::JointState& state);
  void encode_tf(const msg::JointState& state);
  void send_channel(std::uint32_t channel, std::uint64_t t_ns, const std::vector<std::uint8_t>& payload);

  Options options_;
  std::shared_ptr<const arm::ArmModel> model_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<std::string> joint_names_;
  std::string session_id_;
  mg_context* ctx_ = nullptr;

  mutable std::mutex mutex_;  // clients_ and every write to a socket
  std::vector<std::unique_ptr<Client>> clients_;

  std::mutex sample_mutex_;  // pending_, fresh_, stop_
  std::condition_variable sample_ready_;
  msg::JointState pending_{};
  bool fresh_ = false, stop_ = false;
  std::thread sender_;
  // The sender thread's own: forward kinematics workspace and the encoded messages.
  std::unique_ptr<arm::ArmData> data_;
  std::vector<std::uint8_t> joint_state_cdr_, tf_cdr_, frame_;

  std::mutex goal_mutex_;  // goal_, have_goal_
  msg::CartesianReference goal_{};
  bool have_goal_ = false;

  std::mutex warn_mutex_;  // the throttled log
  std::chrono::steady_clock::time_point last_warn_{};
  std::uint64_t warnings_suppressed_ = 0;

  std::atomic<std::uint64_t> clients_seen_{0}, messages_sent_{0}, goals_received_{0}, goals_rejected_{0},
      bad_requests_{0};
};

}  // namespace selfmotion::viewer
