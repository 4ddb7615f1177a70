// A study end to end (docs/BENCHMARK.md): `selfmotion experiment --jobs 2` on six drawn scenes
// (study_small.yaml), the classification checked against the baseline's own summaries and the
// scenes' start distances, every law run's verdict re-judged from its summary, the CSV against
// the summary's rates. Lockstep: the figures do not depend on the machine's load.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using selfmotion::testing::read_file;
using selfmotion::testing::run_process;

const std::string kBin = std::string(SELFMOTION_BINARY_DIR) + "/bin/selfmotion";
const std::string kSpec = std::string(SELFMOTION_SOURCE_DIR) + "/tests/apps/selfmotion/study_small.yaml";

std::vector<std::map<std::string, std::string>> read_csv(const std::string& file) {
  std::ifstream f(file);
  std::string line, cell;
  std::getline(f, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  while (std::getline(hs, cell, ',')) header.push_back(cell);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(f, line)) {
    std::map<std::string, std::string> row;
    std::size_t start = 0;
    for (const auto& h : header) {
      const std::size_t end = line.find(',', start);
      row[h] = line.substr(start, end == std::string::npos ? std::string::npos : end - start);
      start = end == std::string::npos ? line.size() : end + 1;
    }
    rows.push_back(row);
  }
  return rows;
}

double number(const json& j, const char* key) { return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN; }

TEST(Study, SixScenesAreClassifiedJudgedAndTabulated) {
  // Slots 0 and 1 take DDS domains 167 and 168: no other test uses them.
  const std::string out = std::string(SELFMOTION_BINARY_DIR) + "/test_out/study_small";
  fs::remove_all(out);
  const auto r = run_process("SELFMOTION_DOMAIN=166 " + kBin + " experiment " + kSpec + " --jobs 2 --out " + out + " 2>&1", 1500);
  ASSERT_EQ(r.exit_code, 0) << r.out.substr(r.out.size() > 6000 ? r.out.size() - 6000 : 0);
  EXPECT_NE(r.out.find("runs done"), std::string::npos) << "a progress line";

  const auto rows = read_csv(out + "/scenes.csv");
  ASSERT_EQ(rows.size(), 6u);
  const json summary = json::parse(read_file(out + "/summary.json"));
  std::map<std::string, int> hard, hard_ok;
  int hard_scenes = 0;
  for (const auto& row : rows) {
    const std::string id = row.at("scene");
    const std::string cls = row.at("class");
    ASSERT_TRUE(fs::exists(out + "/scenes/" + id + ".yaml")) << id;
    // Invalid: the arm starts within d_safe; such a scene is not run at all.
    const double start = std::stod(row.at("start_distance_m"));
    EXPECT_EQ(cls == "invalid", start < 0.05) << id;
    if (cls == "invalid") {
      EXPECT_FALSE(fs::exists(out + "/" + id)) << id << " was run";
      EXPECT_EQ(row.at("arm_angle.result"), "");
      continue;
    }
    // Hard exactly when the baseline's own summary says it collided.
    const json base = json::parse(read_file(out + "/" + id + "/baseline/summary.json"));
    EXPECT_EQ(cls, base["collided"].get<bool>() ? "hard" : "easy") << id;
    hard_scenes += cls == "hard";
    for (const char* run : {"arm_angle", "gradient"}) {
      const json s = json::parse(read_file(out + "/" + id + "/" + run + "/summary.json"));
      // The verdict, judged again here from the run's summary.
      const bool ok = s["outcome"] == "done" && s["fault"] == "" && !s["collided"].get<bool>() &&
                      number(s, "min_distance_m") >= 0.01 && number(s, "max_ee_error_moving_m") <= 0.001 &&
                      number(s, "final_ee_error_m") <= 0.0001;
      const std::string result = row.at(std::string(run) + ".result");
      EXPECT_EQ(result == "ok", ok) << id << " " << run << ": " << result;
      EXPECT_NEAR(std::stod(row.at(std::string(run) + ".min_distance_m")), number(s, "min_distance_m"), 1e-6);
      if (cls == "hard") {
        ++hard[run];
        hard_ok[run] += ok;
      }
    }
  }
  // The two scenes made to be what they are.
  for (const auto& row : rows) {
    if (row.at("family") == "start_ball") EXPECT_EQ(row.at("class"), "invalid");
    if (row.at("family") == "far_ball") EXPECT_EQ(row.at("class"), "easy");
  }
  EXPECT_GE(hard_scenes, 2) << "the scenes of study_small.yaml are drawn so that some are hard";
  EXPECT_EQ(summary["scenes"].get<int>(), 6);
  for (const char* run : {"arm_angle", "gradient"}) {
    const json& agg = summary["runs"][run];
    EXPECT_EQ(agg["hard_scenes"].get<int>(), hard[run]) << run;
    EXPECT_EQ(agg["hard_successes"].get<int>(), hard_ok[run]) << run;
    EXPECT_GE(number(agg, "realtime_factor_min"), 0.0);
  }
  for (const char* png : {"success_by_family.png", "min_distance.png", "success_vs_speed.png"})
    EXPECT_GT(fs::file_size(out + "/" + png), 1000u) << png;
}

TEST(Study, TheSameSeedDrawsTheSameScenes) {
  // --scenes-only: the reference run and the drawing. Twice with the spec's seed, once with
  // another (a copy of the spec with its paths made absolute).
  const std::string out = std::string(SELFMOTION_BINARY_DIR) + "/test_out/study_seeds";
  fs::remove_all(out);
  fs::create_directories(out);
  std::string text = read_file(kSpec);
  const std::string dir = std::string(SELFMOTION_SOURCE_DIR) + "/tests/apps/selfmotion/";
  for (std::size_t at = 0; (at = text.find("../../../", at)) != std::string::npos;) text.replace(at, 0, dir), at += dir.size() + 9;
  const std::size_t seed = text.find("seed: 1\n");
  ASSERT_NE(seed, std::string::npos);
  text.replace(seed, 8, "seed: 2\n");
  selfmotion::testing::write_file(out + "/other_seed.yaml", text);
  for (const std::string& run : {std::string("a"), std::string("b")}) {
    const auto r = run_process("SELFMOTION_DOMAIN=169 " + kBin + " experiment " + kSpec + " --scenes-only --out " + out + "/" + run + " 2>&1", 120);
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  const auto r = run_process("SELFMOTION_DOMAIN=169 " + kBin + " experiment " + out + "/other_seed.yaml --scenes-only --out " + out + "/c 2>&1", 120);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  int files = 0, same_as_other = 0;
  for (const auto& e : fs::directory_iterator(out + "/a/scenes")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(read_file(e.path().string()), read_file(out + "/b/scenes/" + name)) << name;
    same_as_other += read_file(e.path().string()) == read_file(out + "/c/scenes/" + name);
    ++files;
  }
  EXPECT_EQ(files, 6);
  // The start ball and the far ball have fixed radius and clearance but a drawn side: all differ.
  EXPECT_EQ(same_as_other, 0);
}

}  // namespace
