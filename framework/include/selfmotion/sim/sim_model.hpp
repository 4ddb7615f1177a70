// SimModel: the MuJoCo world of the simulation stand-ins, built from a robot URDF and a scene.
//
// MuJoCo parses the URDF itself (its own URDF compiler, not selfmotion::arm), so the simulated
// arm is an independent reading of the same description. Its compiled tree is then written out
// again as MJCF with what URDF cannot say: link capsules for contacts and distances, the scene's
// obstacles as static geoms, joint friction, damping and armature, the deliberate model
// mismatch (mass and inertia scale), one joint-lock equality per joint (brake and joint-side
// position hold), and the integrator. The arm simulator and the depth sensor both build one, so
// the sensor sees the world the simulator simulates.
//
// Names in the model: arm geoms "arm:<link>:<n>", obstacles "obstacle:<name>" (a moving one in
// the mocap body "mover:<name>"), joint locks "lock:<joint>". Arm geoms collide with obstacles only (no self-collision).
//
// Building allocates and throws std::runtime_error with the reason; nothing here is real-time.
// A built model is constant and may be shared by several mjData (one per thread).
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "selfmotion/scene/scene.hpp"

namespace selfmotion::sim {

inline constexpr int kArmJoints = 7;

// A link capsule given by hand (from a geometry file): a segment fixed in a URDF link's frame.
struct CapsuleSpec {
  std::string link;
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

struct ModelOptions {
  double timestep = 0.001;          // [s] one integration step, one PPSeCo cycle
  std::string integrator = "rk4";  // euler (semi-implicit), rk4, implicit
  bool gravity = true;
  // Deliberate model mismatch: the plant is not the controller's model.
  double mass_scale = 1.0;      // every link mass
  double inertia_scale = 1.0;   // every link's rotational inertia about its centre of mass
  double viscous_friction = 0.0;  // [N m s/rad] joint damping
  double coulomb_friction = 0.0;  // [N m] joint friction loss
  double armature = 0.0;          // [kg m^2] rotor inertia added to every joint
  // Link capsules: `capsules` when given, else one per moving link from its origin to each
  // child link's origin, of radius link_radius.
  std::vector<CapsuleSpec> capsules;
  double link_radius = 0.04;  // [m]
  double hard_stop_margin = 0.05;  // [rad] mechanical stops this far beyond the URDF limits
  // A model only posed and ray-cast, never stepped (a simulated camera's): no room for contacts
  // or constraints, so its mjData is small and quick to make. The geoms are the same.
  bool kinematics_only = false;
};

// Indices into the compiled model.
struct ArmCapsule {
  int geom = -1;
  int body = -1;
  double radius = 0.0;
  double half_length = 0.0;  // along the geom's local z
};

struct ObstacleGeom {
  int geom = -1;
  scene::Obstacle obstacle;
  int mocap = -1;  // the mocap body of an obstacle that moves, appears or disappears; -1: fixed
};

// Where an obstacle that is not in the world (before appear_s, after disappear_s) is put.
inline constexpr double kAwayZ = -1.0e4;

class SimModel {
 public:
  // `urdf_xml` is the URDF text; visual and collision elements are ignored (no meshes needed).
  static std::shared_ptr<const SimModel> build(const std::string& urdf_xml, const scene::Scene& scene,
                                               const ModelOptions& options);
  ~SimModel();
  SimModel(const SimModel&) = delete;
  SimModel& operator=(const SimModel&) = delete;

  const mjModel* model() const { return model_; }
  const std::string& mjcf() const { return mjcf_; }  // the MJCF the model was compiled from
  const ModelOptions& options() const { return options_; }
  const scene::Scene& scene() const { return scene_; }

  // Arm joints in chain order (qpos and dof addresses, the lock equality of each).
  const std::array<std::string, kArmJoints>& joint_names() const { return joint_names_; }
  const std::array<int, kArmJoints>& qpos_address() const { return qpos_address_; }
  const std::array<int, kArmJoints>& dof_address() const { return dof_address_; }
  const std::array<int, kArmJoints>& lock_equality() const { return lock_equality_; }
  const std::vector<ArmCapsule>& capsules() const { return capsules_; }
  const std::vector<ObstacleGeom>& obstacles() const { return obstacles_; }
  // The body the URDF's root link became (the robot base B).
  int base_body() const { return base_body_; }
  // The arm bodies (the base's subtree), for excluding the arm from ray casts.
  bool is_arm_body(int body) const;

 private:
  SimModel() = default;
  mjModel* model_ = nullptr;
  std::string mjcf_;
  ModelOptions options_;
  scene::Scene scene_;
  std::array<std::string, kArmJoints> joint_names_;
  std::array<int, kArmJoints> qpos_address_{};
  std::array<int, kArmJoints> dof_address_{};
  std::array<int, kArmJoints> lock_equality_{};
  std::vector<ArmCapsule> capsules_;
  std::vector<ObstacleGeom> obstacles_;
  int base_body_ = -1;
};

// Places every moving obstacle's mocap body at its pose at time t [s] (scene::pose_at), or far
// out of the world when it is absent then. Call mj_kinematics (or a step) after it. Real-time safe.
void pose_obstacles(const SimModel& sim, mjData* data, double t) noexcept;

// Compiles MJCF or URDF text through MuJoCo's virtual file system; throws with MuJoCo's message.
mjModel* compile_xml(const std::string& xml, const std::string& filename);

// Routes MuJoCo's warnings to a counter instead of MUJOCO_LOG.TXT in the working folder;
// errors still end the process, as MuJoCo requires. Idempotent, thread-safe.
void install_mujoco_handlers();
long mujoco_warning_count();

}  // namespace selfmotion::sim
