// Lets GoogleTest print PPSeCo enums by name in failure messages.
#pragma once

#include <ostream>

#include "selfmotion/ppseco/codec.hpp"
#include "selfmotion/ppseco/transport.hpp"

namespace selfmotion::ppseco {

inline void PrintTo(FrameStatus status, std::ostream* out) { *out << to_string(status); }
inline void PrintTo(TransportStatus status, std::ostream* out) { *out << to_string(status); }

}  // namespace selfmotion::ppseco
