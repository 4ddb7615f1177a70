// Out-of-tree plugins, end to end: install this build into a temporary prefix (moved once
// installed, so nothing may point back at the build tree), build the law and the component in
// damped_inverse_dynamics/ with find_package(selfmotion) alone, hold the law to the control-law
// conformance suite, run the paper's experiment with it swapped in by the graph and switched
// to at runtime (the component in the graph too), and check the loader refuses a foreign
// plugin ABI and a user's plugin shadowing a built-in one.
// DDS domains 130-131, UDP ports 47700-47703.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

const std::string kSource = SELFMOTION_SOURCE_DIR;
const std::string kBuild = SELFMOTION_BINARY_DIR;
const std::string kLaw = "damped_inverse_dynamics";
const std::string kLibDir = SELFMOTION_INSTALL_LIBDIR;  // GNUInstallDirs' (plugins: lib/selfmotion/plugins always)

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

Table read_csv(const std::string& path) {
  Table t;
  std::ifstream f(path);
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  std::string line;
  if (std::getline(f, line)) t.header = split(line);
  while (std::getline(f, line)) t.rows.push_back(split(line));
  return t;
}

class OutOfTree : public ::testing::Test {
 protected:
  // Install, move the prefix, build the law: once for all tests; a failure is kept in error_.
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/selfmotion_oot_XXXXXX";
    root_ = mkdtemp(tmpl);
    const fs::path staged = root_ / "staged";
    prefix_ = root_ / "prefix";
    law_build_ = root_ / "law-build";
    auto step = [](const std::string& what, const std::string& cmd, double limit) {
      if (!error_.empty()) return;
      const auto r = run_process(cmd + " 2>&1", limit);
      std::printf("%-28s %6.1f s\n", what.c_str(), r.seconds);
      if (r.exit_code != 0) error_ = what + " failed (exit " + std::to_string(r.exit_code) + "):\n" + r.out;
    };
    step("install", std::string(SELFMOTION_CMAKE_COMMAND) + " --install " + kBuild + " --prefix " + staged.string(), 120);
    if (error_.empty()) fs::rename(staged, prefix_);  // relocated: any prefix must work
    step("configure the law", std::string(SELFMOTION_CMAKE_COMMAND) + " -S " + kSource + "/tests/out_of_tree/" + kLaw +
                                  " -B " + law_build_.string() + " -G Ninja -DCMAKE_BUILD_TYPE=Release" +
                                  " -DCMAKE_PREFIX_PATH=" + prefix_.string() + " -DEXAMPLE_REFUSED_VARIANTS=ON",
         120);
    step("build the plugins", std::string(SELFMOTION_CMAKE_COMMAND) + " --build " + law_build_.string() + " -j2", 300);
    if (error_.empty()) {
      configs_ = prefix_ / "share/selfmotion/configs";
      fs::copy_file(kSource + "/tests/out_of_tree/" + kLaw + "/solar_panel_damped.yaml", configs_ / "solar_panel_damped.yaml");
    }
  }

  static void TearDownTestSuite() {
    if (error_.empty() && !::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(root_);
    else std::printf("left for inspection: %s\n", root_.c_str());
  }

  void SetUp() override { ASSERT_TRUE(error_.empty()) << error_; }

  static std::string cli() { return (prefix_ / "bin/selfmotion").string(); }
  static std::string law_plugins() { return (law_build_ / "lib/selfmotion/plugins").string(); }

  // The paper's task (2 s hold, the 0.2 m pull in 6 s), stopped 1 s after it is done, on its
  // own domain and ports, through the installed CLI with the law's folder on the plugin path.
  static selfmotion::testing::ProcessResult run_experiment(const std::string& graph, int domain, int port,
                                                           const std::string& out, const std::string& extra) {
    fs::remove_all(out);
    const std::string ports = " --set sim.local_port=" + std::to_string(port + 1) + " --set sim.peer_port=" +
                              std::to_string(port) + " --set driver.local_port=" + std::to_string(port) +
                              " --set driver.peer_port=" + std::to_string(port + 1);
    return run_process("SELFMOTION_DOMAIN=" + std::to_string(domain) + " SELFMOTION_PLUGIN_PATH=" + law_plugins() +
                           " " + cli() + " run " + (configs_ / graph).string() + ports +
                           " --set task.settle_s=1.0 --set task.max_duration_s=12"
                           " --set recorder.output_dir=" + out + " --summary " + out + ".json" + extra +
                           " --log-level warn 2>&1",
                       240);
  }

  // How far the tool point moved from the first to the last recorded joint state, by the
  // installed CLI's own kinematics.
  static double tool_travel(const std::string& out) {
    const Table js = read_csv(out + "/joint_state.csv");
    if (js.rows.size() < 2) return 0;
    std::vector<std::size_t> columns;
    for (int j = 0; j < 7; ++j) {
      std::string name = "q";
      name += std::to_string(j);
      columns.push_back(static_cast<std::size_t>(js.column(name)));
    }
    auto tool = [&](const std::vector<std::string>& row) {
      std::string q;
      for (std::size_t c : columns) q += (q.empty() ? "" : ",") + row[c];
      const auto r = run_process(cli() + " robot " + (configs_ / "robots/hit_arm.urdf").string() + " --q " + q + " --json", 30);
      return json::parse(r.out)["tip_pose"]["position"].get<std::vector<double>>();
    };
    const auto a = tool(js.rows.front()), b = tool(js.rows.back());
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  }

  // The installed runtime's plugin ABI, as the package states it.
  static std::string installed_abi() {
    std::smatch m;
    const std::string config = read_file((prefix_ / kLibDir / "cmake/selfmotion/selfmotionConfig.cmake").string());
    return std::regex_search(config, m, std::regex(R"(set\(SELFMOTION_PLUGIN_ABI_VERSION ([0-9]+)\))")) ? m[1].str() : "";
  }

  static inline fs::path root_, prefix_, law_build_, configs_;
  static inline std::string error_;
};

