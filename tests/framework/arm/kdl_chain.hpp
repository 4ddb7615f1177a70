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

}  // namespace selfmotion::arm::testing
