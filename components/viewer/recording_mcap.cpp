// A recording from the recorder's recording.mcap (mcap: true) instead of its CSV files: the
// /selfmotion/PORT channels (Cyclone's CDR of the selfmotion messages) of the ports the viewer
// replays. Used by load_recording when a folder has no joint_state.csv.
#include <stdexcept>

#include "selfmotion/recording/cyclone_cdr.hpp"
#include "selfmotion/recording/mcap_reader.hpp"
#include "recording.hpp"

namespace selfmotion::viewer {

namespace {

template <class T>
void take(std::vector<T>& out, const std::string& path, const std::string& topic, std::span<const std::uint8_t> data) {
  T sample{};
  if (!recording::cyclone_from_cdr(data, *MessageTraits<T>::type().descriptor, &sample)) {
    throw std::runtime_error(path + ": a message on " + topic + " is not a " + MessageTraits<T>::type().name);
  }
  out.push_back(sample);
}

}  // namespace

Recording load_mcap_recording(const std::string& path) {
  Recording r;
  recording::read_mcap_messages(path, [&](const std::string& topic, std::uint64_t, std::span<const std::uint8_t> data) {
    if (topic == "/selfmotion/joint_state") take(r.joint_state, path, topic, data);
    else if (topic == "/selfmotion/distance") take(r.distance, path, topic, data);
    else if (topic == "/selfmotion/status") take(r.status, path, topic, data);
    else if (topic == "/selfmotion/reference") take(r.reference, path, topic, data);
  });
  if (r.joint_state.empty()) throw std::runtime_error(path + ": expected messages on /selfmotion/joint_state, got none");
  return r;
}

}  // namespace selfmotion::viewer