TEST_F(OutOfTree, InstalledFilesPointIntoThePrefixOnly) {
  // Every RPATH is $ORIGIN-relative; the prefix moved after installing, so a path into the
  // build tree or the staging folder would show here.
  for (const std::string& f : {std::string("bin/selfmotion"), kLibDir + "/libselfmotion_control.so",
                              std::string("lib/selfmotion/plugins/libselfmotion_controller.so")}) {
    const auto r = run_process("readelf -d " + (prefix_ / f).string(), 30);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("$ORIGIN"), std::string::npos) << f << "\n" << r.out;
    EXPECT_EQ(r.out.find(kBuild), std::string::npos) << f << " points into the build tree\n" << r.out;
    EXPECT_EQ(r.out.find("staged"), std::string::npos) << f << "\n" << r.out;
  }
  const auto r = run_process("SELFMOTION_PLUGIN_PATH=" + law_plugins() + " " + cli() + " plugins --describe " + kLaw + " 2>&1", 30);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("D_N"), std::string::npos) << r.out;
}

TEST_F(OutOfTree, LawPassesTheConformanceSuite) {
  const auto r = run_process("SELFMOTION_CONFORMANCE_LAWS=" + kLaw + " SELFMOTION_PLUGIN_PATH=" + law_plugins() + " " +
                                 SELFMOTION_CONFORMANCE_TEST + " 2>&1",
                             120);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // The suite ran on this law, every case of it.
  EXPECT_NE(r.out.find("ControlLawConformance/" + kLaw + ".UpdateAllocatesNothingAndLocksNothing"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[  PASSED  ] 6 tests"), std::string::npos) << r.out;
}

TEST_F(OutOfTree, ExperimentRunsWithTheLawSwappedInByTheGraph) {
  const std::string out = (root_ / "graph_swap").string();
  const auto r = run_experiment("solar_panel_damped.yaml", 130, 47700, out, "");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json s = json::parse(read_file(out + ".json"));
  const Table status = read_csv(out + "/status.csv");
  const int law = status.column("law");
  ASSERT_GE(law, 0);
  ASSERT_GT(status.rows.size(), 8000u) << "expected about 9 s of 1 kHz cycles";
  std::size_t ours = 0;
  for (const auto& row : status.rows) ours += row[static_cast<std::size_t>(law)] == kLaw;
  EXPECT_EQ(ours, status.rows.size()) << "every cycle ran the out-of-tree law";
  const double travel = tool_travel(out);
  EXPECT_GT(travel, 0.15) << "the tool was to move 0.2 m";
  // The damped law holds the arm angle, like the paper's baseline: its elbow runs into the panel,
  // and the contact leaves the tool at its goal position but turned (0.23 rad) from the goal
  // orientation. The reference finished; the task, honestly, stalled there.
  EXPECT_TRUE(s["reference_done"].get<bool>());
  EXPECT_EQ(s["outcome"], "stalled");
  EXPECT_GT(s["final_ee_orientation_error_rad"].get<double>(), 0.1);
  EXPECT_LT(s["max_ee_error_m"].get<double>(), 0.01);
  EXPECT_LT(s["final_ee_error_m"].get<double>(), 0.001);
  EXPECT_EQ(s["safe_hold_cycles"].get<double>(), 0);
  // The law's own diagnostic reaches the recording and the summary by name (selfmotion knows
  // nothing of it); it declares no arm angle, so the summary has none.
  const int null_speed = status.column("null_speed");
  ASSERT_GE(null_speed, 0) << "no null_speed column in status.csv";
  EXPECT_GE(std::stod(status.rows.back()[static_cast<std::size_t>(null_speed)]), 0.0);
  ASSERT_TRUE(s.contains("diagnostic_max_abs_null_speed"));
  EXPECT_GT(s["diagnostic_max_abs_null_speed"].get<double>(), 0.0) << "the elbow's contact moves the self-motion";
  EXPECT_FALSE(s.contains("arm_angle_change_deg"));
  std::printf("graph swap: %zu cycles, tool travel %.1f mm, max error moving %.2f mm, final %.3f mm, "
              "self-motion speed up to %.3f rad/s, min distance %.1f mm, collided %s; %.1f s\n",
              status.rows.size(), travel * 1e3, s["max_ee_error_m"].get<double>() * 1e3,
              s["final_ee_error_m"].get<double>() * 1e3, s["diagnostic_max_abs_null_speed"].get<double>(),
              s["min_distance_m"].get<double>() * 1e3, s["collided"].get<bool>() ? "yes" : "no", r.seconds);
}

TEST_F(OutOfTree, ExperimentSwitchesToTheLawAtRuntime) {
  const std::string out = (root_ / "runtime_switch").string();
  const std::string env = "SELFMOTION_DOMAIN=131 ";
  selfmotion::testing::ProcessResult run;
  // The same graph with the out-of-tree component added, starting on the built-in baseline.
  selfmotion::testing::write_file((configs_ / "solar_panel_damped_speed.yaml").string(),
                                  "include: solar_panel_damped.yaml\n"
                                  "nodes:\n"
                                  "  speed: {plugin: joint_speed, trigger: [joint_state], dispatch: inline}\n"
                                  "connections:\n"
                                  "  - driver.joint_state -> speed.joint_state\n");
  std::thread experiment([&] {
    run = run_experiment("solar_panel_damped_speed.yaml", 131, 47702, out,
                         " --set controller.law=inverse_dynamics --set trajectory.durations=[24.0] --set task.max_duration_s=14");
  });
  // The pull slowed to 24 s and the run stopped at 14 s (half way, the elbow still 25 mm and
  // more from the panel), so that however fast or loaded the machine, the switch comes while
  // the arm moves: after 2500 status samples (t >= 2.5 s, the hold ends at 2 s).
  const auto watch = run_process(env + cli() + " echo sm/controller/status --count 2500 --timeout 120 > /dev/null 2>&1", 150);
  const auto sw = run_process(env + cli() + " switch controller " + kLaw + " --timeout 20 2>&1", 60);
  experiment.join();
  ASSERT_EQ(run.exit_code, 0) << run.out;
  ASSERT_EQ(watch.exit_code, 0) << "no controller status seen";
  ASSERT_EQ(sw.exit_code, 0) << sw.out;

  const Table status = read_csv(out + "/status.csv");
  const Table command = read_csv(out + "/command.csv");
  const int law = status.column("law");
  ASSERT_GE(law, 0);
  std::size_t switch_row = 0, switches = 0;
  for (std::size_t i = 1; i < status.rows.size(); ++i) {
    const auto& before = status.rows[i - 1][static_cast<std::size_t>(law)];
    const auto& now = status.rows[i][static_cast<std::size_t>(law)];
    if (before != now) {
      ++switches;
      if (before == "inverse_dynamics" && now == kLaw) switch_row = i;
    }
  }
  ASSERT_GT(switch_row, 0u) << "no switch to " << kLaw << " recorded";
  EXPECT_EQ(switches, 1u);
  // Bumpless as the built-in laws are (law_switch_test): no torque step above 1 % of a joint's
  // effort limit from 20 cycles before the switch to 30 after the cross-fade.
  const auto robot = json::parse(run_process(cli() + " robot " + (configs_ / "robots/hit_arm.urdf").string() + " --json", 30).out);
  double worst = 0;
  for (std::size_t i = std::max<std::size_t>(1, switch_row - 20); i < std::min(command.rows.size(), switch_row + 50); ++i) {
    for (int j = 0; j < 7; ++j) {
      const auto c = static_cast<std::size_t>(command.column("tau" + std::to_string(j)));
      const double step = std::abs(std::stod(command.rows[i][c]) - std::stod(command.rows[i - 1][c]));
      worst = std::max(worst, step / robot["joints"][static_cast<std::size_t>(j)]["effort"].get<double>());
    }
  }
  EXPECT_LT(worst, 0.01);
  const double t_switch = std::stod(status.rows[switch_row][static_cast<std::size_t>(status.column("time_ns"))]) * 1e-9;
  EXPECT_GT(t_switch, 2.0) << "the switch came before the pull";
  const json s = json::parse(read_file(out + ".json"));
  const double travel = tool_travel(out);
  EXPECT_GT(travel, 0.05) << "the tool was to move 0.1 m";
  EXPECT_FALSE(s["collided"].get<bool>());
  EXPECT_LT(s["max_ee_error_m"].get<double>(), 0.01);
  EXPECT_EQ(s["safe_hold_cycles"].get<double>(), 0);
  // The component saw the arm move: the slow pull's joint speeds are hundredths of a rad/s.
  ASSERT_TRUE(s.contains("speed.peak_joint_speed_rad_s")) << s.dump(2);
  const double peak = s["speed.peak_joint_speed_rad_s"].get<double>();
  EXPECT_GT(peak, 0.005);
  EXPECT_LT(peak, 1.0);
  std::printf("runtime switch at cycle %zu of %zu (t = %.3f s): largest torque step %.3f %% of the effort limit; "
              "tool travel %.1f mm, max error moving %.2f mm; joint_speed peak %.3f rad/s; %.1f s\n",
              switch_row, status.rows.size(), t_switch,
              worst * 100, travel * 1e3, s["max_ee_error_m"].get<double>() * 1e3, peak, run.seconds);
}

TEST_F(OutOfTree, ForeignAbiIsRefusedNamingBothVersions) {
  const std::string abi = installed_abi();
  ASSERT_FALSE(abi.empty());
  const std::string foreign = std::to_string(std::stoi(abi) + 1000);
  const std::string file = (law_build_ / "foreign_abi/libselfmotion_damped_inverse_dynamics_foreign_abi.so").string();
  ASSERT_TRUE(fs::exists(file));
  const std::string expected = file + ": plugin ABI version " + foreign + ", but this selfmotion runtime has ABI version " + abi;
  const auto listed = run_process("SELFMOTION_PLUGIN_PATH=" + (law_build_ / "foreign_abi").string() + " " + cli() + " plugins 2>&1", 30);
  EXPECT_NE(listed.out.find(expected), std::string::npos) << listed.out;
  // A graph hosting it fails validation with the same reason.
  const std::string graph = (configs_ / "solar_panel_foreign_abi.yaml").string();
  selfmotion::testing::write_file(graph,
                                  "include: solar_panel.yaml\n"
                                  "nodes:\n"
                                  "  controller:\n"
                                  "    params: {law: damped_inverse_dynamics_foreign_abi}\n"
                                  "    laws: {damped_inverse_dynamics_foreign_abi: {}}\n");
  const auto checked = run_process("SELFMOTION_PLUGIN_PATH=" + (law_build_ / "foreign_abi").string() + " " + cli() +
                                       " validate " + graph + " 2>&1",
                                   30);
  EXPECT_EQ(checked.exit_code, 2) << checked.out;
  EXPECT_NE(checked.out.find(expected), std::string::npos) << checked.out;
  std::printf("foreign ABI: %s\n", expected.c_str());
}

TEST_F(OutOfTree, UserPluginShadowingABuiltInIsRefusedNamingBothFiles) {
  // The user's component built under the name of the built-in 'relay'.
  const fs::path mine = law_build_ / "shadowing/libselfmotion_relay.so";
  const fs::path builtin = prefix_ / "lib/selfmotion/plugins/libselfmotion_relay.so";
  ASSERT_TRUE(fs::exists(mine));
  const auto r = run_process("SELFMOTION_PLUGIN_PATH=" + mine.parent_path().string() + " " + cli() + " validate " +
                                 (configs_ / "examples/ping_relay.yaml").string() + " 2>&1",
                             30);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const std::string expected = "plugin 'relay' is declared twice: by " + mine.string() + " and by " + builtin.string();
  EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
  std::printf("shadowing: %s\n", expected.c_str());
}

}  // namespace
