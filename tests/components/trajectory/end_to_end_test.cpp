// The trajectory in a real graph, run by the CLI: trajectory (1 kHz) -> recorder, with the test
// watching the reference over DDS (domain 22) and sending "hold" and "resume" NodeRequests while
// the tool moves. The recorded CSV is then checked: the task's ends, velocity against finite
// differences of the recorded positions (non-uniform steps), continuity through hold and resume.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/messages.hpp"
#include "support/process.hpp"

namespace {

using namespace selfmotion;
using selfmotion::testing::run_process;

const std::string kCli = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kGraph = std::string(SELFMOTION_SOURCE_DIR) + "/tests/components/trajectory/trajectory_recorder.yaml";

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<std::int64_t> time_ns;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv read_csv(const std::string& path) {
  Csv c;
  std::ifstream f(path);
  std::string line;
  if (!std::getline(f, line)) return c;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) c.header.push_back(cell);
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    std::string cell;
    std::getline(ls, cell, ',');
    c.time_ns.push_back(std::stoll(cell));
    row.push_back(0);
    while (std::getline(ls, cell, ',')) row.push_back(std::stod(cell));
    EXPECT_EQ(row.size(), c.header.size()) << line;
    c.rows.push_back(row);
  }
  return c;
}

void send_request(dds_entity_t writer, std::uint64_t id, const char* verb) {
  msg::NodeRequest r{};
  r.id = id;
  copy_bounded(r.node, "trajectory");
  copy_bounded(r.verb, verb);
  ASSERT_GE(dds_write(writer, &r), 0);
}

TEST(TrajectoryEndToEnd, HoldAndResumeOverDdsRecordedAsCsv) {
  const std::string dir = "/tmp/selfmotion_traj_e2e";
  std::filesystem::remove_all(dir);
  selfmotion::testing::ProcessResult run;
  std::thread cli([&] {
    run = run_process("SELFMOTION_DOMAIN=22 " + kCli + " run " + kGraph + " --duration 4 --set recorder.output_dir=" +
                          dir,
                      60);
  });

  dds::Participant p(22, dds::loopback_config_xml());
  dds::Qos q;
  q.depth = 16;
  dds_qos_t* qos = dds::make_qos(q);
  dds::Entity reader(dds_create_reader(
      p.get(), p.topic("sm/trajectory/reference", &selfmotion_msgs_CartesianReference_desc), qos, nullptr));
  dds::Entity requests(dds_create_writer(p.get(), p.topic("sm/_request", &selfmotion_msgs_NodeRequest_desc), qos, nullptr));
  dds::Entity replies(dds_create_reader(p.get(), p.topic("sm/_reply", &selfmotion_msgs_NodeReply_desc), qos, nullptr));
  dds_delete_qos(qos);

  // Watch the reference: hold once a quarter of the way, resume after 0.3 s standing still.
  enum { kWaiting, kHeld, kResumed } state = kWaiting;
  int still = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (state != kResumed && std::chrono::steady_clock::now() < deadline) {
    msg::CartesianReference r;
    void* ptr = &r;
    dds_sample_info_t info;
    while (dds_take(reader.get(), &ptr, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      if (state == kWaiting && r.progress > 0.25) {
        send_request(requests.get(), 1, "hold");
        state = kHeld;
      } else if (state == kHeld && r.phase == selfmotion_msgs_kPhaseHolding && r.v_B[0] == 0.0 && ++still == 300) {
        send_request(requests.get(), 2, "resume");
        state = kResumed;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(state, kResumed);
  // Both requests answered ok.
  int ok_replies = 0;
  for (int i = 0; i < 500 && ok_replies < 2; ++i) {
    msg::NodeReply rep;
    void* ptr = &rep;
    dds_sample_info_t info;
    while (dds_take(replies.get(), &ptr, &info, 1, 1) > 0) ok_replies += info.valid_data && rep.ok;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(ok_replies, 2);
  cli.join();
  ASSERT_EQ(run.exit_code, 0) << run.out;

  const Csv c = read_csv(dir + "/reference.csv");
  // About 4000 rows on an idle machine; a loaded one skips missed 1 kHz periods (2205 rows with
  // 1785 deadline misses under three CPU hogs), which the checks below allow: every step that ran
  // is recorded, and the run still holds, resumes and finishes.
  ASSERT_GT(c.rows.size(), 1000u) << run.out;
  const int px = c.col("p_B_x"), vx = c.col("v_B_x"), phase = c.col("phase"), cycle = c.col("cycle");
  EXPECT_EQ(c.col("quat_B_w"), 5);
  EXPECT_EQ(c.rows.front()[px], 0.2);
  EXPECT_EQ(c.rows.front()[phase], selfmotion_msgs_kPhaseHolding);
  EXPECT_NEAR(c.rows.back()[px], 0.0, 1e-15);
  EXPECT_EQ(c.rows.back()[phase], selfmotion_msgs_kPhaseDone);
  EXPECT_EQ(c.rows.back()[c.col("quat_B_x")], 1.0);
  bool saw_request_hold = false;
  double max_dv = 0;
  for (std::size_t k = 1; k + 1 < c.rows.size(); ++k) {
    ASSERT_EQ(c.rows[k][cycle], c.rows[k - 1][cycle] + 1) << "lost a sample at row " << k;
    // Three-point derivative on a non-uniform grid (exact for quadratics): the steps' jitter.
    const double h1 = (c.time_ns[k] - c.time_ns[k - 1]) * 1e-9, h2 = (c.time_ns[k + 1] - c.time_ns[k]) * 1e-9;
    const double p0 = c.rows[k - 1][px], p1 = c.rows[k][px], p2 = c.rows[k + 1][px];
    const double v_fd = -h2 / (h1 * (h1 + h2)) * p0 + (h2 - h1) / (h1 * h2) * p1 + h1 / (h2 * (h1 + h2)) * p2;
    EXPECT_NEAR(c.rows[k][vx], v_fd, 2e-4 + 50 * h1 * h2) << "row " << k << " h1 " << h1 << " h2 " << h2;
    const double dt = h1;
    max_dv = std::max(max_dv, std::abs(c.rows[k][vx] - c.rows[k - 1][vx]) / dt);
    saw_request_hold |= c.rows[k][phase] == selfmotion_msgs_kPhaseHolding && c.rows[k][c.col("progress")] > 0.25;
  }
  EXPECT_TRUE(saw_request_hold);
  // The largest acceleration of this run: p'' + p' sigma_dot = 0.2 * 7.6 / 1.44 + 0.36 * 10.9.
  EXPECT_LT(max_dv, 6.0);
}

}  // namespace
