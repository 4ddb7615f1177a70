// The trajectory's side of the fallback hand-over, on TrajectoryGenerator: a fallback hold
// stays until a joint path arrives, and a path with path_finishes_task ends the task at its
// last waypoint, at rest, without a jump once the path's own end is reached.
#include <gtest/gtest.h>

#include "trajectory_generator.hpp"

namespace selfmotion::trajectory {
namespace {

TrajectoryConfig paper_task(bool finishes) {
  TrajectoryConfig c;
  c.waypoints = {0.2, 0.0, -0.5, 0.0, 0.0, -0.5};
  c.durations = {6.0};
  c.orientation_wxyz = {0, 1, 0, 0};
  c.start_hold_s = 2.0;
  c.hold_ramp_s = 0.5;
  c.path_finishes_task = finishes;
  return c;
}

template <class Gen>
void load_path(Gen& g, double t) {
  const auto e = g.start_joint_path(t, 2, [](std::uint32_t i, JointWaypoint& w) {
    w.time_from_start = i * 1.0;
    w.q = JointVector::Constant(0.1 * i);
    w.q_dot.setZero();
  });
  ASSERT_EQ(e, PathError::kOk);
}

TEST(HandOver, FallbackHoldLastsUntilAPathAndThePathFinishesTheTask) {
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(paper_task(true)), "");
  g.start(0.0);
  CartesianSample s;
  Phase phase;
  g.update(4.0, s, phase);
  ASSERT_EQ(phase, Phase::kMoving);
  g.set_hold(kHoldFallback, true, 4.0);
  g.set_hold(kHoldStatus, false, 4.5);  // "avoiding" again: the fallback hold stays
  g.update(6.0, s, phase);
  const double x_held = s.p_B.x();
  g.update(8.0, s, phase);
  EXPECT_EQ(phase, Phase::kHolding);
  EXPECT_DOUBLE_EQ(s.p_B.x(), x_held);
  EXPECT_GT(x_held, 0.01);  // stopped mid-task
  load_path(g, 8.0);
  EXPECT_EQ(g.hold_sources(), unsigned{kHoldJointPath});
  g.update(8.5, s, phase);
  EXPECT_EQ(phase, Phase::kHolding);
  g.update(9.0, s, phase);  // the path's end: the task is done at its last waypoint, at rest
  EXPECT_EQ(phase, Phase::kDone);
  EXPECT_NEAR(s.p_B.x(), 0.0, 1e-12);
  EXPECT_NEAR(s.v_B.norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.a_B.norm(), 0.0, 1e-12);
  g.update(20.0, s, phase);
  EXPECT_EQ(phase, Phase::kDone);
}

TEST(HandOver, WithoutFinishThePathEndResumesTheHeldTask) {
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(paper_task(false)), "");
  g.start(0.0);
  CartesianSample s;
  Phase phase;
  g.set_hold(kHoldFallback, true, 4.0);
  g.update(6.0, s, phase);
  const double x_held = s.p_B.x();
  load_path(g, 6.0);
  g.update(7.0, s, phase);
  EXPECT_NEAR(s.p_B.x(), x_held, 1e-12);
  EXPECT_NE(phase, Phase::kDone);
  g.update(30.0, s, phase);
  EXPECT_EQ(phase, Phase::kDone);
}

}  // namespace
}  // namespace selfmotion::trajectory
