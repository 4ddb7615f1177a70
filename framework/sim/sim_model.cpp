// SimModel: URDF -> MuJoCo's own URDF compiler -> MJCF with capsules, obstacles, friction and
// locks -> the simulated world. See sim_model.hpp.
#include "selfmotion/sim/sim_model.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace selfmotion::sim {
namespace {

// MuJoCo refuses massless moving bodies; URDF files have them (link_6 of the HIT arm). The first
// compile bounds masses to this value so it passes; anything at the bound was massless.
constexpr double kBoundMass = 1e-9;
constexpr double kBoundInertia = 1e-12;

std::atomic<long> g_warnings{0};

void count_warning(const char*) { g_warnings.fetch_add(1, std::memory_order_relaxed); }

// The URDF with visual and collision elements discarded and fixed links kept as bodies.
// The size of a model that is posed but never stepped (read for its tree, or a camera's): room
// for one contact, so that its mjData (zeroed in every compile and every mj_makeData) is small.
constexpr const char* kUnsteppedSize = "<size njmax=\"1\" nconmax=\"1\" nstack=\"10000\"/>";

std::string urdf_for_mujoco(const std::string& xml) {
  if (xml.find("<mujoco") != std::string::npos) {
    throw std::runtime_error("the URDF has its own <mujoco> element; the simulator writes that element itself, remove it");
  }
  std::size_t pos = 0;
  for (;;) {
    pos = xml.find('<', pos);
    if (pos == std::string::npos) throw std::runtime_error("the URDF has no <robot> element");
    if (xml.compare(pos, 4, "<!--") == 0) {
      pos = xml.find("-->", pos);
      if (pos == std::string::npos) throw std::runtime_error("the URDF has an unterminated comment");
      continue;
    }
    if (xml.compare(pos, 6, "<robot") == 0 && pos + 6 < xml.size() &&
        (std::isspace(static_cast<unsigned char>(xml[pos + 6])) || xml[pos + 6] == '>')) {
      break;
    }
    ++pos;
  }
  const std::size_t end = xml.find('>', pos);
  if (end == std::string::npos) throw std::runtime_error("the URDF's <robot> tag is not closed");
  std::ostringstream ext;
  ext << "<mujoco><compiler discardvisual=\"true\" fusestatic=\"false\" balanceinertia=\"false\" "
      << "boundmass=\"" << kBoundMass << "\" boundinertia=\"" << kBoundInertia << "\"/>"
      << kUnsteppedSize << "</mujoco>";  // read for its tree only
  std::string out = xml;
  out.insert(end + 1, ext.str());
  return out;
}

struct Pose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Pose operator*(const Pose& o) const { return {p + q * o.p, q * o.q}; }
};

Pose body_pose(const mjModel* m, int b) {
  const mjtNum* p = m->body_pos + 3 * b;
  const mjtNum* q = m->body_quat + 4 * b;
  return {Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized()};
}

struct HingeJoint {
  std::string name;
  Eigen::Vector3d pos, axis;  // in the frame of the body being written
  bool limited = false;
  double lower = 0, upper = 0;
};

