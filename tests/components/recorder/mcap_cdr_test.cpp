// The MCAP file's CDR: sensor_msgs/msg/JointState against bytes computed by hand; Cyclone's CDR
// of every selfmotion type the recorder takes against an independent field-by-field encoder of
// selfmotion_msgs.idl (so the omgidl channels say what their schema says); and the MCAP
// writer's framing (magic, record lengths, summary offsets, footer); the reader of
// geometry_msgs/msg/PoseStamped (the viewer's Foxglove goals) against bytes computed by hand, and
// its refusal of malformed bytes.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "selfmotion/recording/cdr.hpp"
#include "selfmotion/recording/cyclone_cdr.hpp"
#include "selfmotion/recording/mcap_writer.hpp"

namespace selfmotion::recording {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::string hex(const Bytes& b) {
  std::string s;
  char buf[4];
  for (std::size_t i = 0; i < b.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%02x", b[i]);
    s += buf;
    s += (i % 16 == 15) ? '\n' : ' ';
  }
  return s;
}

TEST(McapCdr, JointStateMatchesHandComputedBytes) {
  msg::JointState m{};
  m.stamp.time_ns = 1'500'000'002;  // sec 1, nanosec 500000002 = 0x1dcd6502
  m.stamp.cycle = 1500;
  m.q[0] = 1.0;           // 3f f0 00 .. 00
  m.q[1] = -2.0;          // c0 00 00 .. 00
  m.q_dot[6] = 0.5;       // 3f e0 00 .. 00
  m.tau_measured[3] = 4;  // 40 10 00 .. 00
  const std::vector<std::string> names = {"a", "bb", "ccc", "d", "e", "f", "g"};
  Bytes out;
  encode_ros_joint_state(out, m, names);

  const Bytes zero8(8, 0x00);
  Bytes want = {
      0x00, 0x01, 0x00, 0x00,                          // encapsulation: CDR_LE
      0x01, 0x00, 0x00, 0x00,                          //  0 stamp.sec = 1
      0x02, 0x65, 0xcd, 0x1d,                          //  4 stamp.nanosec = 500000002
      0x01, 0x00, 0x00, 0x00, 0x00,                    //  8 frame_id "": length 1, NUL
      0x00, 0x00, 0x00,                                // 13 pad to 16
      0x07, 0x00, 0x00, 0x00,                          // 16 name: 7 strings
      0x02, 0x00, 0x00, 0x00, 'a', 0x00, 0x00, 0x00,   // 20 "a" (2 with NUL), pad
      0x03, 0x00, 0x00, 0x00, 'b', 'b', 0x00, 0x00,    // 28 "bb", pad
      0x04, 0x00, 0x00, 0x00, 'c', 'c', 'c', 0x00,     // 36 "ccc"
      0x02, 0x00, 0x00, 0x00, 'd', 0x00, 0x00, 0x00,   // 44 "d", pad
      0x02, 0x00, 0x00, 0x00, 'e', 0x00, 0x00, 0x00,   // 52
      0x02, 0x00, 0x00, 0x00, 'f', 0x00, 0x00, 0x00,   // 60
      0x02, 0x00, 0x00, 0x00, 'g', 0x00,               // 68 "g" ends at 74
      0x00, 0x00,                                      // 74 pad to 76
      0x07, 0x00, 0x00, 0x00,                          // 76 position: 7 doubles from 80
  };
  auto doubles = [&](std::initializer_list<Bytes> v) {
    for (const Bytes& d : v) want.insert(want.end(), d.begin(), d.end());
  };
  const Bytes one = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f}, minus_two = {0, 0, 0, 0, 0, 0, 0x00, 0xc0},
              half = {0, 0, 0, 0, 0, 0, 0xe0, 0x3f}, four = {0, 0, 0, 0, 0, 0, 0x10, 0x40};
  doubles({one, minus_two, zero8, zero8, zero8, zero8, zero8});  // 80..136
  want.insert(want.end(), {0x07, 0x00, 0x00, 0x00});            // 136 velocity: 7
  want.insert(want.end(), {0x00, 0x00, 0x00, 0x00});            // 140 pad to 144
  doubles({zero8, zero8, zero8, zero8, zero8, zero8, half});     // 144..200
  want.insert(want.end(), {0x07, 0x00, 0x00, 0x00});            // 200 effort: 7
  want.insert(want.end(), {0x00, 0x00, 0x00, 0x00});            // 204 pad to 208
  doubles({zero8, zero8, zero8, four, zero8, zero8, zero8});     // 208..264
  ASSERT_EQ(want.size(), 4u + 264u);
  EXPECT_EQ(hex(out), hex(want));
}

