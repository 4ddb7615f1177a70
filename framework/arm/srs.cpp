// S-R-S detection from the joint axis lines at q = 0. Whether axes meet does not depend on q:
// every joint moves the axes after it rigidly about a line through their common point.
#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "srs_check.hpp"

namespace selfmotion::arm {
namespace {

struct Line {
  Eigen::Vector3d p;  // a point of the line
  Eigen::Vector3d a;  // unit direction
};

double distance(const Line& l1, const Line& l2) {
  const Eigen::Vector3d d = l2.p - l1.p;
  const Eigen::Vector3d n = l1.a.cross(l2.a);
  const double s = n.norm();
  if (s < 1e-9) return d.cross(l1.a).norm();  // parallel: any point of one to the other line
  return std::abs(d.dot(n)) / s;
}

double distance(const Eigen::Vector3d& x, const Line& l) { return (x - l.p).cross(l.a).norm(); }

Eigen::Vector3d foot(const Eigen::Vector3d& x, const Line& l) { return l.p + l.a * l.a.dot(x - l.p); }

std::string metres(double d) {
  std::ostringstream s;
  s.precision(3);
  s << d << " m";
  return s.str();
}

class SrsChecker {
 public:
  SrsChecker(std::vector<Line> axes, double tolerance) : axes_(std::move(axes)) { r_.tolerance = tolerance; }

  // The common point of three axes (0-based joint indices), with violations when they miss.
  Eigen::Vector3d centre(const std::string& part, std::array<int, 3> joints) {
    const std::size_t before = r_.violations.size();
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) {
        const int a = joints[i], b = joints[j];
        const double d = distance(axes_[a], axes_[b]);
        if (d > r_.tolerance)
          add(part, a + 1, b + 1, d,
              "expected axes " + std::to_string(a + 1) + " and " + std::to_string(b + 1) + " to meet at the " +
                  part + ", got them " + metres(d) + " apart");
      }
    // Least-squares point of the three lines: sum (I - a a^T) x = sum (I - a a^T) p.
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int j : joints) {
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - axes_[j].a * axes_[j].a.transpose();
      A += P;
      b += P * axes_[j].p;
    }
    const std::string names = std::to_string(joints[0] + 1) + ", " + std::to_string(joints[1] + 1) + ", " +
                              std::to_string(joints[2] + 1);
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A, Eigen::EigenvaluesOnly).eigenvalues()(0) < 1e-9) {
      add(part, 0, 0, 0.0, "expected axes " + names + " to meet in one " + part + " point, got them parallel");
      return Eigen::Vector3d::Zero();
    }
    const Eigen::Vector3d x = A.ldlt().solve(b);
    double residual = 0.0;
    for (int j : joints) residual = std::max(residual, distance(x, axes_[j]));
    if (r_.violations.size() == before && residual > r_.tolerance)
      add(part, 0, 0, residual,
          "expected axes " + names + " to meet in one point, got them " + metres(residual) +
              " from their nearest common point");
    return x;
  }

  // E on axis 4 where the perpendiculars from S and W arrive (they must arrive at one point).
  Eigen::Vector3d elbow(const Eigen::Vector3d& S, const Eigen::Vector3d& W) {
    const Line& l = axes_[3];
    if (distance(S, l) <= r_.tolerance)
      add("elbow", 4, 0, distance(S, l), "expected axis 4 to miss the shoulder, got it through S");
    if (distance(W, l) <= r_.tolerance)
      add("elbow", 4, 0, distance(W, l), "expected axis 4 to miss the wrist, got it through W");
    const Eigen::Vector3d E_S = foot(S, l), E_W = foot(W, l);
    const double offset = (E_S - E_W).norm();
    if (offset > r_.tolerance)
      add("elbow", 4, 0, offset,
          "expected the perpendiculars from S and W to meet axis 4 in one point, got them " + metres(offset) +
              " apart (an elbow offset)");
    return 0.5 * (E_S + E_W);
  }

  void add(const std::string& part, int a, int b, double d, std::string message) {
    r_.violations.push_back(SrsViolation{part, a, b, d, std::move(message)});
  }

  SrsReport& report() { return r_; }

 private:
  std::vector<Line> axes_;
  SrsReport r_;
};

}  // namespace

std::string SrsReport::failure() const {
  if (violations.empty()) return {};
  std::string s = "not an S-R-S arm:";
  for (std::size_t i = 0; i < violations.size(); ++i)
    s += (i ? "; " : " ") + violations[i].part + ": " + violations[i].message;
  return s;
}

namespace detail {

SrsReport check_srs(const std::vector<JointInfo>& joints, const Eigen::Vector3d& p_BT, double tolerance) {
  if (joints.size() != 7) {
    SrsReport r;
    r.tolerance = tolerance;
    r.violations.push_back(SrsViolation{"chain", 0, 0, 0.0,
                                        "expected 7 joints, got " + std::to_string(joints.size())});
    return r;
  }
  std::vector<Eigen::Isometry3d> X_BL{Eigen::Isometry3d::Identity()};
  std::vector<Line> axes;
  for (const JointInfo& j : joints) {
    X_BL.push_back(X_BL.back() * j.X_PJ);
    axes.push_back(Line{X_BL.back().translation(), X_BL.back().linear() * j.axis_J});
  }

  SrsChecker checker(std::move(axes), tolerance);
  const Eigen::Vector3d S = checker.centre("shoulder", {0, 1, 2});
  const Eigen::Vector3d W = checker.centre("wrist", {4, 5, 6});
  // The elbow is only worth checking against a shoulder and a wrist that exist.
  const Eigen::Vector3d E = checker.report().violations.empty() ? checker.elbow(S, W) : S;

  SrsReport r = std::move(checker.report());
  r.is_srs = r.violations.empty();
  r.p_BS = S;
  r.p_BE = E;
  r.p_BW = W;
  r.p_BT = p_BT;
  r.p_LS = X_BL[kBodyOfS].inverse() * S;
  r.p_LE = X_BL[kBodyOfE].inverse() * E;
  r.p_LW = X_BL[kBodyOfW].inverse() * W;
  r.d_bs = S.norm();
  r.d_se = (E - S).norm();
  r.d_ew = (W - E).norm();
  r.d_wf = (p_BT - W).norm();
  return r;
}

}  // namespace detail
}  // namespace selfmotion::arm
