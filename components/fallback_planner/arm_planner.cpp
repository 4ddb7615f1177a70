#include "arm_planner.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/Console.h>

#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using Factory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;

template <class P>
Factory make() {
  return [](const ob::SpaceInformationPtr& si) { return std::make_shared<P>(si); };
}

const std::vector<std::pair<std::string, Factory>>& factories() {
  static const std::vector<std::pair<std::string, Factory>> f = {
      {"RRTConnect", make<og::RRTConnect>()}, {"RRT", make<og::RRT>()},       {"RRTstar", make<og::RRTstar>()},
      {"BiTRRT", make<og::BiTRRT>()},         {"TRRT", make<og::TRRT>()},     {"LazyRRT", make<og::LazyRRT>()},
      {"KPIECE1", make<og::KPIECE1>()},       {"BKPIECE1", make<og::BKPIECE1>()},
      {"LBKPIECE1", make<og::LBKPIECE1>()},   {"EST", make<og::EST>()},       {"BiEST", make<og::BiEST>()},
      {"SBL", make<og::SBL>()},               {"STRIDE", make<og::STRIDE>()}, {"PRM", make<og::PRM>()},
      {"LazyPRM", make<og::LazyPRM>()},
  };
  return f;
}

Vector7 to_vector(const ob::State* s) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  Vector7 q;
  for (int i = 0; i < arm::kDof; ++i) q[i] = v[i];
  return q;
}

// The straight segment a -> b at `margin`, walked in certified steps (see the header).
// Returns the fraction certified valid: 1 when the whole segment is.
double certified_fraction(ArmClearance& c, const Vector7& a, const Vector7& b, double margin) {
  const double L = c.motion_bound(a, b);
  double t = 0.0, last_valid = -1.0;
  while (true) {
    const Vector7 q = a + t * (b - a);
    const double slack = c.clearance(q) - margin;
    if (slack < kMinSlack) return std::max(last_valid, 0.0);
    if (L <= 0.0) return 1.0;
    last_valid = t;
    t += slack / L;
    if (t >= 1.0) return 1.0;
  }
}

class CertifiedMotionValidator final : public ob::MotionValidator {
 public:
  CertifiedMotionValidator(const ob::SpaceInformationPtr& si, ArmClearance& clearance, const double& margin)
      : ob::MotionValidator(si), clearance_(clearance), margin_(margin) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = certified_fraction(clearance_, to_vector(s1), to_vector(s2), margin_) >= 1.0;
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last) const override {
    const double f = certified_fraction(clearance_, to_vector(s1), to_vector(s2), margin_);
    if (f >= 1.0) {
      valid_++;
      return true;
    }
    last.second = f;
    if (last.first) si_->getStateSpace()->interpolate(s1, s2, f, last.first);
    invalid_++;
    return false;
  }

 private:
  ArmClearance& clearance_;
  const double& margin_;
};

double quintic(double u) { return u * u * u * (10 + u * (-15 + 6 * u)); }
double quintic_rate(double u) { return 30 * u * u * (1 - u) * (1 - u); }

}  // namespace

const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, f] : factories()) n.push_back(name);
    return n;
  }();
  return names;
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved: return "solved";
    case PlanStatus::kTimeout: return "timeout";
    case PlanStatus::kFailed: return "failed";
  }
  return "?";
}

// --- ArmClearance ---