HingeJoint joint_of(const mjModel* m, int j) {
  HingeJoint h;
  h.name = mj_id2name(m, mjOBJ_JOINT, j);
  h.pos = Eigen::Vector3d(m->jnt_pos[3 * j], m->jnt_pos[3 * j + 1], m->jnt_pos[3 * j + 2]);
  h.axis = Eigen::Vector3d(m->jnt_axis[3 * j], m->jnt_axis[3 * j + 1], m->jnt_axis[3 * j + 2]);
  h.limited = m->jnt_limited[j] != 0;
  h.lower = m->jnt_range[2 * j];
  h.upper = m->jnt_range[2 * j + 1];
  return h;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
std::string quat(const Eigen::Quaterniond& q) {
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

const char* integrator_name(const std::string& name) {
  if (name == "euler") return "Euler";
  if (name == "rk4") return "RK4";
  if (name == "implicit") return "implicit";
  throw std::runtime_error("integrator: expected euler, rk4 or implicit, got '" + name + "'");
}

// Writes the robot tree of the first compile as MJCF bodies, merging massless moving bodies
// into their only child (their joints move over, expressed in the child's frame).
class TreeWriter {
 public:
  TreeWriter(const mjModel* m, const ModelOptions& o, std::ostringstream& out) : m_(m), o_(o), out_(out) {
    children_.resize(m->nbody);
    for (int b = 1; b < m->nbody; ++b) children_[m->body_parentid[b]].push_back(b);
    moving_.assign(m->nbody, false);
    for (int b = 1; b < m->nbody; ++b) moving_[b] = moving_[m->body_parentid[b]] || m->body_jntnum[b] > 0;
    for (const auto& c : o.capsules) {
      if (mj_name2id(m, mjOBJ_BODY, c.link.c_str()) < 0) {
        throw std::runtime_error("capsule on link '" + c.link + "': the URDF has no such link");
      }
    }
  }

  void write(int b, const Pose& X_parent_b, std::vector<HingeJoint> pending, int depth) {
    for (int j = m_->body_jntadr[b]; j < m_->body_jntadr[b] + m_->body_jntnum[b]; ++j) {
      if (m_->jnt_type[j] != mjJNT_HINGE) {
        throw std::runtime_error(std::string("joint '") + mj_id2name(m_, mjOBJ_JOINT, j) +
                                 "': the simulator handles revolute joints only");
      }
      pending.push_back(joint_of(m_, j));
    }
    const std::string name = mj_id2name(m_, mjOBJ_BODY, b);
    const bool massless = m_->body_mass[b] <= 1.5 * kBoundMass;
    if (massless && m_->body_jntnum[b] > 0) {
      if (children_[b].size() != 1) {
        throw std::runtime_error("link '" + name + "' is moved by a joint but has no mass and " +
                                 std::to_string(children_[b].size()) + " child links; MuJoCo needs mass there");
      }
      const int c = children_[b].front();
      const Pose X_bc = body_pose(m_, c);
      if (X_bc.p.norm() > 1e-9) {
        throw std::runtime_error("link '" + name + "' is moved by a joint, has no mass and is not at its child's origin");
      }
      for (const auto& cap : o_.capsules) {
        if (cap.link == name) throw std::runtime_error("capsule on link '" + name + "': a massless moving link carries no geometry");
      }
      for (auto& h : pending) {
        h.pos = X_bc.q.conjugate() * (h.pos - X_bc.p);
        h.axis = X_bc.q.conjugate() * h.axis;
      }
      write(c, X_parent_b * X_bc, std::move(pending), depth);
      return;
    }
    const std::string pad(2 * depth, ' ');
    out_ << pad << "<body name=\"" << name << "\" pos=\"" << vec(X_parent_b.p) << "\" quat=\"" << quat(X_parent_b.q)
         << "\">\n";
    if (!massless) {
      const mjtNum* ip = m_->body_ipos + 3 * b;
      const mjtNum* iq = m_->body_iquat + 4 * b;
      const mjtNum* I = m_->body_inertia + 3 * b;
      out_ << pad << "  <inertial pos=\"" << num(ip[0]) << " " << num(ip[1]) << " " << num(ip[2]) << "\" quat=\""
           << num(iq[0]) << " " << num(iq[1]) << " " << num(iq[2]) << " " << num(iq[3]) << "\" mass=\""
           << num(m_->body_mass[b] * o_.mass_scale) << "\" diaginertia=\"" << num(I[0] * o_.inertia_scale) << " "
           << num(I[1] * o_.inertia_scale) << " " << num(I[2] * o_.inertia_scale) << "\"/>\n";
    }
    for (const auto& h : pending) {
      out_ << pad << "  <joint name=\"" << h.name << "\" type=\"hinge\" pos=\"" << vec(h.pos) << "\" axis=\""
           << vec(h.axis) << "\" damping=\"" << num(o_.viscous_friction) << "\" frictionloss=\""
           << num(o_.coulomb_friction) << "\" armature=\"" << num(o_.armature) << "\""
           // Stiff friction loss: MuJoCo's default (0.02 s, impedance 0.9) lets a light joint creep
           // at ~0.1 rad/s under a torque below the friction level.
           << " solreffriction=\"0.002 1\" solimpfriction=\"0.99 0.999 0.001\"";
      if (h.limited) {
        out_ << " limited=\"true\" range=\"" << num(h.lower - o_.hard_stop_margin) << " "
             << num(h.upper + o_.hard_stop_margin) << "\"";
      } else {
        out_ << " limited=\"false\"";
      }
      out_ << "/>\n";
      joints_.push_back(h.name);
    }
    write_capsules(b, name, pad);
    for (int c : children_[b]) write(c, body_pose(m_, c), {}, depth + 1);
    out_ << pad << "</body>\n";
  }

  const std::vector<std::string>& joints() const { return joints_; }

 private:
  void write_capsules(int b, const std::string& name, const std::string& pad) {
    int n = 0;
    const auto capsule = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& z, double r) {
      out_ << pad << "  <geom name=\"arm:" << name << ":" << n++ << "\" class=\"arm\" ";
      if ((z - a).norm() < 1e-9) {
        out_ << "type=\"sphere\" pos=\"" << vec(a) << "\" size=\"" << num(r) << "\"/>\n";
      } else {
        out_ << "type=\"capsule\" fromto=\"" << vec(a) << " " << vec(z) << "\" size=\"" << num(r) << "\"/>\n";
      }
    };
    if (!o_.capsules.empty()) {
      for (const auto& c : o_.capsules) {
        if (c.link == name) capsule(c.from, c.to, c.radius);
      }
      return;
    }
    if (!moving_[b]) return;  // default capsules follow the moving links only
    for (int c : children_[b]) {
      const Eigen::Vector3d to = body_pose(m_, c).p;
      if (to.norm() > 1e-6) capsule(Eigen::Vector3d::Zero(), to, o_.link_radius);
    }
  }

  const mjModel* m_;
  const ModelOptions& o_;
  std::ostringstream& out_;
  std::vector<std::vector<int>> children_;
  std::vector<bool> moving_;
  std::vector<std::string> joints_;
};

// A fixed obstacle is a static geom of the world body; one that moves, appears or disappears is
// the geom of a mocap body "mover:<name>", which pose_obstacles() places at every time.
void write_obstacle(std::ostringstream& out, const scene::Obstacle& o) {
  const bool moves = o.motion.changes();
  const Eigen::Isometry3d X = moves ? scene::pose_at(o, 0.0) : o.X_WO;
  const Eigen::Quaterniond q(X.linear());
  if (moves) {
    out << "    <body name=\"mover:" << o.name << "\" mocap=\"true\" pos=\"" << vec(X.translation()) << "\" quat=\""
        << quat(q.normalized()) << "\">\n  ";
    out << "    <geom name=\"obstacle:" << o.name << "\" class=\"obstacle\" ";
  } else {
    out << "    <geom name=\"obstacle:" << o.name << "\" class=\"obstacle\" pos=\"" << vec(X.translation())
        << "\" quat=\"" << quat(q.normalized()) << "\" ";
  }
  switch (o.shape) {
    case scene::Shape::kBox:
      out << "type=\"box\" size=\"" << vec(0.5 * o.box_size) << "\"";
      break;
    case scene::Shape::kSphere:
      out << "type=\"sphere\" size=\"" << num(o.radius) << "\"";
      break;
    case scene::Shape::kCapsule:
      out << "type=\"capsule\" size=\"" << num(o.radius) << " " << num(0.5 * o.length) << "\"";
      break;
    case scene::Shape::kCylinder:
      out << "type=\"cylinder\" size=\"" << num(o.radius) << " " << num(0.5 * o.length) << "\"";
      break;
    case scene::Shape::kPlane:
      out << "type=\"plane\" size=\"0 0 0.05\"";
      break;
  }
  out << "/>\n";
  if (moves) out << "    </body>\n";
}

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] { mju_user_warning = count_warning; });
}

