// The simulator's ground truth: its segment-primitive signed distances against brute force over
// the segment with the textbook closest-point formulas, its scene distances against the
// experiment's figures (AVOIDANCE.md section 7), and its penetrations against MuJoCo's contacts.
#include <gtest/gtest.h>

#include <random>
#include <utility>

#include "arm_plant.hpp"
#include "distance.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace {

using namespace selfmotion;
using sim::Vector7;
using Eigen::Vector3d;

const std::string kRoot = SELFMOTION_SOURCE_DIR;
const std::string kHitArm = kRoot + "/configs/robots/hit_arm.urdf";

// Point to primitive, in the primitive's frame: the closest point by clamping outside, the
// nearest face inside.
double oracle_point(const sim::Primitive& p, const Vector3d& x) {
  switch (p.shape) {
    case scene::Shape::kBox: {
      const Vector3d c = x.cwiseMax(-p.half_size).cwiseMin(p.half_size);
      if ((x - c).norm() > 0) return (x - c).norm();
      return -(p.half_size - x.cwiseAbs()).minCoeff();
    }
    case scene::Shape::kSphere:
      return x.norm() - p.radius;
    case scene::Shape::kCapsule: {
      const Vector3d axis(0, 0, std::clamp(x.z(), -p.half_length, p.half_length));
      return (x - axis).norm() - p.radius;
    }
    case scene::Shape::kCylinder: {
      const double rho = std::hypot(x.x(), x.y());
      const double z = std::clamp(x.z(), -p.half_length, p.half_length);
      const double rc = std::min(rho, p.radius);
      const Vector3d c = rho > 0 ? Vector3d(x.x() * rc / rho, x.y() * rc / rho, z) : Vector3d(0, 0, z);
      if ((x - c).norm() > 0) return (x - c).norm();
      return -std::min(p.radius - rho, p.half_length - std::abs(x.z()));
    }
    case scene::Shape::kPlane:
      return x.z();
  }
  return 0;
}

double oracle_segment(const sim::Primitive& p, const Vector3d& a_W, const Vector3d& b_W) {
  double best = std::numeric_limits<double>::infinity();
  constexpr int kSamples = 20000;
  for (int i = 0; i <= kSamples; ++i) {
    const Vector3d x = a_W + (b_W - a_W) * (static_cast<double>(i) / kSamples);
    best = std::min(best, oracle_point(p, p.X_OW * x));
  }
  return best;
}

TEST(Distance, SegmentToEveryPrimitiveMatchesBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1), size(0.05, 0.5);
  int penetrating = 0;
  for (int trial = 0; trial < 400; ++trial) {
    scene::Obstacle o;
    o.shape = static_cast<scene::Shape>(trial % 5);
    o.X_WO.translation() = Vector3d(u(rng), u(rng), u(rng)) * 0.3;
    o.X_WO.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    o.box_size = Vector3d(size(rng), size(rng), size(rng));
    o.radius = size(rng) / 2;
    o.length = size(rng);
    const sim::Primitive p = sim::Primitive::from(o);
    const Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const double got = sim::segment_signed_distance(p, a * 0.6, b * 0.6);
    const double want = oracle_segment(p, a * 0.6, b * 0.6);
    ASSERT_LE(got, want + 1e-12) << "trial " << trial << " " << scene::to_string(o.shape);
    ASSERT_NEAR(got, want, 1e-4) << "trial " << trial << " " << scene::to_string(o.shape);
    penetrating += want < 0;
  }
  EXPECT_GT(penetrating, 50);  // the cases cover the inside too
}

std::shared_ptr<const sim::SimModel> model_in(const scene::Scene& s, sim::ModelOptions o = {}) {
  return sim::build_model(sim::load_robot(kHitArm, s, "none"), s, o);
}

TEST(Truth, ExperimentStartsWithTheElbow75mmFromThePanel) {
  const scene::Scene s = scene::load_scene_file(kRoot + "/configs/scenes/solar_panel.yaml");
  sim::ArmPlant plant(model_in(s));
  Vector7 q0;
  q0 << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  plant.reset(q0 * M_PI / 180.0);
  sim::Truth t;
  plant.compute_truth(t);
  ASSERT_EQ(t.count, 1);
  EXPECT_NEAR(t.min_distance, 0.075, 2e-3);
  EXPECT_DOUBLE_EQ(t.obstacle_distance[0], t.min_distance);
  EXPECT_FALSE(t.in_contact);
}

// The arm hangs straight down at q = 0; a box pokes 20 mm into the upper arm's 40 mm capsule.
scene::Scene poking_box() {
  return scene::load_scene_string(R"(
obstacles:
  - {name: block, id: 4, type: box, size: [0.06, 0.06, 0.06], position: [0.05, 0, -0.4]}
  - {name: far, id: 9, type: sphere, radius: 0.1, position: [1.0, 0, -0.4]}
)");
}

TEST(Truth, PenetrationAgreesWithMuJoCoContacts) {
  sim::ArmPlant plant(model_in(poking_box()));
  plant.reset(Vector7::Zero());
  for (int j = 0; j < 7; ++j) plant.lock(j, 0.0, 0.002);
  plant.forward(Vector7::Zero());
  sim::Truth t;
  plant.compute_truth(t);
  ASSERT_EQ(t.count, 2);
  EXPECT_NEAR(t.obstacle_distance[0], -0.02, 1e-9);
  EXPECT_NEAR(t.obstacle_distance[1], 1.0 - 0.1 - 0.04, 1e-9);
  EXPECT_DOUBLE_EQ(t.min_distance, t.obstacle_distance[0]);
  EXPECT_TRUE(t.in_contact);
  EXPECT_GT(t.contacts, 0);
  double deepest = 0;
  for (int k = 0; k < plant.data()->ncon; ++k) deepest = std::min(deepest, plant.data()->contact[k].dist);
  EXPECT_NEAR(deepest, t.min_distance, 1e-3);
}

