// The viewer's pieces: a recorder folder read back (against the recorder's own writer), the
// voxel changes (against a brute-force set difference), and the WebSocket server (a civetweb
// client on 127.0.0.1:47802 gets the greeting, then the frames).
#include <civetweb.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <thread>
#include <tuple>

#include "mcap_recording.hpp"
#include "recording.hpp"
#include "selfmotion/recording/csv_format.hpp"
#include "voxel_set.hpp"
#include "web_server.hpp"

namespace selfmotion::viewer {
namespace {

template <class T>
void write_csv(const std::filesystem::path& file, const std::vector<T>& rows) {
  std::ofstream f(file);
  f << recording::csv_header(rows.empty() ? T{} : rows.front());
  recording::RowWriter w;
  for (const T& r : rows) {
    recording::csv_row(w, r);
    f.write(w.data(), static_cast<std::streamsize>(w.size()));
  }
}

TEST(Recording, ReadsBackWhatTheRecorderWrote) {
  const auto dir = std::filesystem::temp_directory_path() / "viewer_core_test_recording";
  std::filesystem::create_directories(dir);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<msg::JointState> js(50);
  std::vector<msg::DistanceReport> dr(20);
  std::vector<msg::ControllerStatus> st(10);
  for (std::size_t i = 0; i < js.size(); ++i) {
    js[i].stamp = {static_cast<std::int64_t>(i) * 1000000, i};
    for (double& q : js[i].q) q = u(rng);
  }
  for (std::size_t i = 0; i < dr.size(); ++i) {
    dr[i].stamp = {static_cast<std::int64_t>(i) * 2500000, i};
    dr[i].min_distance = 0.1 + u(rng) * 0.01;
    dr[i].count = 2;
    dr[i].witnesses[1].p_B_obstacle[2] = u(rng);
    dr[i].witnesses[1].obstacle_id = 9;
  }
  for (std::size_t i = 0; i < st.size(); ++i) {
    st[i].stamp = {static_cast<std::int64_t>(i) * 5000000, i};
    st[i].diagnostic_count = 2;
    copy_bounded(st[i].diagnostics[0].name, "psi");
    copy_bounded(st[i].diagnostics[1].name, "f_N");
    st[i].diagnostics[0].value = u(rng);
    st[i].diagnostics[1].value = std::nan("");  // not computed: the recorder writes nan
    st[i].mode = 1;
    copy_bounded(st[i].law, "nullspace,avoidance");  // the recorder writes ',' as '_'
  }
  write_csv(dir / "joint_state.csv", js);
  write_csv(dir / "distance.csv", dr);
  write_csv(dir / "status.csv", st);

  const Recording r = load_recording(dir.string());
  ASSERT_EQ(r.joint_state.size(), js.size());
  ASSERT_EQ(r.distance.size(), dr.size());
  ASSERT_EQ(r.status.size(), st.size());
  EXPECT_TRUE(r.reference.empty());
  for (std::size_t i = 0; i < js.size(); ++i) {
    EXPECT_EQ(r.joint_state[i].stamp.time_ns, js[i].stamp.time_ns);
    for (int k = 0; k < 7; ++k) EXPECT_EQ(r.joint_state[i].q[k], js[i].q[k]);  // exact: shortest round trip
  }
  EXPECT_EQ(r.distance[3].min_distance, dr[3].min_distance);
  EXPECT_EQ(r.distance[3].witnesses[1].p_B_obstacle[2], dr[3].witnesses[1].p_B_obstacle[2]);
  EXPECT_EQ(r.distance[3].witnesses[1].obstacle_id, 9u);
  EXPECT_EQ(diagnostic_value(r.status[4], "psi"), diagnostic_value(st[4], "psi"));
  EXPECT_TRUE(std::isnan(diagnostic_value(r.status[4], "f_N")));
  EXPECT_TRUE(std::isnan(diagnostic_value(r.status[4], "x_N")));  // not in the file
  EXPECT_STREQ(r.status[4].law, "nullspace_avoidance");
  EXPECT_EQ(last_at(r.joint_state, 2500000), 2);
  EXPECT_EQ(last_at(r.joint_state, -1), -1);
  EXPECT_EQ(r.t_end_ns(), 49000000);
}

TEST(Recording, ReadsTheRecordersMcapFileInAFolderWithoutCsvFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "viewer_core_test_mcap";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<msg::JointState> js(20);
  for (std::size_t i = 0; i < js.size(); ++i) {
    js[i].stamp = {static_cast<std::int64_t>(i) * 1000000, i + 1};
    for (int k = 0; k < 7; ++k) js[i].q[k] = u(rng), js[i].tau_measured[k] = u(rng);
    js[i].status[3] = 5;
  }
  std::vector<msg::ControllerStatus> st(4);
  for (std::size_t i = 0; i < st.size(); ++i) {
    st[i].stamp = {static_cast<std::int64_t>(i) * 5000000, i};
    st[i].diagnostic_count = 1;
    copy_bounded(st[i].diagnostics[0].name, "psi");
    st[i].diagnostics[0].value = u(rng);
    copy_bounded(st[i].law, "nullspace,avoidance");  // no CSV: the ',' stays
  }
  {
    recorder::McapRecording mcap(nullptr);  // no URDF: the /selfmotion/ channels only
    ASSERT_EQ(mcap.open((dir / "recording.mcap").string()), "");
    std::uint16_t cj[3] = {}, cs[3] = {};
    mcap.add_port<msg::JointState>("joint_state", cj);
    mcap.add_port<msg::ControllerStatus>("status", cs);
    for (const auto& m : js) mcap.write(cj, m);
    for (const auto& m : st) mcap.write(cs, m);
    bool ok = false;
    mcap.close(ok);
    ASSERT_TRUE(ok);
  }
  const Recording r = load_recording(dir.string());
  ASSERT_EQ(r.joint_state.size(), js.size());
  ASSERT_EQ(r.status.size(), st.size());
  EXPECT_TRUE(r.distance.empty());
  for (std::size_t i = 0; i < js.size(); ++i) {
    EXPECT_EQ(r.joint_state[i].stamp.cycle, js[i].stamp.cycle);
    EXPECT_EQ(std::memcmp(r.joint_state[i].q, js[i].q, sizeof(js[i].q)), 0);
    EXPECT_EQ(std::memcmp(r.joint_state[i].tau_measured, js[i].tau_measured, sizeof(js[i].q)), 0);
    EXPECT_EQ(r.joint_state[i].status[3], 5u);
  }
  EXPECT_EQ(diagnostic_value(r.status[2], "psi"), diagnostic_value(st[2], "psi"));
  EXPECT_STREQ(r.status[2].law, "nullspace,avoidance");
  EXPECT_EQ(r.t_end_ns(), 19000000);

  std::ofstream(dir / "recording.mcap") << "not mcap";
  EXPECT_THROW(load_recording(dir.string()), std::runtime_error);
}

TEST(Recording, RefusesAFileThatIsNotTheRecorders) {
  const auto dir = std::filesystem::temp_directory_path() / "viewer_core_test_bad";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "joint_state.csv") << "time_ns,cycle,q0\n1,2,3\n";
  try {
    load_recording(dir.string());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("joint_state.csv:1: expected the recorder's header"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_recording((dir / "missing").string()), std::runtime_error);
}

TEST(VoxelSet, ChangesAreTheSetDifferences) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> c(-40, 40);
  using Key = std::tuple<int, int, int>;
  VoxelSet set;
  std::set<Key> before;
  std::vector<geometry::VoxelKey> added, removed;
  for (int round = 0; round < 20; ++round) {
    std::vector<geometry::VoxelKey> keys;
    std::set<Key> now;
    for (int i = 0; i < 300; ++i) {
      const geometry::VoxelKey k{c(rng) / 4, c(rng) / 4, c(rng) * 800};  // far keys: the packing's range
      keys.push_back(k);
      now.insert({k.x, k.y, k.z});
    }
    set.update(keys, 1u << 30, added, removed);
    std::set<Key> a, r, want_a, want_r;
    for (const auto& k : added) a.insert({k.x, k.y, k.z});
    for (const auto& k : removed) r.insert({k.x, k.y, k.z});
    std::set_difference(now.begin(), now.end(), before.begin(), before.end(), std::inserter(want_a, want_a.end()));
    std::set_difference(before.begin(), before.end(), now.begin(), now.end(), std::inserter(want_r, want_r.end()));
    EXPECT_EQ(a, want_a);
    EXPECT_EQ(r, want_r);
    EXPECT_EQ(added.size(), want_a.size());  // no key twice
    EXPECT_EQ(set.size(), now.size());
    before = now;
  }
  set.update({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, 2, added, removed);
  EXPECT_EQ(set.size(), 2u);  // the limit
}

struct ClientLog {
  std::mutex mutex;
  std::vector<std::string> messages;
};

int on_client_data(mg_connection*, int bits, char* data, std::size_t len, void* user) {
  if ((bits & 0x0f) != MG_WEBSOCKET_OPCODE_TEXT) return 1;
  auto* log = static_cast<ClientLog*>(user);
  std::lock_guard<std::mutex> lock(log->mutex);
  log->messages.emplace_back(data, len);
  return 1;
}

TEST(WebServer, GreetsEachClientThenStreams) {
  const auto root = std::filesystem::temp_directory_path() / "viewer_core_test_web";
  std::filesystem::create_directories(root);
  std::ofstream(root / "index.html") << "<html>viewer</html>";
  std::atomic<int> commands{0};
  WebServer server({"127.0.0.1", 47802, root.string()}, [&](const std::string& m) {
    if (m == "{\"cmd\":\"pause\"}") ++commands;
  });
  char error[256] = {0};
  ClientLog log;
  mg_connection* client = mg_connect_websocket_client("127.0.0.1", 47802, 0, error, sizeof(error), "/ws", nullptr,
                                                      on_client_data, nullptr, &log);
  ASSERT_NE(client, nullptr) << error;
  for (int i = 0; i < 200 && server.client_count() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  int greetings = 0;
  for (int i = 0; i < 5; ++i) server.broadcast("frame " + std::to_string(i), [&] { ++greetings; return std::string("hello"); });
  const std::string pause = "{\"cmd\":\"pause\"}";
  mg_websocket_client_write(client, MG_WEBSOCKET_OPCODE_TEXT, pause.data(), pause.size());
  for (int i = 0; i < 300; ++i) {
    {
      std::lock_guard<std::mutex> lock(log.mutex);
      if (log.messages.size() >= 6 && commands.load() == 1) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  {
    std::lock_guard<std::mutex> lock(log.mutex);
    ASSERT_EQ(log.messages.size(), 6u);
    EXPECT_EQ(log.messages[0], "hello");
    EXPECT_EQ(log.messages[1], "frame 0");
    EXPECT_EQ(log.messages[5], "frame 4");
  }
  EXPECT_EQ(greetings, 1);
  EXPECT_EQ(commands.load(), 1);
  EXPECT_EQ(server.frames_sent(), 5u);
  mg_close_connection(client);
}

TEST(WebServer, SaysWhereItCannotListen) {
  const auto root = std::filesystem::temp_directory_path();
  WebServer first({"127.0.0.1", 47803, root.string()}, [](const std::string&) {});
  try {
    WebServer second({"127.0.0.1", 47803, root.string()}, [](const std::string&) {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:47803"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace selfmotion::viewer

#include "frames.hpp"
#include "selfmotion/scene/scene.hpp"

namespace {

// A moving obstacle in the frames: where scene::pose_at puts it, in the base frame (the scene's
// robot mounted 1 m up), and hidden outside its window; fixed obstacles are not repeated.
TEST(Frames, MoversAreWhereTheirMotionPutsThem) {
  const auto s = selfmotion::scene::load_scene_string(
      "robot: {base: {position: [0, 0, 1]}}\n"
      "obstacles:\n"
      "  - {name: wall, type: box, size: [1, 1, 0.1]}\n"
      "  - name: ball\n"
      "    type: sphere\n"
      "    radius: 0.1\n"
      "    motion: {interpolation: linear, waypoints: [{t: 0, position: [0, 0, 0]}, {t: 2, position: [1, 0, 0]}],"
      " disappear_s: 3}\n");
  const auto at_1 = selfmotion::viewer::movers_json(s, 1.0);
  ASSERT_EQ(at_1.size(), 1u);
  EXPECT_EQ(at_1[0]["name"], "ball");
  EXPECT_TRUE(at_1[0]["present"].get<bool>());
  EXPECT_NEAR(at_1[0]["p"][0].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(at_1[0]["p"][2].get<double>(), -1.0, 1e-9);  // W's origin is 1 m below B's
  EXPECT_FALSE(selfmotion::viewer::movers_json(s, 3.0)[0]["present"].get<bool>());
}

}  // namespace
