// The tests' own URDF -> KDL::Chain converter (urdfdom in, KDL out; no kdl_parser), so KDL can
// serve as an independent oracle for the arm library.
#pragma once

#include <string>

#include <kdl/chain.hpp>

namespace selfmotion::arm::testing {

// The chain from the URDF's root link to `tip_link`, every joint on the way (fixed ones too)
// as a segment carrying its child link's inertial.
KDL::Chain kdl_chain_from_urdf_file(const std::string& path, const std::string& tip_link);
KDL::Chain kdl_chain_from_urdf_string(const std::string& xml, const std::string& tip_link);

// The number of the chain's segments up to and including the one of `link` (for a forward
// kinematics solver's segment argument); 0 when no segment has that name.
inline int kdl_segments_to(const KDL::Chain& chain, const std::string& link) {
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
    if (chain.getSegment(i).getName() == link) return static_cast<int>(i) + 1;
  }
  return 0;
}

}  // namespace selfmotion::arm::testing
