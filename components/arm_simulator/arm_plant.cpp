#include "arm_plant.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace selfmotion::sim {

ArmPlant::ArmPlant(std::shared_ptr<const SimModel> model) : sim_(std::move(model)) {
  if (sim_->obstacles().size() > static_cast<std::size_t>(kMaxTruthObstacles)) {
    throw std::runtime_error("the scene has " + std::to_string(sim_->obstacles().size()) +
                             " obstacles; the simulator's ground truth reports at most " +
                             std::to_string(kMaxTruthObstacles));
  }
  model_ = mj_copyModel(nullptr, sim_->model());
  data_ = mj_makeData(model_);
  if (!model_ || !data_) throw std::runtime_error("MuJoCo could not allocate the simulated arm");
  for (std::size_t i = 0; i < sim_->obstacles().size(); ++i) {
    primitives_[i] = Primitive::from(sim_->obstacles()[i].obstacle);
  }
  // The contact search may be skipped only if the plant's distances cover every pair MuJoCo
  // could collide: an arm capsule and an obstacle (the models SimModel writes have no other).
  std::vector<int> kind(static_cast<std::size_t>(model_->ngeom), 0);  // 1 arm capsule, 2 obstacle
  for (const ArmCapsule& c : sim_->capsules()) kind[static_cast<std::size_t>(c.geom)] = 1;
  for (const ObstacleGeom& o : sim_->obstacles()) kind[static_cast<std::size_t>(o.geom)] = 2;
  checkable_ = true;
  for (int a = 0; a < model_->ngeom; ++a)
    for (int b = a + 1; b < model_->ngeom; ++b) {
      const bool pairs = (model_->geom_contype[a] & model_->geom_conaffinity[b]) ||
                         (model_->geom_contype[b] & model_->geom_conaffinity[a]);
      const int ka = kind[static_cast<std::size_t>(a)], kb = kind[static_cast<std::size_t>(b)];
      if (pairs && !(ka != 0 && kb != 0 && ka != kb)) checkable_ = false;
    }
  reset(Vector7::Zero());
}

ArmPlant::~ArmPlant() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

void ArmPlant::reset(const Vector7& q0, const Vector7& q_dot0) noexcept {
  mj_resetData(model_, data_);
  for (int j = 0; j < kArmJoints; ++j) {
    data_->qpos[sim_->qpos_address()[j]] = q0[j];
    data_->qvel[sim_->dof_address()[j]] = q_dot0[j];
    unlock(j);
  }
  steps_ = 0;
  contact_searches_ = 0;
  checked_at_ = ~std::uint64_t{0};
  pose_obstacles(*sim_, data_, 0.0);
  mj_forward(model_, data_);
}

void ArmPlant::apply(const Vector7& tau) noexcept {
  for (int j = 0; j < kArmJoints; ++j) data_->qfrc_applied[sim_->dof_address()[j]] = tau[j];
}

void ArmPlant::step(const Vector7& tau) noexcept {
  apply(tau);
  pose_obstacles(*sim_, data_, data_->time);  // the world at the step's start, as its contacts
  // A search already off (a test's choice) stays off; one this step does not need is off for it.
  const bool skip = !(model_->opt.disableflags & mjDSBL_CONTACT) && !may_touch();
  if (skip) model_->opt.disableflags |= mjDSBL_CONTACT;
  else ++contact_searches_;
  mj_step(model_, data_);
  if (skip) model_->opt.disableflags &= ~mjDSBL_CONTACT;
  ++steps_;
}

bool ArmPlant::may_touch() noexcept {
  if (!checkable_) return true;
  if (checked_at_ == steps_) return !checked_clear_;
  mj_kinematics(model_, data_);  // the geoms at this state (mj_step computes the same again)
  bool all_present = false;
  const double d = obstacle_distances(scratch_, all_present);
  return !(all_present && d > kContactWatch);
}

void ArmPlant::forward(const Vector7& tau) noexcept {
  apply(tau);
  pose_obstacles(*sim_, data_, data_->time);
  mj_forward(model_, data_);
}

