// CDR (XCDR1, little endian, "plain CDR") written and read by hand, for the ROS messages of the
// recorder's MCAP file and the viewer's Foxglove endpoint (sensor_msgs/msg/JointState from our
// JointState, tf2_msgs/msg/TFMessage; geometry_msgs/msg/PoseStamped read from a client:
// schema encoding ros2msg).
// The selfmotion messages are serialised by Cyclone itself (cyclone_cdr.hpp).
// Layout: the 4-byte encapsulation header 00 01 00 00 (CDR_LE), then every primitive aligned to
// its size (at most 8) counted from the end of the header; strings as uint32 length including
// the NUL, the bytes, the NUL; sequences as uint32 count, then the elements.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "selfmotion/runtime/messages.hpp"
#include <type_traits>

namespace selfmotion::recording {

class CdrWriter {
 public:
  explicit CdrWriter(std::vector<std::uint8_t>& out) : b_(out) {
    b_.resize(4);  // (not insert of a list: GCC 12 warns falsely on it, -Warray-bounds)
    b_[0] = 0x00;  // encapsulation CDR_LE
    b_[1] = 0x01;
    b_[2] = 0x00;
    b_[3] = 0x00;
  }
  template <class T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    align(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // the host is little endian (x86-64, aarch64)
    b_.insert(b_.end(), raw, raw + sizeof(T));
  }
  template <class T, std::size_t N>
  void array(const T (&a)[N]) {
    for (const T& v : a) put(v);
  }
  template <class T, std::size_t N>
  void sequence(const T (&a)[N]) {
    put<std::uint32_t>(N);
    array(a);
  }
  void string(std::string_view s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  // A bounded IDL string held in a char array (NUL-terminated or full).
  template <std::size_t N>
  void bounded(const char (&s)[N]) {
    string(std::string_view(s, strnlen(s, N)));
  }

 private:
  void align(std::size_t n) {
    while ((b_.size() - 4) % n != 0) b_.push_back(0);
  }
  std::vector<std::uint8_t>& b_;
};

// builtin_interfaces/Time of a stamp in nanoseconds (sec rounded down, nanosec in [0, 1e9)).
inline void put_ros_time(CdrWriter& w, std::int64_t time_ns) {
  std::int64_t sec = time_ns / 1'000'000'000, nsec = time_ns % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    --sec;
  }
  w.put<std::int32_t>(static_cast<std::int32_t>(sec));
  w.put<std::uint32_t>(static_cast<std::uint32_t>(nsec));
}

// sensor_msgs/msg/JointState: header {stamp from the sample, frame_id ""}, the joint names,
// position q, velocity q_dot, effort tau_measured.
inline void encode_ros_joint_state(std::vector<std::uint8_t>& out, const msg::JointState& m,
                                   const std::vector<std::string>& names) {
  CdrWriter w(out);
  put_ros_time(w, m.stamp.time_ns);
  w.string("");
  w.put<std::uint32_t>(static_cast<std::uint32_t>(names.size()));
  for (const std::string& n : names) w.string(n);
  w.sequence(m.q);
  w.sequence(m.q_dot);
  w.sequence(m.tau_measured);
}

// The ROS 2 message definition of sensor_msgs/msg/JointState with its dependencies, concatenated
// the way rosbag2 writes ros2msg schemas.
inline constexpr const char* kRosJointStateDefinition =
    "std_msgs/Header header\n"
    "string[] name\n"
    "float64[] position\n"
    "float64[] velocity\n"
    "float64[] effort\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n";

// geometry_msgs/msg/TransformStamped: header {stamp, frame_id = parent}, child_frame_id,
// transform {translation x y z, rotation x y z w}.
inline void put_transform_stamped(CdrWriter& w, std::int64_t time_ns, std::string_view parent, std::string_view child,
                                  const double (&p)[3], const double (&quat_xyzw)[4]) {
  put_ros_time(w, time_ns);
  w.string(parent);
  w.string(child);
  w.array(p);
  w.array(quat_xyzw);
}

inline constexpr const char* kRosTfMessageDefinition =
    "geometry_msgs/TransformStamped[] transforms\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/TransformStamped\n"
    "std_msgs/Header header\n"
    "string child_frame_id\n"
    "geometry_msgs/Transform transform\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Transform\n"
    "geometry_msgs/Vector3 translation\n"
    "geometry_msgs/Quaternion rotation\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x 0\n"
    "float64 y 0\n"
    "float64 z 0\n"
    "float64 w 1\n";

// Reads what CdrWriter writes, from bytes that may come from anywhere (a socket): every read is
// bounds-checked; the first failure sticks and says where (error()), later reads return zeros.
class CdrReader {
 public:
  CdrReader(const std::uint8_t* data, std::size_t size) : d_(data), n_(size) {
    if (n_ < 4) fail("shorter than the 4-byte encapsulation header");
    else if (d_[0] != 0x00 || d_[1] != 0x01) fail("expected little-endian plain CDR (encapsulation 00 01), got " + hex2(d_[0], d_[1]));
    pos_ = 4;
  }
  template <class T>
  T get() {
    static_assert(std::is_arithmetic_v<T>);
    T v{};
    const std::size_t at = aligned(sizeof(T));
    if (!error_.empty()) return v;
    if (at + sizeof(T) > n_) {
      fail("ends at byte " + std::to_string(n_) + ", wanted " + std::to_string(sizeof(T)) + " more at byte " + std::to_string(at));
      return v;
    }
    std::memcpy(&v, d_ + at, sizeof(T));
    pos_ = at + sizeof(T);
    return v;
  }
  std::string string() {
    const auto len = get<std::uint32_t>();  // with the NUL
    if (!error_.empty()) return {};
    if (len == 0 || len > n_ - pos_) {
      fail("string of length " + std::to_string(len) + " at byte " + std::to_string(pos_) + " does not fit in " +
           std::to_string(n_) + " bytes");
      return {};
    }
    std::string s(reinterpret_cast<const char*>(d_ + pos_), len - 1);
    pos_ += len;
    return s;
  }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  std::size_t aligned(std::size_t n) const { return 4 + (pos_ - 4 + n - 1) / n * n; }
  void fail(std::string why) {
    if (error_.empty()) error_ = std::move(why);
  }
  static std::string hex2(std::uint8_t a, std::uint8_t b) {
    const char* h = "0123456789abcdef";
    return {h[a >> 4], h[a & 15], ' ', h[b >> 4], h[b & 15]};
  }
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t pos_ = 0;
  std::string error_;
};

// geometry_msgs/msg/PoseStamped as read: header {stamp, frame_id}, position, orientation.
struct RosPoseStamped {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  double position[3] = {0, 0, 0};
  double orientation_xyzw[4] = {0, 0, 0, 1};
};

// Decodes a CDR geometry_msgs/msg/PoseStamped into out; returns "" or why it is malformed.
inline std::string decode_ros_pose_stamped(const std::uint8_t* data, std::size_t size, RosPoseStamped& out) {
  CdrReader r(data, size);
  out.sec = r.get<std::int32_t>();
  out.nanosec = r.get<std::uint32_t>();
  out.frame_id = r.string();
  for (double& v : out.position) v = r.get<double>();
  for (double& v : out.orientation_xyzw) v = r.get<double>();
  return r.error();
}

inline void encode_ros_pose_stamped(std::vector<std::uint8_t>& out, const RosPoseStamped& m) {
  CdrWriter w(out);
  w.put(m.sec);
  w.put(m.nanosec);
  w.string(m.frame_id);
  w.array(m.position);
  w.array(m.orientation_xyzw);
}

inline constexpr const char* kRosPoseStampedDefinition =
    "std_msgs/Header header\n"
    "geometry_msgs/Pose pose\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Pose\n"
    "geometry_msgs/Point position\n"
    "geometry_msgs/Quaternion orientation\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Point\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x 0\n"
    "float64 y 0\n"
    "float64 z 0\n"
    "float64 w 1\n";

}  // namespace selfmotion::recording
