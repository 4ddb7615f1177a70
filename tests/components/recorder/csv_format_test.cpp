// The recorder's CSV layout: header and row of every message type agree column for column,
// names are unique and as documented, and every value parses back to exactly what was recorded.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "selfmotion/recording/csv_format.hpp"

namespace {

using namespace selfmotion;
using namespace selfmotion::recording;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string s = line;
  if (!s.empty() && s.back() == '\n') s.pop_back();
  std::stringstream ss(s);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

// name + index (built by appending: GCC 12 warns falsely on "literal" + std::string).
std::string column(const char* name, int i) {
  std::string s(name);
  s += std::to_string(i);
  return s;
}

template <class T>
std::vector<std::string> row_of(const T& m) {
  static RowWriter w;  // 16 KiB: not on the stack
  csv_row(w, m);
  EXPECT_FALSE(w.overflowed());
  EXPECT_EQ(w.data()[w.size() - 1], '\n');
  return split(std::string(w.data(), w.size()));
}

template <class T>
void expect_consistent(std::size_t columns, const char* third) {
  const auto header = split(csv_header<T>());
  EXPECT_EQ(header.size(), columns);
  EXPECT_EQ(std::set<std::string>(header.begin(), header.end()).size(), header.size()) << "duplicate names";
  EXPECT_EQ(header[0], "time_ns");
  EXPECT_EQ(header[1], "cycle");
  EXPECT_EQ(header[2], third);
  T zero{};
  EXPECT_EQ(row_of(zero).size(), header.size());
}

TEST(RecorderCsv, HeaderAndRowsAgreeForEveryType) {
  expect_consistent<msg::JointState>(2 + 4 * 7 + 1, "q0");
  expect_consistent<msg::JointCommand>(2 + 2 + 14, "state_cycle");
  expect_consistent<msg::CartesianReference>(2 + 3 + 4 + 4 * 3 + 2, "p_B_x");
  expect_consistent<msg::DistanceReport>(2 + 3 + 8 * 9, "state_cycle");
  expect_consistent<msg::ControllerStatus>(2 + 7, "mode");  // no diagnostics
  expect_consistent<msg::SimTruth>(2 + 2 + 16 + 1, "min_distance");
  expect_consistent<msg::Health>(2 + 9, "node");
  const auto h = split(csv_header<msg::DistanceReport>());
  EXPECT_EQ(h[5], "w0_p_B_arm_x");
  EXPECT_EQ(h.back(), "w7_obstacle_id");
  const auto r = split(csv_header<msg::CartesianReference>());
  EXPECT_EQ(r[5], "quat_B_w");
  EXPECT_EQ(r[8], "quat_B_z");
}

TEST(RecorderCsv, ValuesRoundTripExactly) {
  msg::JointState js{};
  js.stamp.time_ns = std::numeric_limits<std::int64_t>::max();
  js.stamp.cycle = std::numeric_limits<std::uint64_t>::max();
  const double values[7] = {1.0 / 3, -2.0 / 7, 1e-300, -1e300, M_PI, std::nextafter(1.0, 2.0), 0.1};
  for (int i = 0; i < 7; ++i) {
    js.q[i] = values[i];
    js.q_dot[i] = -values[i] * 3;
    js.tau_measured[i] = values[6 - i];
    js.status[i] = 1u << (i * 4);
  }
  js.driver_state = 4000000000u;
  const auto header = split(csv_header<msg::JointState>());
  const auto row = row_of(js);
  ASSERT_EQ(row.size(), header.size());
  EXPECT_EQ(std::stoll(row[0]), js.stamp.time_ns);
  EXPECT_EQ(std::stoull(row[1]), js.stamp.cycle);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(header[2 + i], column("q", i));
    EXPECT_EQ(std::stod(row[2 + i]), js.q[i]);
    EXPECT_EQ(header[9 + i], column("q_dot", i));
    EXPECT_EQ(std::stod(row[9 + i]), js.q_dot[i]);
    EXPECT_EQ(std::stod(row[16 + i]), js.tau_measured[i]);
    EXPECT_EQ(std::stoul(row[23 + i]), js.status[i]);
  }
  EXPECT_EQ(std::stoul(row[30]), js.driver_state);
}

TEST(RecorderCsv, TextFieldsCannotBreakTheRow) {
  msg::ControllerStatus s{};
  copy_bounded(s.law, "null,space\"law\nx");
  s.mode = 2;
  s.repulsion = -0.5;
  const auto row = row_of(s);
  ASSERT_EQ(row.size(), split(csv_header<msg::ControllerStatus>()).size());
  EXPECT_EQ(row[2], "2");  // octet written as a number, not a character
  EXPECT_EQ(row[3], "null_space_law_x");
  EXPECT_EQ(std::stod(row[4]), -0.5);
  msg::Health h{};  // empty text: an empty cell, columns unchanged
  EXPECT_EQ(row_of(h).size(), 11u);
  msg::SimTruth t{};
  t.in_contact = true;
  EXPECT_EQ(row_of(t).back(), "1");
}

}  // namespace

namespace {

msg::ControllerStatus status_with(std::initializer_list<std::pair<const char*, double>> values) {
  msg::ControllerStatus s{};
  for (const auto& [name, value] : values) {
    copy_bounded(s.diagnostics[s.diagnostic_count].name, name);
    s.diagnostics[s.diagnostic_count++].value = value;
  }
  return s;
}

TEST(RecorderCsv, StatusDiagnosticsAreColumnsNamedByTheFirstSample) {
  const msg::ControllerStatus s = status_with({{"psi", 0.25}, {"x_N", -1e-3}, {"Q", 7.5}});
  const auto header = split(csv_header(s));
  ASSERT_EQ(header.size(), 2u + 7u + 3u);
  EXPECT_EQ(header[9], "psi");
  EXPECT_EQ(header[10], "x_N");
  EXPECT_EQ(header[11], "Q");
  const auto row = row_of(s);
  ASSERT_EQ(row.size(), header.size());
  EXPECT_EQ(std::stod(row[9]), 0.25);
  EXPECT_EQ(std::stod(row[11]), 7.5);
}

TEST(RecorderCsv, AStatusWithOtherDiagnosticsIsBroughtToTheFilesColumns) {
  const msg::ControllerStatus layout = status_with({{"psi", 0.0}, {"x_N", 0.0}, {"Q", 0.0}});
  // Another order, one of the file's names missing, one it does not have.
  msg::ControllerStatus m = status_with({{"Q", 3.0}, {"extra", 9.0}, {"psi", -0.5}});
  align_diagnostics(layout, m);
  ASSERT_EQ(m.diagnostic_count, 3u);
  EXPECT_STREQ(m.diagnostics[0].name, "psi");
  EXPECT_EQ(m.diagnostics[0].value, -0.5);
  EXPECT_STREQ(m.diagnostics[1].name, "x_N");
  EXPECT_TRUE(std::isnan(m.diagnostics[1].value));
  EXPECT_STREQ(m.diagnostics[2].name, "Q");
  EXPECT_EQ(m.diagnostics[2].value, 3.0);
  EXPECT_EQ(split(csv_header(m)), split(csv_header(layout)));
  // The same slots: nothing moves.
  msg::ControllerStatus same = status_with({{"psi", 1.0}, {"x_N", 2.0}, {"Q", 3.0}});
  align_diagnostics(layout, same);
  EXPECT_EQ(same.diagnostics[1].value, 2.0);
}

}  // namespace