ArmClearance::ArmClearance(const arm::ArmModel& model, const geometry::ArmGeometry& geometry,
                           std::shared_ptr<const geometry::VoxelObstacles> voxels,
                           std::vector<geometry::KnownObstacle> known, double d_max)
    : model_(model), geometry_(geometry), data_(model), query_(std::move(voxels), std::move(known)) {
  options_.d_max = d_max;
  options_.max_witnesses = 1;
  // R_i: a point on body b >= i is at most |p_L| plus the joint offsets between bodies i and b
  // from joint i's axis (which passes through body i's origin).
  std::vector<geometry::BodyPoint> points = {geometry.s, geometry.e, geometry.w};
  for (const auto& c : geometry.capsules) {
    points.push_back(c.from);
    points.push_back(c.to);
  }
  for (int i = 1; i <= arm::kDof; ++i) {
    for (const auto& p : points) {
      if (p.body < i) continue;
      double r = p.p_L.norm();
      for (int k = i + 1; k <= p.body; ++k) r += model.joints()[static_cast<std::size_t>(k - 1)].X_PJ.translation().norm();
      reach_[i - 1] = std::max(reach_[i - 1], r);
    }
  }
}

double ArmClearance::clearance(const Vector7& q) {
  ++queries_;
  arm::forward_kinematics(model_, data_, q);
  geometry::pose_arm(geometry_, data_, pose_);
  query_.run(pose_, options_, result_);
  return std::min(result_.min_distance, options_.d_max);
}

double ArmClearance::motion_bound(const Vector7& a, const Vector7& b) const {
  return reach_.dot((b - a).cwiseAbs());
}

// --- ArmPlanner ---

