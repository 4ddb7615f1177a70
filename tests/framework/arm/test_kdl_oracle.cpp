// Kinematics and dynamics against KDL (an independent implementation, fed by the tests' own
// URDF converter) at 1000 random states of each arm, and against finite differences.
#include <memory>

#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "arm_cases.hpp"
#include "kdl_chain.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::arm {
namespace {

using namespace testing;

constexpr int kSamples = 1000;
constexpr double kTol = 1e-9;

class KdlOracle : public ::testing::TestWithParam<ArmCase> {
 protected:
  void SetUp() override {
    model_ = std::make_unique<ArmModel>(load(GetParam()));
    data_ = std::make_unique<ArmData>(*model_);
    chain_ = kdl_chain_from_urdf_file(GetParam().urdf, model_->tip().name);
    ASSERT_EQ(chain_.getNrOfJoints(), 7u);
  }

  int segments_to(const std::string& link) const {
    const int n = kdl_segments_to(chain_, link);
    if (n == 0) ADD_FAILURE() << "no KDL segment " << link;
    return n;
  }

  std::unique_ptr<ArmModel> model_;
  std::unique_ptr<ArmData> data_;
  KDL::Chain chain_;
  std::mt19937 rng_{7};
};

TEST_P(KdlOracle, ForwardKinematicsOfEveryJointFrameAndTheTip) {
  KDL::ChainFkSolverPos_recursive fk(chain_);
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_q(*model_, rng_);
    forward_kinematics(*model_, *data_, q);
    KDL::Frame F;
    for (int k = 1; k <= 7; ++k) {
      ASSERT_GE(fk.JntToCart(to_kdl(q), F, segments_to(model_->joints()[k - 1].child_link)), 0);
      ASSERT_LT((data_->X_BL[k].matrix() - from_kdl(F).matrix()).cwiseAbs().maxCoeff(), kTol) << "body " << k;
    }
    ASSERT_GE(fk.JntToCart(to_kdl(q), F), 0);
    ASSERT_LT((data_->X_BT.matrix() - from_kdl(F).matrix()).cwiseAbs().maxCoeff(), kTol);
  }
}

TEST_P(KdlOracle, TipJacobianAndBiasAcceleration) {
  KDL::ChainJntToJacSolver jac(chain_);
  KDL::ChainJntToJacDotSolver jac_dot(chain_);
  jac_dot.setRepresentation(KDL::ChainJntToJacDotSolver::HYBRID);  // our convention: tip point, base axes
  KDL::Jacobian J(7);
  KDL::Twist bias;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_q(*model_, rng_), q_dot = random_velocity(rng_);
    forward_kinematics(*model_, *data_, q);
    tip_jacobian(*model_, *data_);
    tip_bias_acceleration(*model_, *data_, q_dot);
    ASSERT_GE(jac.JntToJac(to_kdl(q), J), 0);
    ASSERT_LT((data_->J_BT - J.data).cwiseAbs().maxCoeff(), kTol);
    ASSERT_GE(jac_dot.JntToJacDot(KDL::JntArrayVel(to_kdl(q), to_kdl(q_dot)), bias), 0);
    Vector6 expected;
    for (int r = 0; r < 6; ++r) expected[r] = bias[r];
    ASSERT_LT((data_->tip_bias - expected).cwiseAbs().maxCoeff(), kTol) << data_->tip_bias.transpose();
  }
}

TEST_P(KdlOracle, MassMatrixCoriolisAndGravity) {
  KDL::ChainDynParam dyn(chain_, KDL::Vector(0, 0, -9.81));
  KDL::JntSpaceInertiaMatrix M(7);
  KDL::JntArray coriolis(7), gravity(7);
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_q(*model_, rng_), q_dot = random_velocity(rng_);
    forward_kinematics(*model_, *data_, q);
    mass_matrix(*model_, *data_);
    nonlinear_effects(*model_, *data_, q_dot);
    gravity_torques(*model_, *data_);
    ASSERT_GE(dyn.JntToMass(to_kdl(q), M), 0);
    ASSERT_GE(dyn.JntToCoriolis(to_kdl(q), to_kdl(q_dot), coriolis), 0);
    ASSERT_GE(dyn.JntToGravity(to_kdl(q), gravity), 0);
    ASSERT_LT((data_->M - M.data).cwiseAbs().maxCoeff(), kTol);
    ASSERT_LT((data_->nle - (coriolis.data + gravity.data)).cwiseAbs().maxCoeff(), kTol);
    ASSERT_LT((data_->g - gravity.data).cwiseAbs().maxCoeff(), kTol);
  }
}

TEST_P(KdlOracle, InverseDynamicsIsMassMatrixPlusNonlinearEffects) {
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_q(*model_, rng_), q_dot = random_velocity(rng_), q_ddot = random_velocity(rng_, 5.0);
    forward_kinematics(*model_, *data_, q);
    mass_matrix(*model_, *data_);
    nonlinear_effects(*model_, *data_, q_dot);
    inverse_dynamics(*model_, *data_, q_dot, q_ddot);
    ASSERT_LT((data_->tau - (data_->M * q_ddot + data_->nle)).cwiseAbs().maxCoeff(), 1e-11);
  }
}

// J_dot q_dot = d/dt (J(q(t))) q_dot along q(t) = q + t q_dot, by central differences.
TEST_P(KdlOracle, BiasAccelerationByFiniteDifferences) {
  const double h = 1e-6;
  ArmData other(*model_);
  for (int s = 0; s < 100; ++s) {
    const Vector7 q = random_q(*model_, rng_), q_dot = random_velocity(rng_);
    forward_kinematics(*model_, *data_, q + h * q_dot);
    tip_jacobian(*model_, *data_);
    forward_kinematics(*model_, other, q - h * q_dot);
    tip_jacobian(*model_, other);
    const Vector6 expected = (data_->J_BT - other.J_BT) * q_dot / (2 * h);
    forward_kinematics(*model_, *data_, q);
    tip_bias_acceleration(*model_, *data_, q_dot);
    ASSERT_LT((data_->tip_bias - expected).cwiseAbs().maxCoeff(), 1e-6);
  }
}

// The velocity of a point fixed in a body, by differencing its position along q + t q_dot.
TEST_P(KdlOracle, PointJacobianByFiniteDifferences) {
  const double h = 1e-6;
  const Eigen::Vector3d p_LP(0.03, -0.02, 0.05);
  Matrix3x7 J;
  for (int s = 0; s < 100; ++s) {
    const Vector7 q = random_q(*model_, rng_), q_dot = random_velocity(rng_);
    for (int body = 0; body <= 7; ++body) {
      forward_kinematics(*model_, *data_, q + h * q_dot);
      const Eigen::Vector3d plus = data_->X_BL[body] * p_LP;
      forward_kinematics(*model_, *data_, q - h * q_dot);
      const Eigen::Vector3d minus = data_->X_BL[body] * p_LP;
      forward_kinematics(*model_, *data_, q);
      point_jacobian(*model_, *data_, body, data_->X_BL[body] * p_LP, J);
      ASSERT_LT((J * q_dot - (plus - minus) / (2 * h)).cwiseAbs().maxCoeff(), 1e-8) << "body " << body;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, KdlOracle, ::testing::ValuesIn(arm_cases()), CaseName());

}  // namespace
}  // namespace selfmotion::arm
