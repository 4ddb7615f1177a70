// URDF -> ChainDescription with urdfdom: the serial chain of moving joints, fixed joints folded
// into the body they hang from, inertials merged per body. Visuals and collisions are ignored.
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <urdf_parser/urdf_parser.h>

#include "selfmotion/arm/model.hpp"

namespace selfmotion::arm {
namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

bool is_moving(const urdf::Joint& joint) { return joint.type != urdf::Joint::FIXED; }

// Mass, first moment and inertia about the body origin, so links can be summed in any order.
struct InertiaSum {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_O = Eigen::Matrix3d::Zero();

  void add(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c) {
    mass += m;
    first_moment += m * c;
    I_O += I_c + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }

  BodyInertia about_centre() const {
    BodyInertia b;
    b.mass = mass;
    if (mass > 0.0) b.p_LC = first_moment / mass;
    const Eigen::Vector3d& c = b.p_LC;
    b.I_C = I_O - mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    return b;
  }
};

// A moving joint and the pose, in its parent body's frame, of the link it hangs from.
struct NextJoint {
  const urdf::Joint* joint = nullptr;
  Eigen::Isometry3d X_L_parent = Eigen::Isometry3d::Identity();
};

class ChainBuilder {
 public:
  ChainBuilder(std::string where, const urdf::ModelInterface& urdf) : where_(std::move(where)), urdf_(urdf) {}

  ChainDescription build(const LoadOptions& options) {
    const urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) fail("expected a root link, got none");
    check_joint_types(*root);

    d_.name = urdf_.getName();
    d_.gravity_B = options.gravity_B;
    d_.srs_tolerance = options.srs_tolerance;
    sums_.emplace_back();
    NextJoint next = attach(*root, 0, Eigen::Isometry3d::Identity());
    const urdf::Link* last_child = nullptr;
    while (next.joint) {
      last_child = urdf_.getLink(next.joint->child_link_name).get();
      next = add_moving_joint(next, *last_child);
    }
    if (d_.joints.empty()) fail("expected a chain of revolute joints, got none");
    for (const InertiaSum& s : sums_) d_.bodies.push_back(s.about_centre());

    d_.tip_frame = options.tip_frame.empty() ? default_tip(*last_child) : options.tip_frame;
    check_tip(d_.tip_frame);
    return std::move(d_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ModelError(where_ + ": " + what); }

  void check_joint_types(const urdf::Link& link) const {
    for (const urdf::JointSharedPtr& j : link.child_joints) {
      const bool supported = j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS ||
                             j->type == urdf::Joint::FIXED;
      if (!supported)
        fail("joint '" + j->name + "': expected revolute, continuous or fixed, got " + type_name(j->type));
      if (j->mimic)
        fail("joint '" + j->name + "': expected an independent joint, got a mimic of '" +
             j->mimic->joint_name + "'");
    }
    for (const urdf::LinkSharedPtr& child : link.child_links) check_joint_types(*child);
  }

  // Adds `link` and everything fixed to it to `body`; returns the one moving joint that hangs
  // from that rigid group (none at the end of the chain).
  NextJoint attach(const urdf::Link& link, int body, const Eigen::Isometry3d& X_L_link) {
    d_.frames.push_back(FrameInfo{link.name, body, X_L_link});
    if (link.inertial) add_inertial(link, body, X_L_link);
    NextJoint next;
    for (const urdf::JointSharedPtr& j : link.child_joints) {
      const NextJoint found =
          is_moving(*j) ? NextJoint{j.get(), X_L_link}
                        : attach(*urdf_.getLink(j->child_link_name), body,
                                 X_L_link * to_isometry(j->parent_to_joint_origin_transform));
      if (!found.joint) continue;
      if (next.joint)
        fail("link '" + link.name + "': expected a serial chain, got a branch: moving joints '" +
             next.joint->name + "' and '" + found.joint->name + "' both hang from body " +
             std::to_string(body));
      next = found;
    }
    return next;
  }

