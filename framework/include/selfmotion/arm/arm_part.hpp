// The vocabulary of distance witnesses that the geometry library produces (geometry::Witness)
// and the control laws consume (control::WitnessPair): which part of the arm a witness lies on,
// and how many witnesses one report carries. Defined once here, in the arm library that both
// link, so that neither depends on the other; geometry:: and control:: name these by alias.
// The values are the message types' (selfmotion_msgs.idl: the kArmPart* constants and the
// 8 witnesses of a DistanceReport); the components that copy between them check it.
// Header-only, standard library only.
#pragma once

#include <cstdint>

namespace selfmotion::arm {

enum class ArmPart : std::uint8_t { kUpperArm = 0, kForearm = 1, kArmPlane = 2, kWrist = 3, kOther = 4 };

// Witnesses in one distance report: one per distinct obstacle, nearest first.
inline constexpr int kMaxWitnesses = 8;

}  // namespace selfmotion::arm
