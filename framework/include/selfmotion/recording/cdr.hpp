// CDR (XCDR1, little endian, "plain CDR") written by hand, for the ROS messages of the
// recorder's MCAP file (sensor_msgs/msg/JointState from our JointState: schema encoding ros2msg).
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

}  // namespace selfmotion::recording