void ArmPlant::lock(int j, double target, double timeconst) noexcept {
  const int eq = sim_->lock_equality()[j];
  model_->eq_active[eq] = 1;
  model_->eq_data[eq * mjNEQDATA] = target - model_->qpos0[sim_->qpos_address()[j]];
  model_->eq_solref[eq * mjNREF] = timeconst;
  model_->eq_solref[eq * mjNREF + 1] = 1.0;
}

void ArmPlant::unlock(int j) noexcept { model_->eq_active[sim_->lock_equality()[j]] = 0; }

bool ArmPlant::locked(int j) const noexcept { return model_->eq_active[sim_->lock_equality()[j]] != 0; }

double ArmPlant::lock_torque(int j) const noexcept {
  if (!locked(j)) return 0.0;
  const int eq = sim_->lock_equality()[j];
  for (int i = 0; i < data_->nefc; ++i) {
    // A one-joint equality's Jacobian row is +1 at the joint's dof.
    if (data_->efc_type[i] == mjCNSTR_EQUALITY && data_->efc_id[i] == eq) return data_->efc_force[i];
  }
  return 0.0;
}

Vector7 ArmPlant::q() const noexcept {
  Vector7 v;
  for (int j = 0; j < kArmJoints; ++j) v[j] = data_->qpos[sim_->qpos_address()[j]];
  return v;
}

Vector7 ArmPlant::q_dot() const noexcept {
  Vector7 v;
  for (int j = 0; j < kArmJoints; ++j) v[j] = data_->qvel[sim_->dof_address()[j]];
  return v;
}

Vector7 ArmPlant::qacc() const noexcept {
  Vector7 v;
  for (int j = 0; j < kArmJoints; ++j) v[j] = data_->qacc[sim_->dof_address()[j]];
  return v;
}

double ArmPlant::obstacle_distances(Truth& out, bool& all_present) noexcept {
  const auto& obstacles = sim_->obstacles();
  all_present = true;
  out.count = static_cast<int>(obstacles.size());
  out.min_distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < out.count; ++i) {
    double d = std::numeric_limits<double>::infinity();
    const scene::Obstacle& o = obstacles[i].obstacle;
    if (o.motion.changes()) {
      if (!scene::present_at(o, data_->time)) {
        out.obstacle_distance[i] = d;  // not in the world
        all_present = false;
        continue;
      }
      primitives_[i].X_OW = scene::pose_at(o, data_->time).inverse();
    }
    for (const ArmCapsule& c : sim_->capsules()) {
      const mjtNum* p = data_->geom_xpos + 3 * c.geom;
      const mjtNum* R = data_->geom_xmat + 9 * c.geom;
      const Eigen::Vector3d centre(p[0], p[1], p[2]);
      const Eigen::Vector3d axis(R[2], R[5], R[8]);  // the capsule's local z in world
      const double s =
          segment_signed_distance(primitives_[i], centre - c.half_length * axis, centre + c.half_length * axis);
      d = std::min(d, s - c.radius);
    }
    out.obstacle_distance[i] = d;
    out.min_distance = std::min(out.min_distance, d);
  }
  return out.min_distance;
}

void ArmPlant::compute_truth(Truth& out) noexcept {
  // Geom poses at the integrated state and the world at its time, not the step's start.
  pose_obstacles(*sim_, data_, data_->time);
  mj_kinematics(model_, data_);
  bool all_present = false;
  obstacle_distances(out, all_present);
  checked_at_ = steps_;
  checked_clear_ = all_present && out.min_distance > kContactWatch;
  out.contacts = 0;
  out.in_contact = false;
  for (int k = 0; k < data_->ncon; ++k) {
    const mjContact& con = data_->contact[k];
    const bool arm1 = sim_->is_arm_body(model_->geom_bodyid[con.geom1]);
    const bool arm2 = sim_->is_arm_body(model_->geom_bodyid[con.geom2]);
    if (arm1 == arm2) continue;
    ++out.contacts;
    out.in_contact = out.in_contact || con.dist < 0;
  }
}

}  // namespace selfmotion::sim
