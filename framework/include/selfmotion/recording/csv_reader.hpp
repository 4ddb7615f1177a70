// Reading the recording format back (csv_format.hpp): one recorder CSV file into the samples it
// holds. Each row is parsed with the recorder's own column visitor run backwards, so a file is
// read in exactly the order it was written and every value comes back as it was recorded
// (shortest round-trip numbers). A header that is not the recorder's header for T is refused.
//
// Not real-time: reading allocates and throws std::runtime_error with file:line.
#pragma once

#include <string>
#include <vector>

#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::recording {

// The samples of the recorder file `path` of message type T, in file order; empty lines are
// skipped. Defined for JointState, JointCommand, CartesianReference, DistanceReport,
// ControllerStatus, SimTruth and Health (the types the recorder writes).
template <class T>
std::vector<T> read_csv_file(const std::string& path);

extern template std::vector<msg::JointState> read_csv_file<msg::JointState>(const std::string&);
extern template std::vector<msg::JointCommand> read_csv_file<msg::JointCommand>(const std::string&);
extern template std::vector<msg::CartesianReference> read_csv_file<msg::CartesianReference>(const std::string&);
extern template std::vector<msg::DistanceReport> read_csv_file<msg::DistanceReport>(const std::string&);
extern template std::vector<msg::ControllerStatus> read_csv_file<msg::ControllerStatus>(const std::string&);
extern template std::vector<msg::SimTruth> read_csv_file<msg::SimTruth>(const std::string&);
extern template std::vector<msg::Health> read_csv_file<msg::Health>(const std::string&);

}  // namespace selfmotion::recording