// Obstacles are solid: the arm, falling freely under gravity, comes to rest on a plane.
TEST(Truth, TheArmComesToRestOnAPlane) {
  const scene::Scene s = scene::load_scene_string(R"(
obstacles:
  - {name: floor, type: plane, position: [0, 0, -0.7]}
)");
  sim::ArmPlant plant(model_in(s));
  Vector7 q = Vector7::Zero();
  q[1] = 1.2;  // upper arm swung up to the side: it falls towards the floor
  plant.reset(q);
  for (int k = 0; k < 3000; ++k) plant.step(Vector7::Zero());
  sim::Truth t;
  plant.compute_truth(t);
  EXPECT_GT(t.min_distance, -5e-3);
  EXPECT_LT(t.min_distance, 1e-3);
  EXPECT_TRUE(t.contacts > 0);
}

// A moving ball (a mocap body): the truth follows scene::pose_at, MuJoCo's contact appears when
// the ball reaches the arm, and an absent ball is at no distance. The arm hangs straight down at
// q = 0, locked; the oracle is the point's distance to the upper arm's capsule axis, written out.
TEST(Truth, AMovingBallIsWhereItsMotionPutsIt) {
  const scene::Scene s = scene::load_scene_string(R"(
obstacles:
  - name: ball
    type: sphere
    radius: 0.05
    position: [0.5, 0, -0.4]
    motion:
      interpolation: linear
      waypoints:
        - {t: 0.0, position: [0.5, 0, -0.4]}
        - {t: 1.0, position: [0.05, 0, -0.4]}
      disappear_s: 1.5
)");
  sim::ArmPlant plant(model_in(s));
  plant.reset(Vector7::Zero());
  for (int j = 0; j < 7; ++j) plant.lock(j, 0.0, 0.002);
  sim::Truth t;
  plant.compute_truth(t);
  // The hanging arm's nearest capsule axis at z = -0.4 is the vertical line x = y = 0, radius 0.04.
  const auto& capsules = plant.sim_model().capsules();
  ASSERT_FALSE(capsules.empty());
  const double x0 = scene::pose_at(s.obstacles[0], 0.0).translation().x();
  EXPECT_NEAR(t.min_distance, x0 - 0.05 - 0.04, 1e-6);
  bool touched = false;
  for (int k = 1; k <= 1600; ++k) {
    plant.step(Vector7::Zero());
    plant.compute_truth(t);
    const double time = plant.time();
    if (k % 100 == 0 && time < 0.999) {
      const double x = 0.5 - 0.45 * time;  // the linear law
      EXPECT_NEAR(t.min_distance, x - 0.05 - 0.04, 1e-6) << "t = " << time;
    }
    touched = touched || t.in_contact;
    if (time > 1.5 + 1e-9) {
      EXPECT_TRUE(std::isinf(t.min_distance)) << "t = " << time;
    }
  }
  EXPECT_TRUE(touched);  // at 1 s the ball's centre is 5 cm from the axis: 4 cm inside the arm
}

// Far from everything a step skips MuJoCo's contact search (ArmPlant::kContactWatch), which
// would have found nothing: the arm falls under gravity onto a floor past a ball that flies
// through, and at every step its state is, bit for bit, that of MuJoCo stepped plainly (the
// search in every step) on the same model.
TEST(Truth, SkippingTheContactSearchFarAwayChangesNoNumber) {
  const scene::Scene s = scene::load_scene_string(R"(
obstacles:
  - {name: floor, type: plane, position: [0, 0, -0.7]}
  - name: ball
    type: sphere
    radius: 0.05
    position: [0.6, 0.3, -0.3]
    motion:
      interpolation: linear
      waypoints:
        - {t: 0.0, position: [0.6, 0.3, -0.3]}
        - {t: 1.2, position: [-0.6, 0.3, -0.3]}
)");
  const auto model = model_in(s);
  sim::ArmPlant plant(model);
  Vector7 q0 = Vector7::Zero();
  q0[1] = 1.2;  // the upper arm up to the side: it falls towards the floor
  plant.reset(q0);
  // The plain reference: the same model, locks off, MuJoCo's own step.
  mjModel* m = mj_copyModel(nullptr, model->model());
  for (int j = 0; j < 7; ++j) m->eq_active[model->lock_equality()[j]] = 0;
  mjData* d = mj_makeData(m);
  for (int j = 0; j < 7; ++j) d->qpos[model->qpos_address()[j]] = q0[j];
  sim::pose_obstacles(*model, d, 0.0);
  mj_forward(m, d);
  int contact_steps = 0, mismatches = 0;
  sim::Truth t;
  for (int k = 0; k < 2500; ++k) {
    plant.step(Vector7::Zero());
    sim::pose_obstacles(*model, d, d->time);
    mj_step(m, d);
    if (k % 2 == 0) plant.compute_truth(t);  // the verdict of every other step is reused
    const mjData* ours = std::as_const(plant).data();  // read only: the reused verdict stays
    for (int i = 0; i < m->nq; ++i) mismatches += ours->qpos[i] != d->qpos[i];
    for (int i = 0; i < m->nv; ++i) mismatches += ours->qvel[i] != d->qvel[i];
    contact_steps += d->ncon > 0;
    ASSERT_EQ(ours->ncon, d->ncon) << "step " << k;
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(contact_steps, 500) << "the arm should end on the floor";
  EXPECT_GT(plant.contact_searches_skipped(), 100u) << "the fall should start far from everything";
  EXPECT_GT(plant.contact_searches(), 500u);
}

}  // namespace
