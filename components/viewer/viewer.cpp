// viewer: a live 3D view of a running graph in the browser, or of a recorded run (replay). It
// serves the page (three.js, built at build time into viewer_web/ beside this plugin) and a
// WebSocket /ws over which it streams JSON messages (frames.hpp). With foxglove_port set it also
// speaks the Foxglove WebSocket protocol on that port (foxglove_server.hpp): /joint_states and /tf
// as ROS 2 CDR for Foxglove Studio, and tool goals from it on /selfmotion/goal.
//
// Ports (in, all optional):
//   joint_state  JointState          the arm: capsules and S-E-W triangle by forward kinematics, tip path
//   map          MapUpdate           occupied voxels (full or incremental maps), sent as changes
//   distance     DistanceReport      witness pairs; every report counts for the closest approach
//   status       ControllerStatus    mode, law, d_min, end-effector error, the law's diagnostics
//   reference    CartesianReference  the reference path of the tip
// Ports (out):
//   goal         CartesianReference  the last valid goal a Foxglove client sent on /selfmotion/goal
//                                    (base frame, phase done), written by the next step
// Params:  address, port, web_root, geometry, urdf, scene, d_safe, d_lim, map_period_s,
//          max_voxels, history_points, replay_dir, replay_speed, foxglove_port
//          (docs/components/viewer.md).
// Summary: viewer.frames_sent, .clients, .closest_distance_m; with Foxglove on: .foxglove_clients,
//          .foxglove_messages_sent, .foxglove_goals_received, .foxglove_goals_rejected,
//          .foxglove_bad_requests.
// Rate:    periodic, `rate: 30` (each step sends one frame to every client).
// Threading: the step runs on the viewer's own thread: it takes the newest sample of each port
//          (older ones are dropped, never queued), all waiting distance reports, and all map
//          updates; civetweb serves HTTP and reads WebSockets on its own threads. Nothing here
//          is on the real-time path: publishers never wait for the viewer. The Foxglove endpoint
//          encodes and sends on its own thread; the step only hands it the newest joint state.
// Replay:  with replay_dir set the ports are unused; the samples come from the recorder's CSV
//          files, and the page's play / pause / seek messages move the time.
#include <dlfcn.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <memory>

#include "foxglove_server.hpp"
#include "frames.hpp"
#include "recording.hpp"
#include "selfmotion/geometry/occupied_map.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/geometry/file_rules.hpp"
#include "selfmotion/runtime/component.hpp"
#include "voxel_set.hpp"
#include "web_server.hpp"

namespace selfmotion::components {
namespace {

using nlohmann::json;
using viewer::HistoryPoint;

// The page's files: viewer_web/ in the folder this plugin was loaded from.
std::string default_web_root() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&default_web_root), &info) == 0 || !info.dli_fname) return "viewer_web";
  return (std::filesystem::path(info.dli_fname).parent_path() / "viewer_web").string();
}

json xyz(const double (&v)[3]) { return json::array({v[0], v[1], v[2]}); }

json voxels_json(const std::vector<geometry::VoxelKey>& keys, const char* field, json& msg) {
  json flat = json::array();
  for (const auto& k : keys) {
    flat.push_back(k.x);
    flat.push_back(k.y);
    flat.push_back(k.z);
  }
  msg[field] = std::move(flat);
  return msg;
}

}  // namespace