ArmPlanner::ArmPlanner(const arm::ArmModel& model, const geometry::ArmGeometry& geometry, PlannerOptions options)
    : model_(model), geometry_(geometry), options_(std::move(options)), data_(model) {
  const auto& names = planner_names();
  if (std::find(names.begin(), names.end(), options_.planner) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("planner: expected one of " + list + ", got '" + options_.planner + "'");
  }
  for (int i = 0; i < arm::kDof; ++i) {
    const auto& j = model.joints()[static_cast<std::size_t>(i)];
    lower_[i] = std::isfinite(j.lower) ? j.lower : -M_PI;
    upper_[i] = std::isfinite(j.upper) ? j.upper : M_PI;
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  set_obstacles(nullptr, {});
}

ArmPlanner::~ArmPlanner() = default;

void ArmPlanner::set_obstacles(std::shared_ptr<const geometry::VoxelObstacles> voxels,
                               std::vector<geometry::KnownObstacle> known) {
  goal_clearance_ = std::make_unique<ArmClearance>(model_, geometry_, voxels, known, options_.goal_d_max);
  clearance_ = std::make_unique<ArmClearance>(model_, geometry_, std::move(voxels), std::move(known), options_.d_max);
  build_space();
}

void ArmPlanner::build_space() {
  auto space = std::make_shared<ob::RealVectorStateSpace>(arm::kDof);
  ob::RealVectorBounds bounds(arm::kDof);
  for (int i = 0; i < arm::kDof; ++i) {
    bounds.setLow(static_cast<unsigned>(i), lower_[i]);
    bounds.setHigh(static_cast<unsigned>(i), upper_[i]);
  }
  space->setBounds(bounds);
  si_ = std::make_shared<ob::SpaceInformation>(space);
  si_->setStateValidityChecker([this](const ob::State* s) {
    return si_->satisfiesBounds(s) && clearance_->clearance(to_vector(s)) >= margin_ + kMinSlack;
  });
  si_->setMotionValidator(std::make_shared<CertifiedMotionValidator>(si_, *clearance_, margin_));
  si_->setup();
  planner_ = nullptr;
  for (const auto& [name, f] : factories())
    if (name == options_.planner) planner_ = f(si_);
  if (options_.range > 0 && planner_->params().hasParam("range"))
    planner_->params().setParam("range", std::to_string(options_.range));
  planner_->setup();
}

bool ArmPlanner::within_limits(const Vector7& q) const {
  return (q.array() >= lower_.array()).all() && (q.array() <= upper_.array()).all();
}

bool ArmPlanner::segment_valid(const Vector7& a, const Vector7& b, double margin) {
  return within_limits(a) && within_limits(b) && certified_fraction(*clearance_, a, b, margin) >= 1.0;
}

void ArmPlanner::clear() { planner_->clear(); }

bool ArmPlanner::pose_newton(Vector7& q, const Eigen::Isometry3d& X_goal, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    arm::forward_kinematics(model_, data_, q);
    arm::tip_jacobian(model_, data_);
    arm::Vector6 e;
    e.head<3>() = X_goal.translation() - data_.X_BT.translation();
    const Eigen::AngleAxisd aa(X_goal.rotation() * data_.X_BT.rotation().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    if (e.norm() < options_.goal_tolerance_m) return true;
    const auto& J = data_.J_BT;
    const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
    Vector7 dq = J.transpose() * JJt.ldlt().solve(e);
    const double n = dq.norm();
    if (n > 0.3) dq *= 0.3 / n;  // damped steps far from the pose
    q += dq;
  }
  return false;
}

GoalChoice ArmPlanner::select_goal(const Vector7& seed, const Eigen::Isometry3d& X_goal) {
  GoalChoice best;
  Vector7 q0 = seed;
  if (!pose_newton(q0, X_goal, 200)) {
    best.reason = "no joint configuration reaches the goal pose from the current one (Newton did not converge)";
    return best;
  }
  const double step = options_.goal_step_deg * M_PI / 180.0;
  const int steps = static_cast<int>(std::ceil(options_.goal_span_deg / options_.goal_step_deg));
  double best_score = -1.0;
  auto consider = [&](const Vector7& q, double psi) {
    if (!within_limits(q)) return false;
    ++best.candidates;
    const double c = goal_clearance_->clearance(q);
    // Clearance first; among goals clear by goal_d_max / 2 the one nearest the start in joint space.
    const double score = std::min(c, 0.5 * options_.goal_d_max) - 1e-3 * (q - seed).norm();
    if (score > best_score) {
      best_score = score;
      best.ok = true;
      best.q = q;
      best.clearance = c;
      best.arm_angle_deg = psi * 180.0 / M_PI;
    }
    return true;
  };
  consider(q0, 0.0);
  for (int sign : {1, -1}) {
    Vector7 q = q0;
    arm::ArmAngleReference ref = arm::make_arm_angle_reference(model_);
    for (int k = 1; k <= steps; ++k) {
      arm::forward_kinematics(model_, data_, q);
      arm::tip_jacobian(model_, data_);
      arm::update_arm_angle(model_, data_, ref);
      if (data_.arm_angle.n_q.isZero()) break;  // no self-motion here (stretched, singular)
      q += (sign * step) * data_.arm_angle.n_q;
      if (!pose_newton(q, X_goal, 20) || !consider(q, sign * k * step)) break;
    }
  }
  if (!best.ok) best.reason = "every configuration of the goal's self-motion family is outside the joint limits";
  return best;
}

PlanResult ArmPlanner::plan(const Vector7& start, const Vector7& goal, double budget_s) {
  return plan(start, goal, ob::timedPlannerTerminationCondition(budget_s));
}

PlanResult ArmPlanner::plan(const Vector7& start, const Vector7& goal, const ob::PlannerTerminationCondition& ptc,
                            bool untimed_simplification) {
  PlanResult r;
  planner_->clear();
  r.start_clearance = clearance_->clearance(start);
  margin_ = options_.margin;
  // A start closer than the margin: keep kRelaxGap of slack there (tiny slack means tiny
  // certified steps), but never below min_margin.
  constexpr double kRelaxGap = 2e-3;
  if (r.start_clearance < margin_ + kRelaxGap) {
    margin_ = std::max(options_.min_margin, r.start_clearance - kRelaxGap);
    if (r.start_clearance < margin_ + 2 * kMinSlack) margin_ = r.start_clearance - 2 * kMinSlack;
  }
  r.margin = margin_;
  if (!within_limits(start) || !within_limits(goal)) {
    r.reason = !within_limits(start) ? "start outside the joint limits" : "goal outside the joint limits";
    return r;
  }
  if (margin_ < options_.min_margin) {
    r.reason = "start too close to an obstacle: clearance " + std::to_string(r.start_clearance * 1e3) +
               " mm, expected at least min_margin " + std::to_string(options_.min_margin * 1e3) + " mm";
    return r;
  }
  const double goal_clearance = clearance_->clearance(goal);
  if (goal_clearance < margin_ + kMinSlack) {
    r.reason = "goal too close to an obstacle: clearance " + std::to_string(goal_clearance * 1e3) + " mm, margin " +
               std::to_string(margin_ * 1e3) + " mm";
    return r;
  }
  ob::ScopedState<> s(si_->getStateSpace()), g(si_->getStateSpace());
  for (int i = 0; i < arm::kDof; ++i) {
    s[static_cast<unsigned>(i)] = start[i];
    g[static_cast<unsigned>(i)] = goal[i];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
  pdef->setStartAndGoalStates(s, g);
  planner_->setProblemDefinition(pdef);

  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner_->solve(ptc);
  const auto t1 = std::chrono::steady_clock::now();
  r.solve_s = std::chrono::duration<double>(t1 - t0).count();
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    const bool out_of_time = ptc() || status == ob::PlannerStatus::TIMEOUT;
    r.status = out_of_time ? PlanStatus::kTimeout : PlanStatus::kFailed;
    r.reason = out_of_time ? "no path within the budget (" + status.asString() + ")"
                           : "planner " + options_.planner + ": " + status.asString();
    return r;
  }
  auto path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  og::PathSimplifier simplifier(si_);
  const auto deadline = t1 + std::chrono::duration<double>(options_.simplify_s);
  bool again = true;
  for (int round = 0; again && round < 10 && (untimed_simplification || std::chrono::steady_clock::now() < deadline);
       ++round) {
    again = simplifier.reduceVertices(path);
    again = simplifier.shortcutPath(path) || again;
    again = simplifier.collapseCloseVertices(path) || again;
  }
  r.simplify_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  for (std::size_t i = 0; i < path.getStateCount(); ++i) r.path.push_back(to_vector(path.getState(i)));
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    if (!segment_valid(r.path[i - 1], r.path[i], margin_)) {
      r.path.clear();
      r.reason = "simplified path segment " + std::to_string(i) + " is not certified";
      return r;
    }
  }
  r.status = PlanStatus::kSolved;
  return r;
}

