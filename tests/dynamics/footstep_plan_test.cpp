#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "fmpc/dynamics/footstep_plan.hpp"
#include "fmpc/dynamics/robot.hpp"

namespace fd = fmpc::dynamics;

TEST(FootstepPlan, StraightWalkingAlternatesFeetAndAdvancesByTheStepLength) {
  const fd::FootstepPlan plan = fd::straight_walking(4, 0.2, 0.25);
  ASSERT_EQ(plan.steps.size(), 4u);
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const fd::Step& s = plan.steps[i];
    EXPECT_EQ(s.side, i % 2 == 0 ? fd::Side::left : fd::Side::right);
    EXPECT_NEAR(s.position.x(), 0.2 * static_cast<double>(i + 1), 1e-12);
    EXPECT_NEAR(s.position.y(), s.side == fd::Side::left ? 0.125 : -0.125, 1e-12);
    EXPECT_NEAR(s.yaw, 0.0, 1e-12);
  }
  EXPECT_NEAR(plan.duration(), 4 * (0.6 + 0.2) + 0.2, 1e-12);
}

TEST(FootstepPlan, TurningKeepsTheFeetAStepWidthApartAcrossThePath) {
  const double yaw = 0.2;
  const fd::FootstepPlan plan = fd::turning_walking(8, 0.2, 0.25, yaw);
  ASSERT_EQ(plan.steps.size(), 8u);
  for (std::size_t i = 1; i < plan.steps.size(); ++i) {
    const fd::Step& a = plan.steps[i - 1];
    const fd::Step& b = plan.steps[i];
    EXPECT_NEAR(b.yaw - a.yaw, yaw, 1e-12);
    // Across b's heading, a sits half a width on the other side of the path, whose own lateral
    // direction is turned by yaw: (w/2)(1 + cos yaw); along it, the path advanced the step length.
    const Eigen::Vector2d d = (b.position - a.position).head<2>();
    const Eigen::Vector2d lateral(-std::sin(b.yaw), std::cos(b.yaw));
    const Eigen::Vector2d forward(std::cos(b.yaw), std::sin(b.yaw));
    EXPECT_NEAR(std::abs(d.dot(lateral)), 0.125 * (1 + std::cos(yaw)), 1e-12);
    EXPECT_NEAR(d.dot(forward), 0.2 + 0.125 * std::sin(yaw) * (a.side == fd::Side::left ? -1 : 1),
                1e-12);
  }
  EXPECT_NEAR(plan.steps.back().yaw, 8 * yaw, 1e-12);
}

TEST(FootstepPlan, SteppingInPlaceLandsWhereTheFootWas) {
  const fd::FootstepPlan plan = fd::stepping_in_place(3, 0.3);
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const fd::FootPose before = plan.foot_before(plan.steps[i].side, i);
    EXPECT_NEAR((plan.steps[i].position - before.position).norm(), 0.0, 1e-12);
  }
}

TEST(FootstepPlan, StairsRiseOneStairPerStepAndSquareUpAtTheTop) {
  const fd::FootstepPlan plan = fd::stairs(3, 0.3, 0.25);
  ASSERT_EQ(plan.steps.size(), 4u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(plan.steps[k].position.z(), (k + 1) * 0.19685, 1e-12);
  EXPECT_NEAR(plan.steps[3].position.z(), 3 * 0.19685, 1e-12);
  EXPECT_NEAR(plan.steps[3].position.x(), plan.steps[2].position.x(), 1e-12);
}

TEST(FootstepPlan, CinderBlocksUseTheGivenHeights) {
  const std::vector<double> h = {0.1, 0.2, 0.15};
  const fd::FootstepPlan plan = fd::cinder_blocks(h, 0.3, 0.25);
  ASSERT_EQ(plan.steps.size(), 3u);
  for (std::size_t i = 0; i < h.size(); ++i) EXPECT_DOUBLE_EQ(plan.steps[i].position.z(), h[i]);
}

TEST(FootstepPlan, TimelineCoversThePlanWithTheRightStanceFeet) {
  const fd::FootstepPlan plan = fd::straight_walking(3, 0.2, 0.25);
  const std::vector<fd::Phase> phases = fd::timeline(plan);
  ASSERT_EQ(phases.size(), 7u);
  double t = 0.0;
  for (const fd::Phase& p : phases) {
    EXPECT_DOUBLE_EQ(p.t_begin, t);
    t = p.t_end;
  }
  EXPECT_NEAR(t, plan.duration(), 1e-12);
  // Step 1 (right) swings over the left foot that step 0 placed.
  EXPECT_EQ(phases[3].kind, fd::PhaseKind::swing);
  EXPECT_EQ(phases[3].stance_side, fd::Side::left);
  EXPECT_NEAR(phases[3].stance.position.x(), 0.2, 1e-12);
}

TEST(FootstepPlan, ValidateNamesTheBadField) {
  fd::FootstepPlan plan = fd::straight_walking(2, 0.2, 0.25);
  plan.steps[1].swing_time = 0.0;
  try {
    plan.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("steps[1].swing_time"), std::string::npos) << msg;
    EXPECT_NE(msg.find("expected"), std::string::npos) << msg;
  }
  plan.steps[1].swing_time = 0.5;
  plan.steps[0].position.x() = std::nan("");
  EXPECT_THROW(plan.validate(), std::invalid_argument);
}

TEST(RobotDescription, PresetsValidateAndCarryTheIssueNumbers) {
  const fd::RobotDescription e = fd::escher_like();
  const fd::RobotDescription a = fd::atlas_like();
  EXPECT_NO_THROW(e.validate());
  EXPECT_NO_THROW(a.validate());
  EXPECT_DOUBLE_EQ(e.mass, 77.5);
  EXPECT_DOUBLE_EQ(a.mass, 156.0);
  EXPECT_NEAR(a.sole_x_max - a.sole_x_min, a.foot_length, 0.01);
  EXPECT_TRUE(a.has_leg_geometry());
  EXPECT_FALSE(e.has_leg_geometry());
  fd::RobotDescription bad = a;
  bad.sole_x_min = 0.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}
