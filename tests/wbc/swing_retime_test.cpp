// Re-timing a swing (SwingTrajectory::retime): the touchdown moved earlier (the ICP feedback's
// speed-up) or later, continuous to the acceleration at the re-time, reaching the end pose at
// the new time with the 5.4.2 downward velocity, the swing fraction re-scaled continuously to 1
// at the new touchdown, and a re-time to the same time a no-op.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "fmpc/wbc/swing_trajectory.hpp"
#include "wbc/wbc_test_util.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fw = fmpc::wbc;

using fw::testing::foot_pose;

void expect_same_state(const fw::SwingSample& a, const fw::SwingSample& b, const char* where) {
  EXPECT_LT((a.position - b.position).norm(), 1e-12) << where;
  EXPECT_LT((a.velocity - b.velocity).norm(), 1e-10) << where;
  EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-8) << where;
  EXPECT_NEAR(a.yaw, b.yaw, 1e-12) << where;
  EXPECT_NEAR(a.yaw_rate, b.yaw_rate, 1e-10) << where;
  EXPECT_NEAR(a.yaw_acceleration, b.yaw_acceleration, 1e-8) << where;
}

// Velocity and acceleration are the derivatives of the sampled position over [t0, t1]
// (central differences): the re-timed path is smooth after the re-time, not only at it. The
// acceleration tolerance covers the jerk step where a lift or drop phase starts (the path is
// continuous to the acceleration, not the jerk, there).
void expect_derivatives(const fw::SwingTrajectory& tr, double t0, double t1,
                        double acceleration_tol = 1e-3) {
  for (double t = t0; t < t1; t += 0.01) {
    const double h = 1e-5;
    const fw::SwingSample p = tr.sample(t + h), m = tr.sample(t - h), c = tr.sample(t);
    EXPECT_LT(((p.position - m.position) / (2 * h) - c.velocity).norm(), 1e-6) << t;
    EXPECT_LT(((p.velocity - m.velocity) / (2 * h) - c.acceleration).norm(), acceleration_tol) << t;
    EXPECT_NEAR((p.yaw - m.yaw) / (2 * h), c.yaw_rate, 1e-6) << t;
  }
}

void expect_touchdown(const fw::SwingTrajectory& tr, const fd::FootPose& end, double t1,
                      const fw::SwingSettings& s) {
  const fw::SwingSample e = tr.sample(t1);
  EXPECT_LT((e.position - end.position).norm(), 1e-12);
  EXPECT_LT((e.velocity - Eigen::Vector3d(0, 0, -s.touchdown_velocity)).norm(), 1e-10);
  EXPECT_LT(e.acceleration.norm(), 1e-7);
  EXPECT_NEAR(e.yaw, end.yaw, 1e-12);
  EXPECT_DOUBLE_EQ(tr.end_time(), t1);
  EXPECT_NEAR(tr.fraction(t1), 1.0, 1e-12);
  // 5.4.2 past the new touchdown.
  const fw::SwingSample late = tr.sample(t1 + 0.05);
  EXPECT_NEAR(late.position.z(), end.position.z() - 0.05 * s.touchdown_velocity, 1e-12);
}

TEST(SwingRetime, EarlierTouchdownIsContinuousAndReachesTheEndPoseOnTime) {
  fw::SwingSettings s;
  s.height = 0.12;
  s.touchdown_velocity = 0.2;
  const fd::FootPose start = foot_pose(0, 0.1, 0, 0), end = foot_pose(0.4, 0.12, 0.03, 0.2);
  // Re-times before the apex (still rising), at it and after it, earlier and later.
  for (const double at : {1.1, 1.3, 1.45}) {
    for (const double t1 : {1.39, 1.5, 1.75}) {
      if (t1 <= at + 0.05) continue;
      fw::SwingTrajectory tr(start, end, 1.0, 1.6, s);
      const fw::SwingSample before = tr.sample(at);
      const double f_before = tr.fraction(at);
      tr.retime(t1, at);
      expect_same_state(before, tr.sample(at), "at the re-time");
      EXPECT_NEAR(tr.fraction(at), f_before, 1e-12);  // α and the detector's arming continue
      expect_derivatives(tr, at + 0.005, t1 - 0.005);
      expect_touchdown(tr, end, t1, s);
      // The fraction is linear from the re-time to the new touchdown.
      EXPECT_NEAR(tr.fraction(0.5 * (at + t1)), 0.5 * (f_before + 1.0), 1e-12);
    }
  }
}

