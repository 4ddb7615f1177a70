// The S-R-S reach test against brute force: tool poses of random configurations within the
// limits (forward kinematics by KDL, an independent implementation) must all be reachable; the
// shoulder-wrist interval must be the one a dense sweep of the elbow joint spans; wrist centres
// beyond it (or inside its inner bound) must be refused, by exactly how far they are out.
#include <fstream>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "arm_cases.hpp"
#include "kdl_chain.hpp"
#include "selfmotion/arm/reach.hpp"

namespace selfmotion::arm {
namespace {

using namespace testing;

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The hit arm with the elbow (joint 4) limited to [lo, hi], so the interval's ends come from
// the limits rather than from the stretched and folded arm.
std::string hit_arm_with_elbow(double lo, double hi) {
  std::string xml = read(kHitArmUrdf);
  std::size_t at = 0;
  for (int k = 0; k < 4; ++k) at = xml.find("<limit ", at + 1);
  const std::size_t end = xml.find("/>", at);
  std::ostringstream limit;
  limit << "<limit lower=\"" << lo << "\" upper=\"" << hi << "\" velocity=\"2.0\" effort=\"100\"";
  xml.replace(at, end - at, limit.str());
  return xml;
}

struct Case {
  std::string name;
  std::string xml;
  std::string tip;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const ArmCase& c : arm_cases()) out.push_back({c.name, read(c.urdf), c.tip});
  out.push_back({"hit_arm_elbow_0_5_to_1_5", hit_arm_with_elbow(0.5, 1.5), "tool0"});
  out.push_back({"hit_arm_elbow_minus_2_to_minus_0_3", hit_arm_with_elbow(-2.0, -0.3), "tool0"});
  return out;
}

class Reach : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    LoadOptions o;
    o.tip_frame = GetParam().tip;
    model_ = std::make_unique<ArmModel>(ArmModel::from_urdf_string(GetParam().xml, o));
    reach_ = make_srs_reach(*model_);
    chain_ = kdl_chain_from_urdf_string(GetParam().xml, model_->tip().name);
  }
  // KDL's frame of a segment (count of segments from the root), or of the tip.
  Eigen::Isometry3d kdl_frame(const Vector7& q, int segments = -1) {
    KDL::ChainFkSolverPos_recursive fk(chain_);
    KDL::Frame F;
    EXPECT_GE(fk.JntToCart(to_kdl(q), F, segments), 0);
    return from_kdl(F);
  }
  int segments_to(const std::string& link) const {
    const int n = kdl_segments_to(chain_, link);
    if (n == 0) ADD_FAILURE() << "no KDL segment " << link;
    return n;
  }
  std::unique_ptr<ArmModel> model_;
  SrsReach reach_;
  KDL::Chain chain_;
  std::mt19937 rng_{11};
};

TEST_P(Reach, EveryPoseOfAConfigurationWithinTheLimitsIsReachable) {
  for (int s = 0; s < 20000; ++s) {
    const Vector7 q = random_q(*model_, rng_);
    const Eigen::Isometry3d X = kdl_frame(q);
    const ReachResult r = srs_reach(reach_, X.translation(), X.linear(), 1e-9);
    ASSERT_TRUE(r.reachable) << "q = " << q.transpose() << ": |W - S| = " << r.sw << " outside [" << reach_.sw_min
                             << ", " << reach_.sw_max << "] by " << r.outside;
  }
}

TEST_P(Reach, TheIntervalIsTheOneADenseElbowSweepSpans) {
  // |W - S| from KDL's body-4 frame (W fixed in it), sweeping q4 over its limits with the other
  // joints random: the interval's ends must be attained, and never exceeded.
  const JointInfo& elbow = model_->joints()[3];
  const double lo = std::max(elbow.lower, -M_PI), hi = std::min(elbow.upper, M_PI);
  const int body4 = segments_to(elbow.child_link);
  double seen_min = 1e9, seen_max = 0.0;
  const int n = 20001;
  for (int i = 0; i < n; ++i) {
    Vector7 q = random_q(*model_, rng_);
    q[3] = lo + (hi - lo) * i / (n - 1);
    const double sw = (kdl_frame(q, body4) * model_->srs().p_LW - model_->srs().p_BS).norm();
    seen_min = std::min(seen_min, sw);
    seen_max = std::max(seen_max, sw);
  }
  // Grid step (hi - lo) / 20000 <= 3.2e-4 rad: the extremes are missed by O(step^2) of the lengths.
  EXPECT_NEAR(seen_max, reach_.sw_max, 1e-6);
  EXPECT_NEAR(seen_min, reach_.sw_min, 1e-6);
  EXPECT_LE(seen_max, reach_.sw_max + 1e-12);
  EXPECT_GE(seen_min, reach_.sw_min - 1e-12);
}

TEST_P(Reach, WristCentresOutsideTheIntervalAreRefusedByHowFarTheyAre) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> delta(1e-4, 0.5);
  int inner = 0;
  for (int s = 0; s < 5000; ++s) {
    const Eigen::Vector3d u = Eigen::Vector3d(g(rng_), g(rng_), g(rng_)).normalized();
    const Eigen::Matrix3d R = Eigen::Quaterniond(g(rng_), g(rng_), g(rng_), g(rng_)).normalized().toRotationMatrix();
    const double d = delta(rng_);
    // Beyond the outer bound.
    Eigen::Vector3d W = reach_.p_BS + u * (reach_.sw_max + d);
    ReachResult r = srs_reach(reach_, W - R * reach_.p_TW, R, 1e-9);
    ASSERT_FALSE(r.reachable);
    ASSERT_NEAR(r.outside, d, 1e-9);
    ASSERT_LT((r.p_BW - W).norm(), 1e-9);
    // Inside the inner bound, where there is room.
    if (reach_.sw_min > d) {
      ++inner;
      W = reach_.p_BS + u * (reach_.sw_min - d);
      r = srs_reach(reach_, W - R * reach_.p_TW, R, 1e-9);
      ASSERT_FALSE(r.reachable);
      ASSERT_NEAR(r.outside, -d, 1e-9);
    }
  }
  if (reach_.sw_min > 0.05) {
    EXPECT_GT(inner, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, Reach, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& c) { return c.param.name; });

}  // namespace
}  // namespace selfmotion::arm