class Viewer final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("viewer", PluginKind::kComponent,
                           "live 3D view in the browser (arm, map, witnesses, paths, status) or a replay of a recording")
        // A display: it shows the simulated world's true obstacles; its one output, goal, carries
        // only what a Foxglove user sends, never what the viewer knows of the world.
        .simulation()
        .input<msg::JointState>("joint_state", "arm pose", false)
        .input<msg::MapUpdate>("map", "occupancy map (full or incremental)", false)
        .input<msg::DistanceReport>("distance", "witness pairs and the minimum distance", false)
        .input<msg::ControllerStatus>("status", "controller mode, law, d_min, errors and the law's diagnostics (psi, ...)", false)
        .input<msg::CartesianReference>("reference", "end-effector reference", false)
        .output<msg::CartesianReference>("goal",
                                         "the last tool goal a Foxglove client sent on /selfmotion/goal (geometry_msgs/"
                                         "PoseStamped), in the base frame, phase done, no motion")
        .param_string("address", std::string("127.0.0.1"), {},
                      "listen address (loopback; another one only when the graph sets it)")
        .param_int("port", 8765, 1, 65535, "HTTP and WebSocket port")
        .param_string("web_root", std::string(), {},
                      "the page's folder (empty: viewer_web/ beside the plugin, built there, installed there)")
        .param_string("geometry", std::string(), {},
                      "arm capsules, configs/robots/NAME.geometry.yaml (empty: no arm); --view copies the graph's; "
                      "validate opens and parses it")
        .from_section("robot.geometry")
        .param_string("urdf", std::string(), {},
                      "robot description (empty: the geometry file's urdf:); validate opens and parses it")
        .from_section("robot.urdf")
        .param_string("scene", std::string(), {},
                      "scene file whose true obstacles are drawn (empty: none); --view copies the graph's; validate "
                      "opens and parses it")
        .from_section("world.scene")
        .param_double("d_safe", 0.05, 0.0, 10.0, "m",
                      "witness colours: green beyond d_safe, amber within; --view copies the law's")
        .param_double("d_lim", 0.01, 0.0, 10.0, "m", "witness colours: red within d_lim; --view copies the law's")
        .param_double("map_period_s", 0.2, 0.0, 60.0, "s", "send the map's changes at most this often")
        .param_int("max_voxels", 200000, 0, 10000000, "voxels sent at most (a warning once when the map has more)")
        .param_int("history_points", 20000, 10, 10000000, "plot and path points kept for a client that connects late")
        .param_string("replay_dir", std::string(), {}, "recorder folder to replay (empty: live)")
        .param_double("replay_speed", 1.0, 0.01, 100.0, "", "replay time per wall-clock time")
        .param_int("foxglove_port", 0, 0, 65535,
                   "Foxglove WebSocket port (foxglove.websocket.v1: /joint_states, /tf, goals on /selfmotion/goal) "
                   "on 127.0.0.1 only; 0: off. Needs the robot's urdf")
        .rule(file_rules::urdf_file_rule("urdf"))
        .rule(file_rules::geometry_file_rule("geometry", "urdf"))
        .rule(file_rules::scene_file_rule("scene"))
        .build();
  }

  Status configure(Context& ctx) override {
    ctx_ = &ctx;
    log_ = ctx.logger();
    const Parameters& p = ctx.params();
    joint_in_ = ctx.input<msg::JointState>("joint_state");
    map_in_ = ctx.input<msg::MapUpdate>("map");
    distance_in_ = ctx.input<msg::DistanceReport>("distance");
    status_in_ = ctx.input<msg::ControllerStatus>("status");
    reference_in_ = ctx.input<msg::CartesianReference>("reference");
    goal_out_ = ctx.output<msg::CartesianReference>("goal");
    options_.address = p.get_string("address");
    options_.port = static_cast<int>(p.get_int("port"));
    options_.root = p.get_string("web_root").empty() ? default_web_root() : ctx.resolve_path(p.get_string("web_root"));
    if (!std::filesystem::exists(std::filesystem::path(options_.root) / "index.html")) {
      return Status::Error("parameter 'web_root': expected a folder with index.html, got '" + options_.root + "'");
    }
    d_safe_ = p.get_double("d_safe");
    d_lim_ = p.get_double("d_lim");
    map_period_ns_ = static_cast<std::int64_t>(p.get_double("map_period_s") * 1e9);
    max_voxels_ = static_cast<std::size_t>(p.get_int("max_voxels"));
    map_ = geometry::OccupiedMap(max_voxels_);
    history_points_ = static_cast<std::size_t>(p.get_int("history_points"));
    speed_ = p.get_double("replay_speed");
    if (Status s = configure_foxglove(ctx); !s.ok()) return s;
    try {
      if (!p.get_string("geometry").empty()) {
        const std::string urdf = p.get_string("urdf").empty() ? std::string() : ctx.resolve_path(p.get_string("urdf"));
        arm_ = std::make_unique<viewer::ArmPoser>(ctx.resolve_path(p.get_string("geometry")), urdf);
      }
    } catch (const std::exception& e) {
      return Status::Error("parameter 'geometry': " + std::string(e.what()));
    }
    try {
      if (!p.get_string("scene").empty()) {
        scene_ = scene::load_scene_file(ctx.resolve_path(p.get_string("scene")));
        obstacles_ = viewer::obstacles_json(scene_);
        for (const auto& o : scene_.obstacles) movers_ = movers_ || o.motion.changes();
      }
      lockstep_ = ctx.clock_mode() == ClockMode::kLockstep;
    } catch (const std::exception& e) {
      return Status::Error("parameter 'scene': " + std::string(e.what()));
    }
    if (!p.get_string("replay_dir").empty()) {
      try {
        recording_ = std::make_unique<viewer::Recording>(viewer::load_recording(ctx.resolve_path(p.get_string("replay_dir"))));
      } catch (const std::exception& e) {
        return Status::Error("parameter 'replay_dir': " + std::string(e.what()));
      }
      prepare_replay();
    }
    return Status::Ok();
  }

  Status activate() override {
    try {
      server_ = std::make_unique<viewer::WebServer>(options_, [this](const std::string& m) { on_page_message(m); });
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
    log_->info("viewer on http://{}:{}/ ({})", options_.address, options_.port, recording_ ? "replay" : "live");
    if (foxglove_model_) {
      try {
        foxglove_ = std::make_unique<viewer::FoxgloveServer>(foxglove_options_, foxglove_model_, log_);
      } catch (const std::exception& e) {
        server_.reset();
        return Status::Error("parameter 'foxglove_port': " + std::string(e.what()));
      }
      log_->info("Foxglove WebSocket on ws://{}:{} (/joint_states, /tf; goals on /selfmotion/goal)",
                 foxglove_options_.address, foxglove_options_.port);
    }
    return Status::Ok();
  }

  StepResult step(const StepInfo& info) override {
    json frame = recording_ ? replay_frame(info) : live_frame(info);
    if (!voxel_delta_.is_null()) {
      server_->broadcast(voxel_delta_.dump(), [this] { return hello().dump(); });
      voxel_delta_ = nullptr;
    }
    server_->broadcast(frame.dump(), [this] { return hello().dump(); });
    if (foxglove_) step_foxglove();
    return StepResult::kOk;
  }

  Status deactivate() override {
    if (server_) {
      ctx_->report("viewer.frames_sent", static_cast<std::int64_t>(server_->frames_sent()));
      ctx_->report("viewer.clients", static_cast<std::int64_t>(server_->clients_seen()));
    }
    if (std::isfinite(closest_.d)) ctx_->report("viewer.closest_distance_m", closest_.d);
    if (foxglove_) {
      const viewer::FoxgloveServer::Counters c = foxglove_->counters();
      auto count = [](std::uint64_t v) { return static_cast<std::int64_t>(v); };
      ctx_->report("viewer.foxglove_clients", count(c.clients));
      ctx_->report("viewer.foxglove_messages_sent", count(c.messages_sent));
      ctx_->report("viewer.foxglove_goals_received", count(c.goals_received));
      ctx_->report("viewer.foxglove_goals_rejected", count(c.goals_rejected));
      ctx_->report("viewer.foxglove_bad_requests", count(c.bad_requests));
      log_->info("foxglove summary: {} clients, {} messages sent, {} goals received, {} rejected, {} bad requests",
                 c.clients, c.messages_sent, c.goals_received, c.goals_rejected, c.bad_requests);
      foxglove_.reset();
    }
    server_.reset();
    return Status::Ok();
  }

  Status on_request(const std::string& verb, const std::string&) override {
    return Status::Error("the viewer takes no request '" + verb + "'; its page sends play, pause and seek");
  }

 private:
  double rel_s(std::int64_t t_ns) const { return static_cast<double>(t_ns - t0_ns_) * 1e-9; }

  // foxglove_port > 0: the endpoint's options and the robot model it needs (joint names, /tf).
  Status configure_foxglove(Context& ctx) {
    const Parameters& p = ctx.params();
    foxglove_options_.port = static_cast<int>(p.get_int("foxglove_port"));
    if (foxglove_options_.port == 0) return Status::Ok();
    if (foxglove_options_.port == options_.port) {
      return Status::Error("parameter 'foxglove_port': expected a port other than 'port' (" + std::to_string(options_.port) + ")");
    }
    // Loopback whatever `address` says: a client here may send the arm goals.
    foxglove_options_.address = "127.0.0.1";
    foxglove_options_.graph = ctx.graph_name();
    foxglove_options_.name = "selfmotion viewer (" + ctx.graph_name() + ")";
    std::string urdf = p.get_string("urdf").empty() ? std::string() : ctx.resolve_path(p.get_string("urdf"));
    try {
      if (urdf.empty() && !p.get_string("geometry").empty()) {
        urdf = geometry::geometry_urdf_path(ctx.resolve_path(p.get_string("geometry")));
      }
      if (urdf.empty()) return Status::Error("parameter 'foxglove_port': the endpoint needs the robot: set urdf or geometry");
      foxglove_model_ = std::make_shared<const arm::ArmModel>(arm::ArmModel::from_urdf_file(urdf));
    } catch (const std::exception& e) {
      return Status::Error("parameter 'foxglove_port': the robot '" + urdf + "': " + e.what());
    }
    return Status::Ok();
  }

  // Hands the newest joint state (live: the one taken this step; replay: the one at the replay
  // time) to the endpoint's thread, and gives a goal from a client out on `goal`.
  void step_foxglove() {
    if (!recording_ && js_fresh_) {
      foxglove_->publish(js_);
    } else if (recording_) {
      const long i = viewer::last_at(recording_->joint_state, t_ns_);
      if (i >= 0 && i != replay_js_published_) foxglove_->publish(recording_->joint_state[static_cast<std::size_t>(i)]);
      replay_js_published_ = i;
    }
    js_fresh_ = false;
    msg::CartesianReference goal{};
    if (foxglove_->take_goal(goal)) {
      goal.stamp = have_js_ ? js_.stamp : msg::Stamp{ctx_->now_ns(), 0};
      goal_out_->write(goal);
    }
  }

  json hello() const {
    json voxels = {{"type", "voxels"}, {"full", true}, {"resolution", voxel_resolution_}};
    voxels_json(sent_voxels_.all(), "add", voxels);
    json j = {{"type", "hello"},    {"mode", recording_ ? "replay" : "live"}, {"graph", ctx_->graph_name()},
              {"d_safe", d_safe_},  {"d_lim", d_lim_},   {"obstacles", obstacles_},
              {"voxels", voxels},   {"history", viewer::history_json(history_)}};
    if (recording_) j["replay"] = {{"t_end", rel_s(recording_->t_end_ns())}, {"closest", whole_closest_.to_json()}};
    return j;
  }

  // Arm, reference, witnesses and status into a frame; appends the history point.
  json compose(double t, const msg::JointState* js, const msg::DistanceReport* d, const msg::ControllerStatus* s,
               const msg::CartesianReference* r, HistoryPoint& point) {
    json frame = {{"type", "frame"}, {"t", t}};
    point.t = t;
    if (js && arm_) {
      if (auto pose = arm_->pose(js->q)) {
        frame["arm"] = std::move(*pose);
        point.tip = arm_->tip();
      }
    }
    if (r) {
      frame["ref"] = xyz(r->p_B);
      point.ref = Eigen::Vector3d(r->p_B[0], r->p_B[1], r->p_B[2]);
    }
    if (d) {
      frame["wit"] = viewer::witnesses_json(*d);
      frame["d_report"] = d->count > 0 ? viewer::number_or_null(d->min_distance) : json(nullptr);
      if (d->count > 0) point.d_min = d->min_distance;
    }
    if (s) {
      frame["status"] = viewer::status_json(*s);
      point.psi = diagnostic_value(*s, "psi");  // NaN when the law has no arm angle
      if (!d && std::isfinite(s->d_min)) point.d_min = s->d_min;
    }
    frame["closest"] = closest_.to_json();
    // The scene's moving obstacles where they are at the joint state's time (simulated time in
    // lockstep, the run's time else).
    if (movers_ && js) frame["movers"] = viewer::movers_json(scene_, lockstep_ ? 1e-9 * static_cast<double>(js->stamp.time_ns) : t);
    return frame;
  }

  json live_frame(const StepInfo& info) {
    if (joint_in_->take(js_)) {
      if (!have_t0_) t0_ns_ = js_.stamp.time_ns, have_t0_ = true;
      have_js_ = js_fresh_ = true;
    }
    bool have_d = have_d_;
    distance_in_->take_each(scratch_distance_, [&](const msg::DistanceReport& r) {
      if (!have_t0_) t0_ns_ = r.stamp.time_ns, have_t0_ = true;
      closest_.add(r, rel_s(r.stamp.time_ns));
      last_distance_ = r;
      have_d = true;
    });
    have_d_ = have_d;
    if (status_in_->take(status_)) have_status_ = true;
    if (reference_in_->take(reference_)) have_reference_ = true;
    take_map(info);
    HistoryPoint point;
    point.d_min = point.psi = std::nan("");
    const double t = have_js_ ? rel_s(js_.stamp.time_ns) : 0.0;
    json frame = compose(t, have_js_ ? &js_ : nullptr, have_d_ ? &last_distance_ : nullptr,
                         have_status_ ? &status_ : nullptr, have_reference_ ? &reference_ : nullptr, point);
    if (have_js_) {
      history_.push_back(point);
      if (history_.size() > history_points_) history_.erase(history_.begin(), history_.begin() + static_cast<long>(history_.size() / 2));
    }
    return frame;
  }

  void take_map(const StepInfo& info) {
    map_in_->take_each(scratch_map_, [&](const msg::MapUpdate& u) {
      const std::string e = map_.apply({u.octree._buffer, u.octree._length}, u.resolution, u.full);
      if (!e.empty()) log_->warn("map {}: {}", u.stamp.cycle, e);
      else map_dirty_ = true;
    });
    if (!map_dirty_ || !map_.has_map() || info.time_ns - last_map_ns_ < map_period_ns_) return;
    map_dirty_ = false;
    last_map_ns_ = info.time_ns;
    std::vector<geometry::VoxelKey> keys, added, removed;
    map_.keys(keys);
    if (map_.truncated() && !warned_voxels_) {  // map_ keeps at most max_voxels_
      log_->warn("map: more than max_voxels = {} occupied voxels; the page gets {} of them", max_voxels_, keys.size());
      warned_voxels_ = true;
    }
    voxel_resolution_ = map_.resolution();
    sent_voxels_.update(keys, max_voxels_, added, removed);
    if (added.empty() && removed.empty()) return;
    voxel_delta_ = {{"type", "voxels"}, {"full", false}, {"resolution", voxel_resolution_}};
    voxels_json(added, "add", voxel_delta_);
    voxels_json(removed, "remove", voxel_delta_);
  }

  void prepare_replay() {
    const viewer::Recording& r = *recording_;
    t0_ns_ = r.t_begin_ns();
    t_ns_ = t0_ns_;
    for (const auto& d : r.distance) whole_closest_.add(d, rel_s(d.stamp.time_ns));
  }

  // The samples at replay time t_ns: the newest of each file at or before it.
  json replay_at(std::int64_t t_ns, HistoryPoint& point) {
    const viewer::Recording& r = *recording_;
    auto at = [t_ns](const auto& v) { const long i = viewer::last_at(v, t_ns); return i < 0 ? nullptr : &v[static_cast<std::size_t>(i)]; };
    point.d_min = point.psi = std::nan("");
    return compose(rel_s(t_ns), at(r.joint_state), at(r.distance), at(r.status), at(r.reference), point);
  }

  // The plots and paths from the start to t_ns, one point per 1/30 s, and the closest approach so far.
  void rebuild_replay_history(std::int64_t t_ns) {
    history_.clear();
    HistoryPoint point;
    for (std::int64_t t = t0_ns_; t <= t_ns; t += 33333333) {
      replay_at(t, point);
      history_.push_back(point);
    }
    closest_ = {};
    for (const auto& d : recording_->distance) {
      if (d.stamp.time_ns > t_ns) break;
      closest_.add(d, rel_s(d.stamp.time_ns));
    }
  }

  json replay_frame(const StepInfo& info) {
    const viewer::Recording& r = *recording_;
    const double seek = seek_s_.exchange(std::nan(""));
    const std::int64_t previous = t_ns_;
    if (!std::isnan(seek)) {
      t_ns_ = std::clamp(t0_ns_ + static_cast<std::int64_t>(seek * 1e9), t0_ns_, r.t_end_ns());
    } else if (playing_.load()) {
      t_ns_ = std::min(t_ns_ + static_cast<std::int64_t>(static_cast<double>(info.period_ns) * speed_), r.t_end_ns());
      if (t_ns_ == r.t_end_ns()) playing_.store(false);
    }
    if (!std::isnan(seek) || t_ns_ < previous) {
      rebuild_replay_history(t_ns_);
      server_->send_all(viewer::history_json(history_).dump());
    } else {
      for (const auto& d : r.distance) {
        if (d.stamp.time_ns <= previous) continue;
        if (d.stamp.time_ns > t_ns_) break;
        closest_.add(d, rel_s(d.stamp.time_ns));
      }
    }
    HistoryPoint point;
    json frame = replay_at(t_ns_, point);
    if (t_ns_ != previous || history_.empty()) history_.push_back(point);
    frame["replay"] = {{"t", rel_s(t_ns_)}, {"t_end", rel_s(r.t_end_ns())}, {"playing", playing_.load()}};
    return frame;
  }

  // From a civetweb thread: {"cmd": "play" | "pause" | "seek", "t": seconds}.
  void on_page_message(const std::string& text) {
    const json m = json::parse(text, nullptr, false);
    if (!m.is_object() || !m.contains("cmd") || !m["cmd"].is_string()) return;
    const std::string cmd = m["cmd"];
    if (cmd == "play") playing_.store(true);
    else if (cmd == "pause") playing_.store(false);
    else if (cmd == "seek" && m.contains("t") && m["t"].is_number()) seek_s_.store(m["t"].get<double>());
  }

  Context* ctx_ = nullptr;
  std::shared_ptr<spdlog::logger> log_;
  InputPort<msg::JointState>* joint_in_ = nullptr;
  InputPort<msg::MapUpdate>* map_in_ = nullptr;
  InputPort<msg::DistanceReport>* distance_in_ = nullptr;
  InputPort<msg::ControllerStatus>* status_in_ = nullptr;
  InputPort<msg::CartesianReference>* reference_in_ = nullptr;
  viewer::WebServer::Options options_;
  std::unique_ptr<viewer::WebServer> server_;
  OutputPort<msg::CartesianReference>* goal_out_ = nullptr;
  viewer::FoxgloveServer::Options foxglove_options_;
  std::shared_ptr<const arm::ArmModel> foxglove_model_;  // set when foxglove_port > 0
  std::unique_ptr<viewer::FoxgloveServer> foxglove_;
  bool js_fresh_ = false;
  long replay_js_published_ = -1;
  std::unique_ptr<viewer::ArmPoser> arm_;
  json obstacles_ = json::array();
  scene::Scene scene_;
  bool movers_ = false, lockstep_ = false;
  double d_safe_ = 0.05, d_lim_ = 0.01;
  std::int64_t map_period_ns_ = 0;
  std::size_t max_voxels_ = 0, history_points_ = 0;

  msg::JointState js_{};
  msg::DistanceReport last_distance_{}, scratch_distance_{};
  msg::ControllerStatus status_{};
  msg::CartesianReference reference_{};
  bool have_t0_ = false, have_js_ = false, have_d_ = false, have_status_ = false, have_reference_ = false;
  std::int64_t t0_ns_ = 0;
  viewer::ClosestApproach closest_;
  std::vector<HistoryPoint> history_;

  // The map's occupied voxels straight from the stream, no OcTree built; at most max_voxels.
  geometry::OccupiedMap map_;
  msg::MapUpdate scratch_map_{};
  bool map_dirty_ = false, warned_voxels_ = false;
  std::int64_t last_map_ns_ = 0;
  double voxel_resolution_ = 0;
  viewer::VoxelSet sent_voxels_;
  json voxel_delta_;

  std::unique_ptr<viewer::Recording> recording_;
  viewer::ClosestApproach whole_closest_;
  std::int64_t t_ns_ = 0;
  double speed_ = 1.0;
  std::atomic<bool> playing_{true};  // a replay starts playing
  std::atomic<double> seek_s_{std::nan("")};

 public:
  ~Viewer() override {
    foxglove_.reset();
    server_.reset();
    dds_sample_free(&scratch_map_, &selfmotion_msgs_MapUpdate_desc, DDS_FREE_CONTENTS);
  }
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::Viewer);
