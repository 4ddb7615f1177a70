#include "kdl_chain.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <urdf_parser/urdf_parser.h>

namespace selfmotion::arm::testing {
namespace {

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

// KDL's RigidBodyInertia takes the rotational inertia about the centre of mass.
KDL::RigidBodyInertia to_kdl(const urdf::InertialSharedPtr& in) {
  if (!in) return KDL::RigidBodyInertia::Zero();
  const KDL::Frame X = to_kdl(in->origin);
  const KDL::RotationalInertia I_local(in->ixx, in->iyy, in->izz, in->ixy, in->ixz, in->iyz);
  const KDL::RigidBodyInertia rotated = X.M * KDL::RigidBodyInertia(0.0, KDL::Vector::Zero(), I_local);
  return KDL::RigidBodyInertia(in->mass, X.p, rotated.getRotationalInertia());
}

KDL::Joint to_kdl(const urdf::Joint& j) {
  const KDL::Frame X = to_kdl(j.parent_to_joint_origin_transform);
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(j.name, X.p, X.M * KDL::Vector(j.axis.x, j.axis.y, j.axis.z), KDL::Joint::RotAxis);
    case urdf::Joint::FIXED:
      return KDL::Joint(j.name, KDL::Joint::Fixed);
    default:
      throw std::runtime_error("kdl converter: unsupported joint " + j.name);
  }
}

}  // namespace

KDL::Chain kdl_chain_from_urdf_string(const std::string& xml, const std::string& tip_link) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw std::runtime_error("kdl converter: cannot parse URDF");
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = model->getLink(tip_link); l && l->parent_joint; l = l->getParent())
    path.insert(path.begin(), l);
  if (path.empty()) throw std::runtime_error("kdl converter: no chain to " + tip_link);
  KDL::Chain chain;
  for (const urdf::LinkConstSharedPtr& link : path) {
    const urdf::Joint& j = *link->parent_joint;
    chain.addSegment(KDL::Segment(link->name, to_kdl(j), to_kdl(j.parent_to_joint_origin_transform),
                                  to_kdl(link->inertial)));
  }
  return chain;
}

KDL::Chain kdl_chain_from_urdf_file(const std::string& path, const std::string& tip_link) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("kdl converter: cannot read " + path);
  std::ostringstream xml;
  xml << in.rdbuf();
  return kdl_chain_from_urdf_string(xml.str(), tip_link);
}

}  // namespace selfmotion::arm::testing
