// ArmPlant: the simulated arm's physics, with no bus: joint torques in, one MuJoCo step out.
// Usable on its own (tests drive it directly: step(tau)); the joint side (joint_side.hpp) and
// the bus (bus_simulator.hpp) sit on top of it.
//
// Joint locks are MuJoCo joint equalities (one per joint, off by default): the brake and the
// joint-side position hold turn one on with a target and a time constant; the constraint
// solver holds the joint there, implicitly, so a stiff lock is stable at 1 ms.
//
// Contacts: MuJoCo's collision detection runs in a step only when the arm may touch something,
// by the plant's own exact distances at the step's start: a step that starts with every capsule
// more than kContactWatch from every obstacle (all of them in the world) finds no contact, so it
// skips the search (a sixth of a step's time) and every number stays as it was.
//
// Owns a private copy of the model (locks write model fields) and its mjData. step(),
// compute_truth() and the accessors are real-time safe: no allocation, no locks, no
// exceptions. Not thread-safe: one thread drives one plant.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <limits>
#include <memory>

#include <Eigen/Core>

#include "distance.hpp"
#include "selfmotion/sim/sim_model.hpp"

namespace selfmotion::sim {

using Vector7 = Eigen::Matrix<double, kArmJoints, 1>;

inline constexpr int kMaxTruthObstacles = 16;  // SimTruth.obstacle_distance

struct Truth {
  double min_distance = std::numeric_limits<double>::infinity();  // [m], negative: penetration
  int count = 0;  // obstacles reported (the scene's first kMaxTruthObstacles)
  std::array<double, kMaxTruthObstacles> obstacle_distance{};  // arm geometry to obstacle i
  int contacts = 0;         // MuJoCo contacts between the arm and an obstacle
  bool in_contact = false;  // one of them penetrates
};

class ArmPlant {
 public:
  // Throws std::runtime_error when the scene has more obstacles than SimTruth can report.
  explicit ArmPlant(std::shared_ptr<const SimModel> model);
  ~ArmPlant();
  ArmPlant(const ArmPlant&) = delete;
  ArmPlant& operator=(const ArmPlant&) = delete;

  // Back to time 0 at q0 (rad), at rest, every lock off.
  void reset(const Vector7& q0, const Vector7& q_dot0 = Vector7::Zero()) noexcept;
  // One timestep with joint torques tau [N m] (the locks as set).
  void step(const Vector7& tau) noexcept;
  // Dynamics at the current state without integrating (fills qacc), torques tau applied.
  void forward(const Vector7& tau) noexcept;

  // Holds joint j at `target` [rad] with a critically damped lock of time constant `timeconst`
  // [s] (MuJoCo clamps it to at least two timesteps).
  void lock(int j, double target, double timeconst) noexcept;
  void unlock(int j) noexcept;
  bool locked(int j) const noexcept;
  // Torque the lock of joint j exerted in the last step [N m]; 0 when unlocked.
  double lock_torque(int j) const noexcept;

  Vector7 q() const noexcept;
  Vector7 q_dot() const noexcept;
  Vector7 qacc() const noexcept;
  double joint_q(int j) const noexcept { return data_->qpos[sim_->qpos_address()[j]]; }
  double joint_q_dot(int j) const noexcept { return data_->qvel[sim_->dof_address()[j]]; }
  double time() const noexcept { return data_->time; }
  std::uint64_t steps() const noexcept { return steps_; }

  // True distances from the arm's capsules to every obstacle at the current state, and the
  // arm-obstacle contacts of the last step.
  void compute_truth(Truth& out) noexcept;

  // [m] Closer than this to an obstacle, a step searches for contacts. Far above what the arm or
  // an obstacle moves in a step.
  static constexpr double kContactWatch = 0.02;
  // Steps that searched for contacts, and those that did not need to.
  std::uint64_t contact_searches() const noexcept { return contact_searches_; }
  std::uint64_t contact_searches_skipped() const noexcept { return steps_ - contact_searches_; }

  const SimModel& sim_model() const { return *sim_; }
  // The plant's own model copy and data, for tests and benchmarks that change options. Writable
  // access forgets compute_truth's verdict on contacts: the next step measures again.
  mjModel* model() noexcept {
    checked_at_ = ~std::uint64_t{0};
    return model_;
  }
  mjData* data() noexcept {
    checked_at_ = ~std::uint64_t{0};
    return data_;
  }
  const mjModel* model() const noexcept { return model_; }
  const mjData* data() const noexcept { return data_; }

 private:
  void apply(const Vector7& tau) noexcept;
  // Obstacle distances at the current geom poses (mj_kinematics done) and world time; returns
  // the least; `all_present`: no obstacle is out of the world.
  double obstacle_distances(Truth& out, bool& all_present) noexcept;
  // Whether the step about to start may find a contact.
  bool may_touch() noexcept;

  std::shared_ptr<const SimModel> sim_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  std::array<Primitive, kMaxTruthObstacles> primitives_{};
  std::uint64_t steps_ = 0;
  bool checkable_ = false;  // every geom that can collide is an arm capsule or an obstacle
  // compute_truth's verdict on contacts for the state after step checked_at_ (the next step reuses it).
  std::uint64_t checked_at_ = ~std::uint64_t{0};
  bool checked_clear_ = false;
  std::uint64_t contact_searches_ = 0;
  Truth scratch_;
};

}  // namespace selfmotion::sim
