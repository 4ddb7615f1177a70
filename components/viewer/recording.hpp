// Recording: a recorder run folder (docs/components/recorder.md) read back into the samples it
// holds, for replay. Each file is read with the framework's recording format
// (selfmotion/recording/csv_reader.hpp: the recorder's own column visitor run backwards), so a
// file is read in exactly the order it was written; a header that is not the recorder's header
// for that type is refused.
//
// Files read: joint_state.csv (required), distance.csv, status.csv, reference.csv (optional);
// or, in a folder without joint_state.csv, recording.mcap (the same ports, recording_mcap.cpp).
// The map is not recorded: a replay has no voxels.
//
// Not real-time: loading allocates and throws std::runtime_error with file:line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::viewer {

struct Recording {
  std::vector<msg::JointState> joint_state;
  std::vector<msg::DistanceReport> distance;
  std::vector<msg::ControllerStatus> status;
  std::vector<msg::CartesianReference> reference;

  std::int64_t t_begin_ns() const;
  std::int64_t t_end_ns() const;
};

Recording load_recording(const std::string& dir);
// The same from the recorder's recording.mcap (its /selfmotion/ channels); load_recording reads
// it when the folder has no joint_state.csv.
Recording load_mcap_recording(const std::string& path);

// Index of the last sample stamped at or before t_ns; -1 when there is none.
template <class T>
long last_at(const std::vector<T>& samples, std::int64_t t_ns) {
  long lo = 0, hi = static_cast<long>(samples.size());
  while (lo < hi) {
    const long mid = (lo + hi) / 2;
    if (samples[static_cast<std::size_t>(mid)].stamp.time_ns <= t_ns) lo = mid + 1;
    else hi = mid;
  }
  return lo - 1;
}

}  // namespace selfmotion::viewer