TEST(McapCdr, NegativeStampsRoundTheSecondsDown) {
  msg::JointState m{};
  m.stamp.time_ns = -1;  // sec -1, nanosec 999999999
  Bytes out;
  encode_ros_joint_state(out, m, {});
  ASSERT_GE(out.size(), 12u);
  std::int32_t sec;
  std::uint32_t nsec;
  std::memcpy(&sec, out.data() + 4, 4);
  std::memcpy(&nsec, out.data() + 8, 4);
  EXPECT_EQ(sec, -1);
  EXPECT_EQ(nsec, 999'999'999u);
}

// An independent encoder of selfmotion_msgs.idl, field by field in IDL order.
inline void put_stamp(CdrWriter& w, const msg::Stamp& s) {
  w.put(s.time_ns);
  w.put(s.cycle);
}

inline void encode(CdrWriter& w, const msg::JointState& m) {
  put_stamp(w, m.stamp);
  w.array(m.q);
  w.array(m.q_dot);
  w.array(m.tau_measured);
  w.array(m.status);
  w.put(m.driver_state);
}
inline void encode(CdrWriter& w, const msg::JointCommand& m) {
  put_stamp(w, m.stamp);
  w.put(m.state_cycle);
  w.put(m.mode);
  w.array(m.tau);
  w.array(m.q);
}
inline void encode(CdrWriter& w, const msg::CartesianReference& m) {
  put_stamp(w, m.stamp);
  w.array(m.p_B);
  w.array(m.quat_B);
  w.array(m.v_B);
  w.array(m.w_B);
  w.array(m.a_B);
  w.array(m.alpha_B);
  w.put(m.progress);
  w.put(m.phase);
}
inline void encode(CdrWriter& w, const msg::DistanceReport& m) {
  put_stamp(w, m.stamp);
  w.put(m.state_cycle);
  w.put(m.map_stamp_ns);
  w.put(m.min_distance);
  w.put(m.count);
  for (const msg::Witness& x : m.witnesses) {
    w.array(x.p_B_arm);
    w.array(x.p_B_obstacle);
    w.put(x.distance);
    w.put(x.arm_part);
    w.put(x.obstacle_id);
  }
}
inline void encode(CdrWriter& w, const msg::ControllerStatus& m) {
  put_stamp(w, m.stamp);
  w.put(m.mode);
  w.bounded(m.law);
  w.put(m.repulsion);
  w.put(m.d_min);
  w.put(m.ee_position_error);
  w.put(m.ee_orientation_error);
  w.put(m.errors);
  w.put(m.diagnostic_count);
  for (const msg::Diagnostic& d : m.diagnostics) {
    w.bounded(d.name);
    w.put(d.value);
  }
}
inline void encode(CdrWriter& w, const msg::SimTruth& m) {
  put_stamp(w, m.stamp);
  w.put(m.min_distance);
  w.put(m.count);
  w.array(m.obstacle_distance);
  w.put<std::uint8_t>(m.in_contact ? 1 : 0);  // IDL boolean: one octet
}
inline void encode(CdrWriter& w, const msg::Health& m) {
  put_stamp(w, m.stamp);
  w.bounded(m.node);
  w.put(m.state);
  w.put(m.steps);
  w.put(m.deadline_misses);
  w.put(m.dropped);
  w.put(m.rejected);
  w.put(m.crc_errors);
  w.put(m.timeouts);
  w.put(m.step_time_p99_s);
}