// --- timing ---

std::vector<TimedWaypoint> time_parameterise(const std::vector<Vector7>& path, const Vector7& v_max,
                                             const Vector7& a_max, double sample_s) {
  if (!(v_max.array() > 0).all() || !(a_max.array() > 0).all() || !(sample_s > 0)) {
    throw std::invalid_argument("time_parameterise: expected positive limits and sample period");
  }
  constexpr double kPeakRate = 1.875;           // max s'(u)
  const double kPeakCurvature = 10 / std::sqrt(3.0);  // max |s''(u)|
  std::vector<TimedWaypoint> out;
  if (path.empty()) return out;
  out.push_back({0.0, path.front(), Vector7::Zero()});
  double t0 = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Vector7 d = path[k] - path[k - 1];
    double h = 1e-3;
    for (int i = 0; i < arm::kDof; ++i) {
      const double a = std::abs(d[i]);
      h = std::max({h, kPeakRate * a / v_max[i], std::sqrt(kPeakCurvature * a / a_max[i])});
    }
    const int n = std::max(8, static_cast<int>(std::ceil(h / sample_s)));
    for (int j = 1; j <= n; ++j) {
      const double u = static_cast<double>(j) / n;
      out.push_back({t0 + u * h, path[k - 1] + quintic(u) * d, (quintic_rate(u) / h) * d});
    }
    out.back().q = path[k];
    out.back().q_dot.setZero();
    t0 += h;
  }
  return out;
}

}  // namespace selfmotion::planning
