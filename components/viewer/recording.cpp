#include "recording.hpp"

#include <filesystem>
#include <stdexcept>

#include "selfmotion/recording/csv_reader.hpp"

namespace selfmotion::viewer {

Recording load_recording(const std::string& dir) {
  using recording::read_csv_file;
  const std::filesystem::path d(dir);
  if (!std::filesystem::is_directory(d)) throw std::runtime_error("'" + dir + "': expected a recorder folder, got no folder");
  Recording r;
  if (!std::filesystem::exists(d / "joint_state.csv") && std::filesystem::exists(d / "recording.mcap")) {
    return load_mcap_recording((d / "recording.mcap").string());
  }
  if (!std::filesystem::exists(d / "joint_state.csv")) {
    throw std::runtime_error("'" + dir + "': expected joint_state.csv or recording.mcap (a recorder folder), got neither");
  }
  r.joint_state = read_csv_file<msg::JointState>((d / "joint_state.csv").string());
  if (r.joint_state.empty()) throw std::runtime_error((d / "joint_state.csv").string() + ": expected rows, got only the header");
  if (std::filesystem::exists(d / "distance.csv")) {
    r.distance = read_csv_file<msg::DistanceReport>((d / "distance.csv").string());
  }
  if (std::filesystem::exists(d / "status.csv")) r.status = read_csv_file<msg::ControllerStatus>((d / "status.csv").string());
  if (std::filesystem::exists(d / "reference.csv")) {
    r.reference = read_csv_file<msg::CartesianReference>((d / "reference.csv").string());
  }
  return r;
}

std::int64_t Recording::t_begin_ns() const { return joint_state.front().stamp.time_ns; }
std::int64_t Recording::t_end_ns() const { return joint_state.back().stamp.time_ns; }

}  // namespace selfmotion::viewer