long mujoco_warning_count() { return g_warnings.load(std::memory_order_relaxed); }

mjModel* compile_xml(const std::string& xml, const std::string& filename) {
  install_mujoco_handlers();
  auto vfs = std::make_unique<mjVFS>();  // about 2 MB: never on the stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), filename.c_str(), static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo virtual file system refused '" + filename + "'");
  }
  const int index = mj_findFileVFS(vfs.get(), filename.c_str());
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1024] = "";
  // MuJoCo's parser keeps global state ("last XML"): one compile at a time in a process.
  static std::mutex compile_mutex;
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(compile_mutex);
    m = mj_loadXML(filename.c_str(), vfs.get(), error, sizeof error);
  }
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("MuJoCo could not compile ") + filename + ": " + error);
  return m;
}

SimModel::~SimModel() {
  if (model_) mj_deleteModel(model_);
}

bool SimModel::is_arm_body(int body) const {
  for (int b = body; b > 0; b = model_->body_parentid[b]) {
    if (b == base_body_) return true;
  }
  return false;
}

std::shared_ptr<const SimModel> SimModel::build(const std::string& urdf_xml, const scene::Scene& scene,
                                                const ModelOptions& options) {
  if (!(options.timestep > 0)) throw std::runtime_error("timestep: expected a positive step in s");
  const char* integrator = integrator_name(options.integrator);
  mjModel* parsed = compile_xml(urdf_for_mujoco(urdf_xml), "robot.urdf");
  std::unique_ptr<mjModel, void (*)(mjModel*)> urdf_model(parsed, mj_deleteModel);
  const mjModel* m0 = urdf_model.get();

  int root = -1;
  for (int b = 1; b < m0->nbody; ++b) {
    if (m0->body_parentid[b] == 0) {
      if (root >= 0) throw std::runtime_error("the URDF has more than one root link");
      root = b;
    }
  }
  if (root < 0) throw std::runtime_error("the URDF has no links");
  if (m0->njnt != kArmJoints) {
    throw std::runtime_error("the simulated arm has 7 joints on the PPSeCo bus, the URDF has " + std::to_string(m0->njnt) +
                             " moving joints");
  }

  std::ostringstream x;
  x << "<mujoco model=\"selfmotion_sim\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << num(options.timestep) << "\" integrator=\"" << integrator << "\" gravity=\""
    << (options.gravity ? "0 0 -9.81" : "0 0 0") << "\"/>\n"
    << "  " << (options.kinematics_only ? kUnsteppedSize : "<size njmax=\"400\" nconmax=\"100\"/>") << "\n"
    << "  <default>\n"
    << "    <default class=\"arm\"><geom contype=\"1\" conaffinity=\"2\" group=\"1\" rgba=\"0.8 0.5 0.2 1\"/></default>\n"
    << "    <default class=\"obstacle\"><geom contype=\"2\" conaffinity=\"1\" group=\"2\" rgba=\"0.3 0.4 0.8 1\"/></default>\n"
    << "  </default>\n"
    << "  <worldbody>\n";
  TreeWriter tree(m0, options, x);
  const Pose X_WB{scene.robot.X_WB.translation(), Eigen::Quaterniond(scene.robot.X_WB.linear()).normalized()};
  tree.write(root, X_WB * body_pose(m0, root), {}, 2);
  for (const auto& o : scene.obstacles) write_obstacle(x, o);
  x << "  </worldbody>\n  <equality>\n";
  for (const auto& j : tree.joints()) {
    x << "    <joint name=\"lock:" << j << "\" joint1=\"" << j
      << "\" polycoef=\"0 0 0 0 0\" active=\"false\" solref=\"0.002 1\" solimp=\"0.99 0.999 0.0001\"/>\n";
  }
  x << "  </equality>\n</mujoco>\n";

  auto sim = std::shared_ptr<SimModel>(new SimModel());
  sim->mjcf_ = x.str();
  sim->options_ = options;
  sim->scene_ = scene;
  sim->model_ = compile_xml(sim->mjcf_, "selfmotion_sim.xml");
  const mjModel* m = sim->model_;
  for (int j = 0; j < kArmJoints; ++j) {
    sim->joint_names_[j] = mj_id2name(m, mjOBJ_JOINT, j);
    sim->qpos_address_[j] = m->jnt_qposadr[j];
    sim->dof_address_[j] = m->jnt_dofadr[j];
    sim->lock_equality_[j] = mj_name2id(m, mjOBJ_EQUALITY, ("lock:" + sim->joint_names_[j]).c_str());
  }
  sim->base_body_ = mj_name2id(m, mjOBJ_BODY, mj_id2name(m0, mjOBJ_BODY, root));
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (!name) continue;
    if (std::strncmp(name, "arm:", 4) == 0) {
      const bool sphere = m->geom_type[g] == mjGEOM_SPHERE;
      sim->capsules_.push_back({g, m->geom_bodyid[g], m->geom_size[3 * g], sphere ? 0.0 : m->geom_size[3 * g + 1]});
    } else if (std::strncmp(name, "obstacle:", 9) == 0) {
      const scene::Obstacle* o = scene.find(name + 9);
      const int body = m->geom_bodyid[g];
      sim->obstacles_.push_back({g, *o, o->motion.changes() ? m->body_mocapid[body] : -1});
    }
  }
  return sim;
}

void pose_obstacles(const SimModel& sim, mjData* data, double t) noexcept {
  for (const ObstacleGeom& o : sim.obstacles()) {
    if (o.mocap < 0) continue;
    double* p = data->mocap_pos + 3 * o.mocap;
    double* q = data->mocap_quat + 4 * o.mocap;
    if (!scene::present_at(o.obstacle, t)) {
      p[0] = p[1] = 0.0;
      p[2] = kAwayZ;  // out of the world: no contact, no ray, no distance within any range
      q[0] = 1.0;
      q[1] = q[2] = q[3] = 0.0;
      continue;
    }
    const Eigen::Isometry3d X = scene::pose_at(o.obstacle, t);
    const Eigen::Quaterniond r(X.linear());
    for (int i = 0; i < 3; ++i) p[i] = X.translation()[i];
    q[0] = r.w();
    q[1] = r.x();
    q[2] = r.y();
    q[3] = r.z();
  }
}

}  // namespace selfmotion::sim
