// The swing reference (minimum-jerk with a height bump, 5.4.2 descent), the lift-off scaling
// of 5.13, the late-touchdown weights of 5.4.2 and the toe-off criteria of 5.5.1.
#include <gtest/gtest.h>

#include <cmath>

#include "fmpc/dynamics/rigid_body.hpp"
#include "fmpc/wbc/swing_trajectory.hpp"
#include "fmpc/wbc/toe_off.hpp"
#include "wbc/wbc_test_util.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fw = fmpc::wbc;

using fw::testing::foot_pose;

TEST(SwingTrajectory, BoundaryConditionsAndDerivatives) {
  fw::SwingSettings s;
  s.height = 0.12;
  s.touchdown_velocity = 0.2;
  const fw::SwingTrajectory traj(foot_pose(0, 0.1, 0, 0), foot_pose(0.4, 0.12, 0.05, 0.3), 1.0, 1.6,
                                 s);
  const fw::SwingSample a = traj.sample(1.0);
  EXPECT_LT((a.position - Eigen::Vector3d(0, 0.1, 0)).norm(), 1e-12);
  EXPECT_LT(a.velocity.norm(), 1e-12);
  EXPECT_LT(a.acceleration.norm(), 1e-9);
  const fw::SwingSample b = traj.sample(1.6);
  EXPECT_LT((b.position - Eigen::Vector3d(0.4, 0.12, 0.05)).norm(), 1e-12);
  EXPECT_LT((b.velocity - Eigen::Vector3d(0, 0, -0.2)).norm(), 1e-12);
  EXPECT_NEAR(b.yaw, 0.3, 1e-12);
  // The apex is the bump's height above the straight path at mid-swing (up to the quintic's
  // own z there).
  const fw::SwingSample mid = traj.sample(1.3);
  fw::SwingSettings flat = s;
  flat.height = 0.0;
  const fw::SwingTrajectory base(foot_pose(0, 0.1, 0, 0), foot_pose(0.4, 0.12, 0.05, 0.3), 1.0, 1.6,
                                 flat);
  EXPECT_NEAR(mid.position.z() - base.sample(1.3).position.z(), 0.12, 1e-12);
  // Velocity and acceleration are the derivatives of the position (central differences).
  for (double t = 1.05; t < 1.6; t += 0.05) {
    const double h = 1e-5;
    const fw::SwingSample p = traj.sample(t + h), m = traj.sample(t - h), c = traj.sample(t);
    EXPECT_LT(((p.position - m.position) / (2 * h) - c.velocity).norm(), 1e-7);
    EXPECT_LT(((p.velocity - m.velocity) / (2 * h) - c.acceleration).norm(), 1e-5);
    EXPECT_NEAR((p.yaw - m.yaw) / (2 * h), c.yaw_rate, 1e-7);
  }
  // 5.4.2: past the expected touchdown the foot keeps descending at the set speed.
  const fw::SwingSample late = traj.sample(1.7);
  EXPECT_NEAR(late.position.z(), 0.05 - 0.2 * 0.1, 1e-12);
  EXPECT_NEAR(late.velocity.z(), -0.2, 1e-12);
}

TEST(SwingTrajectory, RetargetIsContinuousAndReachesTheNewFoothold) {
  fw::SwingTrajectory traj(foot_pose(0, 0, 0, 0), foot_pose(0.4, 0, 0, 0), 0.0, 0.6);
  const fw::SwingSample before = traj.sample(0.3);
  traj.retarget(foot_pose(0.5, 0.1, 0.02, 0.1), 0.3);
  const fw::SwingSample after = traj.sample(0.3);
  EXPECT_LT((after.position - before.position).norm(), 1e-12);
  EXPECT_LT((after.velocity - before.velocity).norm(), 1e-10);
  EXPECT_LT((after.acceleration - before.acceleration).norm(), 1e-8);
  EXPECT_LT((traj.sample(0.6).position - Eigen::Vector3d(0.5, 0.1, 0.02)).norm(), 1e-12);
}