  NextJoint add_moving_joint(const NextJoint& next, const urdf::Link& child) {
    const urdf::Joint& j = *next.joint;
    const std::string where = "joint '" + j.name + "'";
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!(axis.norm() > 1e-12))
      fail(where + ": expected a non-zero axis, got (" + std::to_string(axis.x()) + " " +
           std::to_string(axis.y()) + " " + std::to_string(axis.z()) + ")");
    if (!child.inertial)
      fail("link '" + child.name + "' (child of " + where + "): expected an <inertial>, got none " +
           "(write mass 0 for a massless link)");

    JointInfo info;
    info.name = j.name;
    info.child_link = child.name;
    info.X_PJ = next.X_L_parent * to_isometry(j.parent_to_joint_origin_transform);
    info.axis_J = axis.normalized();
    const double inf = std::numeric_limits<double>::infinity();
    info.lower = j.type == urdf::Joint::CONTINUOUS ? -inf : (j.limits ? j.limits->lower : 0.0);
    info.upper = j.type == urdf::Joint::CONTINUOUS ? inf : (j.limits ? j.limits->upper : 0.0);
    if (j.limits) {
      info.velocity = j.limits->velocity;
      info.effort = j.limits->effort;
    }
    // urdfdom reads a <limit> without lower= and upper= as [0, 0]: a revolute joint that cannot
    // move, which no arm means. The limits are what the pre-flight and the simulator enforce.
    if (j.type == urdf::Joint::REVOLUTE && !(info.lower < info.upper))
      fail(where + ": expected a revolute joint's <limit> with lower < upper, got [" + number(info.lower) + ", " +
           number(info.upper) + "]" +
           (info.lower == 0.0 && info.upper == 0.0 ? " (a <limit> without lower= and upper= reads as [0, 0])" : ""));
    d_.joints.push_back(info);

    sums_.emplace_back();
    return attach(child, static_cast<int>(d_.joints.size()), Eigen::Isometry3d::Identity());
  }

  void add_inertial(const urdf::Link& link, int body, const Eigen::Isometry3d& X_L_link) {
    const urdf::Inertial& in = *link.inertial;
    const std::string where = "link '" + link.name + "'";
    if (!(in.mass >= 0.0) || !std::isfinite(in.mass))
      fail(where + ": expected a non-negative mass, got " + std::to_string(in.mass));
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues()(0);
    if (!(smallest >= -1e-12 * std::max(1.0, I.norm())))
      fail(where + ": expected a positive semi-definite inertia, got an eigenvalue of " + std::to_string(smallest));
    const Eigen::Isometry3d X_L_inertial = X_L_link * to_isometry(in.origin);
    const Eigen::Matrix3d& R = X_L_inertial.linear();
    sums_[body].add(in.mass, X_L_inertial.translation(), R * I * R.transpose());
  }

  // The leaf after the last moving joint if the links there form a line, else its child link.
  static std::string default_tip(const urdf::Link& last_child) {
    const urdf::Link* link = &last_child;
    while (link->child_links.size() == 1) link = link->child_links.front().get();
    return link->child_links.empty() ? link->name : last_child.name;
  }

  void check_tip(const std::string& tip) const {
    for (const FrameInfo& f : d_.frames)
      if (f.name == tip) return;
    std::string names;
    for (const FrameInfo& f : d_.frames) names += (names.empty() ? "" : ", ") + f.name;
    fail("unknown tip frame '" + tip + "': expected a link of the chain, one of " + names);
  }

  std::string where_;
  const urdf::ModelInterface& urdf_;
  ChainDescription d_;
  std::vector<InertiaSum> sums_;
};

ArmModel load(const std::string& where, const std::string& xml, const LoadOptions& options) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  if (!urdf) throw ModelError(where + ": expected a URDF robot description, got one urdfdom cannot parse");
  return ArmModel(ChainBuilder(where, *urdf).build(options));
}

}  // namespace

ArmModel ArmModel::from_urdf_string(const std::string& xml, const LoadOptions& options) {
  return load("URDF", xml, options);
}

ArmModel ArmModel::from_urdf_file(const std::string& path, const LoadOptions& options) {
  std::ifstream in(path);
  if (!in) throw ModelError(path + ": expected a readable URDF file, got none");
  std::ostringstream xml;
  xml << in.rdbuf();
  return load(path, xml.str(), options);
}

}  // namespace selfmotion::arm