template <class T>
void encode_selfmotion(std::vector<std::uint8_t>& out, const T& m) {
  CdrWriter w(out);
  encode(w, m);
}

// The omgidl schema name of each type.
template <class T> constexpr const char* kIdlName = nullptr;
template <> inline constexpr const char* kIdlName<msg::JointState> = "selfmotion::msgs::JointState";
template <> inline constexpr const char* kIdlName<msg::JointCommand> = "selfmotion::msgs::JointCommand";
template <> inline constexpr const char* kIdlName<msg::CartesianReference> = "selfmotion::msgs::CartesianReference";
template <> inline constexpr const char* kIdlName<msg::DistanceReport> = "selfmotion::msgs::DistanceReport";
template <> inline constexpr const char* kIdlName<msg::ControllerStatus> = "selfmotion::msgs::ControllerStatus";
template <> inline constexpr const char* kIdlName<msg::SimTruth> = "selfmotion::msgs::SimTruth";
template <> inline constexpr const char* kIdlName<msg::Health> = "selfmotion::msgs::Health";

// Fills every byte-sized field with a distinct value (so a field out of place shows).
template <class T>
T patterned() {
  T m{};
  auto* p = reinterpret_cast<unsigned char*>(&m);
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<unsigned char>(i * 37 + 11);
  return m;
}

template <class T>
void expect_cyclone_matches(T m) {
  Bytes ours, cyclone;
  encode_selfmotion(ours, m);
  cyclone_cdr(cyclone, *MessageTraits<T>::type().descriptor, &m);
  EXPECT_EQ(hex(cyclone), hex(ours)) << MessageTraits<T>::type().name;
}

// PoseStamped {sec 7, nanosec 9, frame_id "base", position (1, -2, 0.5), orientation (0, 0, 0, 1)}:
// the string ends at byte 17 after the header, the doubles start aligned at 24.
Bytes pose_stamped_bytes() {
  Bytes b = {0x00, 0x01, 0x00, 0x00, 7, 0, 0, 0, 9, 0, 0, 0, 5, 0, 0, 0, 'b', 'a', 's', 'e', 0};
  b.resize(4 + 24, 0);
  for (double v : {1.0, -2.0, 0.5, 0.0, 0.0, 0.0, 1.0}) {
    std::uint8_t raw[8];
    std::memcpy(raw, &v, 8);
    b.insert(b.end(), raw, raw + 8);
  }
  return b;
}

TEST(RosCdrReader, PoseStampedMatchesHandComputedBytes) {
  const Bytes b = pose_stamped_bytes();
  ASSERT_EQ(b.size(), 84u);
  RosPoseStamped m;
  ASSERT_EQ(decode_ros_pose_stamped(b.data(), b.size(), m), "");
  EXPECT_EQ(m.sec, 7);
  EXPECT_EQ(m.nanosec, 9u);
  EXPECT_EQ(m.frame_id, "base");
  EXPECT_EQ(m.position[0], 1.0);
  EXPECT_EQ(m.position[1], -2.0);
  EXPECT_EQ(m.position[2], 0.5);
  EXPECT_EQ(m.orientation_xyzw[3], 1.0);
  Bytes written;
  encode_ros_pose_stamped(written, m);
  EXPECT_EQ(hex(written), hex(b));
}

TEST(RosCdrReader, RefusesMalformedBytesAndSaysWhere) {
  const Bytes good = pose_stamped_bytes();
  RosPoseStamped m;
  for (std::size_t n = 0; n < good.size(); ++n) {
    EXPECT_NE(decode_ros_pose_stamped(good.data(), n, m), "") << "truncated to " << n << " bytes";
  }
  Bytes big_endian = good;
  big_endian[1] = 0x00;
  EXPECT_NE(decode_ros_pose_stamped(big_endian.data(), big_endian.size(), m).find("00 01"), std::string::npos);
  Bytes long_string = good;
  long_string[12] = 0xff;  // frame_id length 255: past the end
  EXPECT_NE(decode_ros_pose_stamped(long_string.data(), long_string.size(), m).find("does not fit"), std::string::npos);
  Bytes no_nul_length = good;
  no_nul_length[12] = 0;  // length 0: not even the NUL
  EXPECT_NE(decode_ros_pose_stamped(no_nul_length.data(), no_nul_length.size(), m), "");
}