// The bump is kept: after an early re-time near lift-off the foot still clears the ground by
// about the swing height at the middle of the re-timed swing.
TEST(SwingRetime, KeepsTheSwingHeight) {
  fw::SwingSettings s;
  s.height = 0.1;
  fw::SwingSettings flat = s;
  flat.height = 0.0;
  const fd::FootPose start = foot_pose(0, 0, 0, 0), end = foot_pose(0.3, 0, 0, 0);
  fw::SwingTrajectory tr(start, end, 0.0, 0.6, s);
  tr.retime(0.4, 0.0);
  fw::SwingTrajectory reference(start, end, 0.0, 0.4, s);
  // A re-time at lift-off (at rest) is the swing built to the new time.
  for (double t = 0.0; t <= 0.45; t += 0.05) {
    EXPECT_LT((tr.sample(t).position - reference.sample(t).position).norm(), 1e-12) << t;
  }
  EXPECT_NEAR(tr.sample(0.2).position.z(),
              0.1 + fw::SwingTrajectory(start, end, 0.0, 0.4, flat).sample(0.2).position.z(),
              1e-12);
}

TEST(SwingRetime, SameTimeChangesNothing) {
  fw::SwingSettings s;
  s.drop_fraction = 0.3;
  const fw::SwingTrajectory original(foot_pose(0, 0, 0.1, 0), foot_pose(0.4, 0.05, 0, 0.1), 0.0,
                                     0.7, s);
  fw::SwingTrajectory tr = original;
  tr.retime(0.7, 0.35);
  for (double t = -0.1; t <= 0.9; t += 0.01) {
    const fw::SwingSample a = original.sample(t), b = tr.sample(t);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.position[k], b.position[k]) << t;
      EXPECT_EQ(a.velocity[k], b.velocity[k]) << t;
      EXPECT_EQ(a.acceleration[k], b.acceleration[k]) << t;
    }
    EXPECT_EQ(a.yaw, b.yaw);
    EXPECT_EQ(a.yaw_rate, b.yaw_rate);
    EXPECT_EQ(original.fraction(t), tr.fraction(t));
  }
  EXPECT_EQ(original.end_time(), tr.end_time());
}

// Lift (step up) and drop (step down) phases that have not started yet start at the same share
// of the re-timed swing, and the path stays continuous across the re-time and the phase start.
TEST(SwingRetime, LiftAndDropPhasesScaleWithTheSwing) {
  for (const bool drop : {false, true}) {
    fw::SwingSettings s;
    s.height = 0.15;
    (drop ? s.drop_fraction : s.lift_fraction) = 0.4;
    const fd::FootPose start = foot_pose(0, 0.1, drop ? 0.2 : 0.0, 0);
    const fd::FootPose end = foot_pose(0.35, 0.1, drop ? 0.0 : 0.2, 0.1);
    fw::SwingTrajectory tr(start, end, 0.0, 1.0, s);
    const double at = 0.2;  // fraction 0.2 < 0.4
    const fw::SwingSample before = tr.sample(at);
    tr.retime(0.7, at);
    expect_same_state(before, tr.sample(at), drop ? "drop" : "lift");
    expect_derivatives(tr, at + 0.005, 0.695, 1e-2);
    expect_touchdown(tr, end, 0.7, s);
    // The phase starts where the re-scaled fraction is 0.4: 0.2 + (0.4 - 0.2) / 0.8 · 0.5.
    const double t_phase = at + (0.4 - 0.2) / 0.8 * 0.5;
    EXPECT_NEAR(tr.fraction(t_phase), 0.4, 1e-12);
    if (!drop) {
      for (double t = at; t <= t_phase; t += 0.01)
        EXPECT_LT((tr.sample(t).position.head<2>() - start.position.head<2>()).norm(), 1e-12);
      EXPECT_GT((tr.sample(t_phase + 0.05).position.head<2>() - start.position.head<2>()).norm(),
                1e-4);
    }
    // A second re-time during the phase's wait and a re-target after it keep continuity.
    const fw::SwingSample b2 = tr.sample(0.25);
    tr.retime(0.65, 0.25);
    expect_same_state(b2, tr.sample(0.25), "second re-time");
    const fw::SwingSample b3 = tr.sample(0.5);
    tr.retarget(foot_pose(0.4, 0.12, end.position.z(), 0.1), 0.5);
    expect_same_state(b3, tr.sample(0.5), "re-target");
    expect_derivatives(tr, 0.255, 0.645, 1e-2);
    EXPECT_LT((tr.sample(0.65).position - Eigen::Vector3d(0.4, 0.12, end.position.z())).norm(),
              1e-12);
  }
}

TEST(SwingRetime, FinalDescentIsNotRetimedAndAPastTimeIsRefused) {
  fw::SwingTrajectory tr(foot_pose(0, 0, 0, 0), foot_pose(0.3, 0, 0, 0), 0.0, 0.6);
  const fw::SwingTrajectory original = tr;
  tr.retime(0.5, 0.5995);  // within 1 ms of the touchdown: kept
  EXPECT_EQ(tr.end_time(), 0.6);
  EXPECT_EQ(tr.sample(0.61).position.z(), original.sample(0.61).position.z());
  EXPECT_THROW(tr.retime(0.3, 0.3), std::invalid_argument);
  EXPECT_THROW(tr.retime(0.2, 0.3), std::invalid_argument);
}

}  // namespace