// A step up: with lift_fraction the foot rises in place for that share of the swing, then
// moves horizontally; position, velocity and acceleration stay continuous at the switch and
// across a re-target before or after it, and the end conditions are those of the plain swing.
TEST(SwingTrajectory, LiftFractionHoldsTheFootHorizontallyFirst) {
  fw::SwingSettings s;
  s.height = 0.18;
  s.lift_fraction = 0.3;
  fw::SwingTrajectory traj(foot_pose(0, 0.1, 0, 0), foot_pose(0.36, 0.1, 0.2, 0.2), 1.0, 1.8, s);
  const double t_xy = 1.0 + 0.3 * 0.8;
  for (double t = 1.0; t <= t_xy; t += 0.02) {
    const fw::SwingSample a = traj.sample(t);
    EXPECT_LT((a.position.head<2>() - Eigen::Vector2d(0, 0.1)).norm(), 1e-12) << t;
    EXPECT_LT(a.velocity.head<2>().norm(), 1e-12) << t;
    EXPECT_NEAR(a.yaw, 0.0, 1e-12);
  }
  EXPECT_GT(traj.sample(t_xy).position.z(), 0.05);  // it has risen meanwhile
  auto expect_derivatives = [](const fw::SwingTrajectory& tr, double t0, double t1) {
    for (double t = t0; t < t1; t += 0.01) {
      const double h = 1e-5;
      const fw::SwingSample p = tr.sample(t + h), m = tr.sample(t - h), c = tr.sample(t);
      EXPECT_LT(((p.position - m.position) / (2 * h) - c.velocity).norm(), 1e-6) << t;
      EXPECT_LT(((p.velocity - m.velocity) / (2 * h) - c.acceleration).norm(), 1e-3) << t;
    }
  };
  expect_derivatives(traj, 1.01, 1.79);
  const fw::SwingSample end = traj.sample(1.8);
  EXPECT_LT((end.position - Eigen::Vector3d(0.36, 0.1, 0.2)).norm(), 1e-12);
  EXPECT_LT((end.velocity - Eigen::Vector3d(0, 0, -s.touchdown_velocity)).norm(), 1e-12);
  EXPECT_NEAR(end.yaw, 0.2, 1e-12);
  // Re-targets before and after the horizontal motion starts.
  for (const double at : {1.1, 1.5}) {
    fw::SwingTrajectory moved = traj;
    const fw::SwingSample before = moved.sample(at);
    moved.retarget(foot_pose(0.4, 0.15, 0.2, 0.2), at);
    const fw::SwingSample after = moved.sample(at);
    EXPECT_LT((after.position - before.position).norm(), 1e-12);
    EXPECT_LT((after.velocity - before.velocity).norm(), 1e-10);
    EXPECT_LT((after.acceleration - before.acceleration).norm(), 1e-8);
    EXPECT_LT((moved.sample(1.8).position - Eigen::Vector3d(0.4, 0.15, 0.2)).norm(), 1e-12);
    expect_derivatives(moved, at + 0.01, 1.79);
  }
}

// A step down: with drop_fraction the straight-line height stays at the start's until that
// share of the swing (the foot rises by the bump only), then descends to the target; the path
// stays smooth and ends as the plain one.
TEST(SwingTrajectory, DropFractionDelaysTheDescent) {
  fw::SwingSettings s;
  s.height = 0.1;
  s.drop_fraction = 0.5;
  fw::SwingSettings plain_settings = s;
  plain_settings.drop_fraction = 0.0;
  fw::SwingSettings no_bump = s;
  no_bump.height = 0.0;
  const fd::FootPose a = foot_pose(0, 0.1, 0.15, 0), b = foot_pose(0.4, 0.1, 0.0, 0);
  const fw::SwingTrajectory traj(a, b, 0.0, 0.8, s);
  const fw::SwingTrajectory flat(a, b, 0.0, 0.8, no_bump);
  const fw::SwingTrajectory plain(a, b, 0.0, 0.8, plain_settings);
  for (double t = 0.0; t <= 0.4; t += 0.02) {
    EXPECT_NEAR(flat.sample(t).position.z(), 0.15, 1e-12) << t;
    EXPECT_NEAR(flat.sample(t).velocity.z(), 0.0, 1e-12) << t;
    // Never lower than the plain swing while the edge is being left.
    EXPECT_GE(traj.sample(t).position.z(), plain.sample(t).position.z() - 1e-12) << t;
  }
  for (double t = 0.01; t < 0.79; t += 0.01) {
    const double h = 1e-5;
    const fw::SwingSample p = traj.sample(t + h), m = traj.sample(t - h), c = traj.sample(t);
    EXPECT_LT(((p.position - m.position) / (2 * h) - c.velocity).norm(), 1e-6) << t;
    EXPECT_LT(((p.velocity - m.velocity) / (2 * h) - c.acceleration).norm(), 1e-3) << t;
  }
  const fw::SwingSample end = traj.sample(0.8);
  EXPECT_LT((end.position - b.position).norm(), 1e-12);
  EXPECT_LT((end.velocity - Eigen::Vector3d(0, 0, -s.touchdown_velocity)).norm(), 1e-12);
  fw::SwingTrajectory moved = traj;
  const fw::SwingSample before = moved.sample(0.5);
  moved.retarget(foot_pose(0.45, 0.12, 0.0, 0), 0.5);
  const fw::SwingSample after = moved.sample(0.5);
  EXPECT_LT((after.position - before.position).norm(), 1e-12);
  EXPECT_LT((after.velocity - before.velocity).norm(), 1e-10);
  EXPECT_LT((moved.sample(0.8).position - Eigen::Vector3d(0.45, 0.12, 0.0)).norm(), 1e-12);
}

TEST(LiftOffScaling, AlphaRisesFromItsStartToOne) {
  fw::SwingSettings s;
  s.alpha_start = 0.1;
  s.alpha_ramp_fraction = 0.5;
  EXPECT_DOUBLE_EQ(fw::lift_off_alpha(0.0, s), 0.1);
  EXPECT_DOUBLE_EQ(fw::lift_off_alpha(0.25, s), 0.55);
  EXPECT_DOUBLE_EQ(fw::lift_off_alpha(0.5, s), 1.0);
  EXPECT_DOUBLE_EQ(fw::lift_off_alpha(0.9, s), 1.0);
  double prev = 0.0;
  for (double f = 0.0; f <= 1.0; f += 0.01) {
    EXPECT_GE(fw::lift_off_alpha(f, s), prev);
    prev = fw::lift_off_alpha(f, s);
  }
}