TEST(McapCdr, CycloneWritesEverySelfmotionTypeAsItsIdlSays) {
  // Valid values where the C type constrains them: booleans 0/1, strings terminated.
  auto js = patterned<msg::JointState>();
  expect_cyclone_matches(js);
  expect_cyclone_matches(patterned<msg::JointCommand>());
  expect_cyclone_matches(patterned<msg::CartesianReference>());
  expect_cyclone_matches(patterned<msg::DistanceReport>());
  auto status = patterned<msg::ControllerStatus>();
  copy_bounded(status.law, "nullspace_avoidance");
  const char* names[] = {"psi", "x_N", "f_N", "Q", "", "a", "ab", "exactly_15_char"};
  for (std::size_t k = 0; k < 8; ++k) copy_bounded(status.diagnostics[k].name, names[k]);
  expect_cyclone_matches(status);
  auto truth = patterned<msg::SimTruth>();
  truth.in_contact = true;
  expect_cyclone_matches(truth);
  auto health = patterned<msg::Health>();
  copy_bounded(health.node, "");
  expect_cyclone_matches(health);
  copy_bounded(health.node, "a_node_name_of_exactly_31_chars");
  expect_cyclone_matches(health);
}

template <class T>
T le(const Bytes& b, std::size_t at) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(b.at(at + i)) << (8 * i));
  return v;
}

TEST(McapWriter, FramesRecordsAndPointsTheFooterAtTheSummary) {
  const std::string path = (std::filesystem::temp_directory_path() / "mcap_writer_test.mcap").string();
  McapWriter w;
  ASSERT_EQ(w.open(path), "");
  const std::uint16_t s = w.add_schema("x", "jsonschema", "{}");
  const std::uint16_t c = w.add_channel(s, "/x", "json");
  EXPECT_EQ(s, 1);
  EXPECT_EQ(c, 1);
  const std::uint8_t data[] = {'{', '}'};
  w.write_message(c, 5, 5, data, sizeof(data));
  w.write_message(c, 7, 7, data, sizeof(data));
  EXPECT_EQ(w.message_count(c), 2u);
  ASSERT_EQ(w.close(), "");

  std::ifstream in(path, std::ios::binary);
  const Bytes f((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Bytes magic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  ASSERT_GT(f.size(), 16u + 29u);
  EXPECT_TRUE(std::equal(magic.begin(), magic.end(), f.begin()));
  EXPECT_TRUE(std::equal(magic.begin(), magic.end(), f.end() - 8));
  // Walk the records from the header to the footer: every length lands on the next opcode.
  std::vector<std::uint8_t> ops;
  std::size_t at = 8;
  while (at < f.size() - 8) {
    ops.push_back(f[at]);
    at += 9 + le<std::uint64_t>(f, at + 1);
  }
  EXPECT_EQ(at, f.size() - 8);
  // header, schema, channel, 2 messages, data end, schema, channel, statistics, 3 offsets, footer
  EXPECT_EQ(ops, (std::vector<std::uint8_t>{0x01, 0x03, 0x04, 0x05, 0x05, 0x0f, 0x03, 0x04, 0x0b, 0x0e, 0x0e, 0x0e, 0x02}));
  const std::size_t footer = f.size() - 8 - 29;
  ASSERT_EQ(f[footer], 0x02);
  const std::uint64_t summary_start = le<std::uint64_t>(f, footer + 9);
  const std::uint64_t offsets_start = le<std::uint64_t>(f, footer + 17);
  EXPECT_EQ(f.at(summary_start), 0x03);
  EXPECT_EQ(f.at(offsets_start), 0x0e);
  EXPECT_EQ(f.at(summary_start - 9 - 4), 0x0f);  // DataEnd just before the summary
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace selfmotion::recording
