// `selfmotion robot ... --json`, the built binary, against KDL on both arms.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <nlohmann/json.hpp>

#include "arm_cases.hpp"
#include "kdl_chain.hpp"

namespace selfmotion::arm {
namespace {

using namespace testing;
using nlohmann::json;

struct CliRun {
  int exit_code = -1;
  std::string out;
};

CliRun run_cli(const std::string& args) {
  const std::string command = std::string(SELFMOTION_CLI) + " robot " + args + " 2>&1";
  CliRun r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Eigen::MatrixXd matrix(const json& rows) {
  Eigen::MatrixXd m(rows.size(), rows.at(0).size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) m(r, c) = rows[r][c].get<double>();
  return m;
}

Eigen::VectorXd vector(const json& v) {
  Eigen::VectorXd x(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) x[i] = v[i].get<double>();
  return x;
}

std::string q_argument(const Vector7& q) {
  std::string s;
  char buf[32];
  for (int i = 0; i < 7; ++i) {
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? "," : "", q[i]);
    s += buf;
  }
  return s;
}

class RobotCli : public ::testing::TestWithParam<ArmCase> {};

TEST_P(RobotCli, JsonMatchesKdl) {
  const ArmCase& c = GetParam();
  const ArmModel model = load(c);
  KDL::Chain chain = kdl_chain_from_urdf_file(c.urdf, c.tip);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -9.81));
  std::mt19937 rng(13);
  for (int s = 0; s < 4; ++s) {
    const Vector7 q = random_q(model, rng);
    const CliRun r = run_cli(c.urdf + " --tip " + c.tip + " --q " + q_argument(q) + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const json d = json::parse(r.out);
    EXPECT_EQ(d["tip_frame"], c.tip);
    ASSERT_EQ(d["joints"].size(), 7u);
    EXPECT_LT((vector(d["q"]) - q).cwiseAbs().maxCoeff(), 1e-15);

    KDL::Frame F;
    KDL::Jacobian J(7);
    KDL::JntSpaceInertiaMatrix M(7);
    KDL::JntArray g(7);
    fk.JntToCart(to_kdl(q), F);
    jac.JntToJac(to_kdl(q), J);
    dyn.JntToMass(to_kdl(q), M);
    dyn.JntToGravity(to_kdl(q), g);
    const Eigen::Isometry3d X = from_kdl(F);
    EXPECT_LT((vector(d["tip_pose"]["position"]) - X.translation()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((matrix(d["tip_pose"]["rotation"]) - X.linear()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((matrix(d["jacobian"]) - J.data).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((matrix(d["mass_matrix"]) - M.data).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((vector(d["gravity_torques"]) - g.data).cwiseAbs().maxCoeff(), 1e-9);

    const json& a = d["arm_angle"];
    ASSERT_TRUE(a.is_object()) << r.out;
    ASSERT_TRUE(a["status"].empty()) << a["status"];
    const Eigen::VectorXd n_q = vector(a["n_q"]);
    EXPECT_LT((J.data * n_q).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(vector(a["J_N"]).dot(n_q), 1.0, 1e-9);
    EXPECT_GT(a["rho"].get<double>(), 0.0);
  }
}

TEST_P(RobotCli, ReportsTheSrsStructure) {
  const CliRun r = run_cli(GetParam().urdf + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json srs = json::parse(r.out)["srs"];
  const ArmModel model = load({"", GetParam().urdf, ""});
  const SrsReport& expected = model.srs();
  EXPECT_TRUE(srs["ok"].get<bool>());
  EXPECT_DOUBLE_EQ(srs["d_se"].get<double>(), expected.d_se);
  EXPECT_DOUBLE_EQ(srs["d_ew"].get<double>(), expected.d_ew);
  EXPECT_LT((vector(srs["W"]) - expected.p_BW).norm(), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Arms, RobotCli, ::testing::ValuesIn(arm_cases()), CaseName());

TEST(RobotCliErrors, BadInputExitsWithTwoAndSaysWhy) {
  CliRun r = run_cli(kHitArmUrdf + " --q 1,2,3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--q: expected 7 comma-separated numbers, got 3"), std::string::npos) << r.out;
  r = run_cli(kHitArmUrdf + " --q 1,2,x,4,5,6,7");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--q: expected numbers (radians), got 'x'"), std::string::npos) << r.out;
  r = run_cli(kHitArmUrdf + " --tip nowhere");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown tip frame 'nowhere'"), std::string::npos) << r.out;
  r = run_cli("/nonexistent.urdf");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("expected a readable URDF file"), std::string::npos) << r.out;
  r = run_cli(kHitArmUrdf + " --bogus");
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("usage: selfmotion robot URDF"), std::string::npos);
}

// The hit arm with joint_4's <limit> stripped of lower= and upper= (urdfdom: [0, 0]).
TEST(RobotCliErrors, ARevoluteJointWithoutLimitsExitsWithTwo) {
  std::ifstream in(kHitArmUrdf);
  std::ostringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::string limits = "lower=\"-2.9671\" upper=\"2.9671\" ";
  const std::size_t at = xml.find(limits, xml.find("<joint name=\"joint_4\""));
  ASSERT_NE(at, std::string::npos);
  xml.erase(at, limits.size());
  const std::string file = (std::filesystem::temp_directory_path() / "selfmotion_cli_no_limits.urdf").string();
  std::ofstream(file) << xml;
  const CliRun r = run_cli(file);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(file + ": joint 'joint_4': expected a revolute joint's <limit> with lower < upper, got [0, 0]"),
            std::string::npos)
      << r.out;
}

TEST(RobotCliErrors, TextOutputNamesTheStructure) {
  const CliRun r = run_cli(kHitArmUrdf + " --q 1.76,0.59,-1.04,-2.19,-0.52,1.83,-0.95");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("S-R-S: yes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("d_bs 0.1000  d_se 0.4000  d_ew 0.2800  d_wf 0.1400 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mass matrix M"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace selfmotion::arm