TEST(LateTouchdown, SwingWeightRisesAndPelvisWeightFalls) {
  fw::SwingSettings s;
  s.swing_weight_rate = 10.0;
  s.pelvis_weight_rate = 5.0;
  s.pelvis_weight_floor = 0.2;
  EXPECT_DOUBLE_EQ(fw::late_swing_weight_factor(-0.1, s), 1.0);
  EXPECT_DOUBLE_EQ(fw::late_swing_weight_factor(0.1, s), 2.0);
  EXPECT_DOUBLE_EQ(fw::late_pelvis_weight_factor(-0.1, s), 1.0);
  EXPECT_DOUBLE_EQ(fw::late_pelvis_weight_factor(0.1, s), 0.5);
  EXPECT_DOUBLE_EQ(fw::late_pelvis_weight_factor(1.0, s), 0.2);
}

class ToeOffTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const fd::Model m = fd::load_urdf(fw::testing::atlas_urdf());
    foot_ = fw::foot_geometry(m, fd::Side::left);
    // Trailing right foot at the origin, leading left foot 0.4 m ahead.
    in_.trailing = foot_pose(0.0, -0.11, 0.0, 0.0);
    in_.leading = foot_pose(0.4, 0.11, 0.0, 0.0);
    in_.desired_icp = Eigen::Vector2d(0.35, 0.05);
    in_.icp = Eigen::Vector2d(0.34, 0.04);
    in_.trailing_cop = Eigen::Vector2d(0.16, -0.11);
    in_.desired_cmp = Eigen::Vector2d(0.38, 0.08);
    in_.trailing_knee = 0.2;
  }
  fw::FootGeometry foot_;
  fw::ToeOffInput in_;
  fw::ToeOffSettings settings_;
};

TEST_F(ToeOffTest, AllCriteriaHoldLateInTheTransfer) {
  const fw::ToeOffCheck c = fw::toe_off_check(in_, foot_, foot_, settings_);
  EXPECT_TRUE(c.ok());
}

TEST_F(ToeOffTest, EachCriterionCanRefuse) {
  {
    fw::ToeOffInput in = in_;
    in.icp = Eigen::Vector2d(0.05, -0.11);  // still behind the toe line: outside the polygon
    const fw::ToeOffCheck c = fw::toe_off_check(in, foot_, foot_, settings_);
    EXPECT_FALSE(c.icp_in_polygon);
    EXPECT_FALSE(c.ok());
  }
  {
    fw::ToeOffInput in = in_;
    in.desired_icp = Eigen::Vector2d(0.2, -0.1);  // in the polygon, far from the foothold
    const fw::ToeOffCheck c = fw::toe_off_check(in, foot_, foot_, settings_);
    EXPECT_TRUE(c.icp_in_polygon);
    EXPECT_FALSE(c.icp_near_foothold);
  }
  {
    fw::ToeOffInput in = in_;
    in.trailing_cop = Eigen::Vector2d(0.0, -0.11);  // CoP mid-foot
    EXPECT_FALSE(fw::toe_off_check(in, foot_, foot_, settings_).cop_near_toe);
  }
  {
    fw::ToeOffInput in = in_;
    in.desired_cmp = Eigen::Vector2d(0.4, 0.4);  // far outside
    EXPECT_FALSE(fw::toe_off_check(in, foot_, foot_, settings_).cmp_near_polygon);
  }
  {
    fw::ToeOffInput in = in_;
    in.trailing_knee = 0.9;
    EXPECT_FALSE(fw::toe_off_check(in, foot_, foot_, settings_).knee_straight);
  }
}

TEST_F(ToeOffTest, ToeLinePointsAreTheFrontEdgeInTheSoleFrame) {
  std::array<Eigen::Vector2d, fw::kPointsPerFoot> offsets;
  std::array<bool, fw::kPointsPerFoot> active;
  foot_.points(fw::ContactMode::toe_off, offsets, active);
  EXPECT_TRUE(active[0] && active[1] && !active[2] && !active[3]);
  EXPECT_DOUBLE_EQ(offsets[0].x(), foot_.toe_x);
  EXPECT_DOUBLE_EQ(offsets[1].x(), foot_.toe_x);
  EXPECT_DOUBLE_EQ(offsets[0].y(), foot_.corners[0].y());
  EXPECT_DOUBLE_EQ(offsets[1].y(), foot_.corners[1].y());
  // World points follow the foot's yaw.
  const std::vector<Eigen::Vector2d> w =
      fw::support_points(foot_pose(1.0, 2.0, 0.0, M_PI / 2), foot_, fw::ContactMode::toe_off);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_LT((w[0] - Eigen::Vector2d(1.0 - foot_.corners[0].y(), 2.0 + foot_.toe_x)).norm(), 1e-12);
}

}  // namespace
