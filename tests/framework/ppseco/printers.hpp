// Lets GoogleTest print PPSeCo enums by name in failure messages.
#pragma once

#include <ostream>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/driver_state_machine.hpp"
#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::ppseco {

inline void PrintTo(FrameStatus status, std::ostream* out) {
  *out << to_string(status);
}
inline void PrintTo(TransportStatus status, std::ostream* out) {
  *out << to_string(status);
}
inline void PrintTo(DriverState state, std::ostream* out) {
  *out << to_string(state);
}
inline void PrintTo(DriverAction action, std::ostream* out) {
  *out << to_string(action);
}
inline void PrintTo(DriverFault fault, std::ostream* out) {
  *out << to_string(fault);
}

}  // namespace selfmotion::ppseco
