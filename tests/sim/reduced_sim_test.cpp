// Reduced-order simulator: dynamics against closed forms, CoP/CMP clipping, swing events,
// pushes and fall detection.
#include "fmpc/sim/reduced_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "fmpc/dynamics/robot.hpp"

namespace {

namespace fd = fmpc::dynamics;
namespace fs = fmpc::sim;

fd::FootstepPlan walk_plan(int steps = 4) {
  fd::GaitTiming g;
  g.swing_time = 0.7;
  g.transfer_time = 0.25;
  g.final_transfer_time = 1.0;
  return fd::straight_walking(steps, 0.3, 0.25, g);
}

fd::WalkingCommand hold(const Eigen::Vector2d& cop) {
  fd::WalkingCommand c;
  c.cop = c.cmp = cop;
  return c;
}

// Closed form of x'' = w^2 (x - r) + a with x(0) = x0, x'(0) = v0 (a constant acceleration).
Eigen::Vector2d lipm_closed_form(const Eigen::Vector2d& x0, const Eigen::Vector2d& v0,
                                 const Eigen::Vector2d& r, const Eigen::Vector2d& a, double w,
                                 double t) {
  const Eigen::Vector2d p = r - a / (w * w);  // equilibrium of the forced system
  return p + (x0 - p) * std::cosh(w * t) + v0 / w * std::sinh(w * t);
}

TEST(ReducedSim, ConstantCopMatchesTheLipmClosedForm) {
  const fd::RobotDescription robot = fd::atlas_like();
  const Eigen::Vector2d x0(0.03, -0.02);
  fs::ReducedSimulator sim(robot, walk_plan(), {}, {}, std::nullopt, x0);
  const double w = std::sqrt(fd::kGravity / robot.com_height);
  EXPECT_NEAR(sim.omega(), w, 1e-12);
  const Eigen::Vector2d cop(0.01, 0.0);
  for (int k = 0; k < 600; ++k) sim.step(hold(cop));
  ASSERT_FALSE(sim.fallen());
  const double t = sim.time();
  EXPECT_NEAR(t, 0.6, 1e-15);
  const Eigen::Vector2d x =
      lipm_closed_form(x0, Eigen::Vector2d::Zero(), cop, Eigen::Vector2d::Zero(), w, t);
  EXPECT_LT((sim.state().com.head<2>() - x).norm(), 1e-10);
  // DCM: xi(t) = r + e^{wt} (xi0 - r) (3.4), xi0 = x0 at rest.
  const Eigen::Vector2d xi = cop + std::exp(w * t) * (x0 - cop);
  EXPECT_LT((sim.dcm().head<2>() - xi).norm(), 1e-10);
  EXPECT_NEAR(sim.state().com.z(), robot.com_height, 1e-12);
}

TEST(ReducedSim, PushAddsAConstantAccelerationToTheLipm) {
  const fd::RobotDescription robot = fd::atlas_like();
  const fs::Push push = fs::Push::from_polar(150.0, 0.5, 0.1, 0.2);
  fs::ReducedSimulator sim(robot, walk_plan(), {}, {push});
  const Eigen::Vector2d x0 = sim.state().com.head<2>();
  const Eigen::Vector2d cop = x0;
  const double w = sim.omega();
  for (int k = 0; k < 100; ++k) sim.step(hold(cop));
  EXPECT_LT((sim.state().com.head<2>() - x0).norm(), 1e-14);  // at rest before the push
  for (int k = 0; k < 200; ++k) sim.step(hold(cop));
  const Eigen::Vector2d a = push.force / robot.mass;
  const Eigen::Vector2d x = lipm_closed_form(x0, Eigen::Vector2d::Zero(), cop, a, w, 0.2);
  EXPECT_LT((sim.state().com.head<2>() - x).norm(), 1e-10);
  EXPECT_NEAR(sim.push_force().norm(), 150.0, 1e-12);
}

TEST(ReducedSim, CopIsClippedToTheSupportPolygonAndTheCmpToItsExpansion) {
  const fd::RobotDescription robot = fd::atlas_like();
  fs::ReducedSimSettings st;
  st.cmp_margin = 0.06;
  fs::ReducedSimulator sim(robot, walk_plan(), st);
  // Both feet flat at yaw 0: the support polygon is the box spanned by the two soles.
  const double x_lo = robot.sole_x_min, x_hi = robot.sole_x_max;
  const double y_lo = -0.125 + robot.sole_y_min, y_hi = 0.125 + robot.sole_y_max;
  fd::WalkingCommand c;
  c.cop = Eigen::Vector2d(0.5, 0.03);  // ahead of the toes
  c.cmp = c.cop + Eigen::Vector2d(0.0, 0.4);
  sim.step(c);
  const Eigen::Vector2d cop = sim.applied_cop();
  EXPECT_NEAR(cop.x(), x_hi, 1e-12);
  EXPECT_NEAR(cop.y(), 0.03, 1e-12);
  // The CMP offset (0, 0.4) from the clipped CoP leaves the box sideways: clipped at y_hi + 0.06.
  EXPECT_NEAR(sim.applied_cmp().x(), x_hi, 1e-12);
  EXPECT_NEAR(sim.applied_cmp().y(), y_hi + 0.06, 1e-12);
  EXPECT_NEAR(sim.cmp_outside_support(), 0.06, 1e-12);
  // A corner: the nearest point of the box is the corner itself.
  c.cop = Eigen::Vector2d(-1.0, -1.0);
  c.cmp = c.cop;
  sim.step(c);
  EXPECT_NEAR(sim.applied_cop().x(), x_lo, 1e-12);
  EXPECT_NEAR(sim.applied_cop().y(), y_lo, 1e-12);
  // Inside: untouched.
  c.cop = Eigen::Vector2d(0.02, 0.05);
  c.cmp = c.cop;
  sim.step(c);
  EXPECT_EQ(sim.applied_cop(), c.cop);
  EXPECT_EQ(sim.cmp_outside_support(), 0.0);
}

TEST(ReducedSim, ProjectionOntoPolygonIsTheNearestPointOnADenseBoundarySampling) {
  const fmpc::reachability::ConvexPolygon poly = fmpc::reachability::ConvexPolygon::from_points(
      {{0.0, 0.0}, {0.3, -0.05}, {0.45, 0.2}, {0.2, 0.35}, {-0.1, 0.2}});
  const auto& v = poly.vertices();
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector2d p(std::cos(0.7 * i) * (0.2 + 0.02 * i), std::sin(1.3 * i) * 0.5 + 0.1);
    const Eigen::Vector2d q = poly.nearest_point(p);
    double best = poly.contains(p) ? 0.0 : 1e9;
    if (!poly.contains(p)) {
      for (std::size_t k = 0; k < v.size(); ++k) {
        for (int s = 0; s <= 2000; ++s) {
          const Eigen::Vector2d b = v[k] + (v[(k + 1) % v.size()] - v[k]) * (s / 2000.0);
          best = std::min(best, (p - b).norm());
        }
      }
    }
    EXPECT_NEAR((p - q).norm(), best, 1e-4) << i;
    EXPECT_TRUE(poly.contains(q, 1e-12));
  }
}

TEST(ReducedSim, SwingFootFollowsAMovingTargetAndLandsOnTime) {
  const fd::RobotDescription robot = fd::atlas_like();
  const fd::FootstepPlan plan = walk_plan();
  fs::ReducedSimulator sim(robot, plan, {});
  fd::WalkingCommand c = hold(sim.state().com.head<2>());
  c.step.active = true;
  c.step.index = 0;
  c.step.side = plan.steps[0].side;
  c.step.target.position = Eigen::Vector3d(0.3, 0.125, 0.0);
  c.step.lift_off_time = 0.25;
  c.step.touchdown_time = 0.95;
  bool saw_swing = false;
  double max_z = 0.0;
  while (sim.time() < 1.2) {
    if (sim.time() > 0.6) c.step.target.position = Eigen::Vector3d(0.36, 0.15, 0.0);  // re-targeted
    // hold the CoP between the feet (the CoM barely moves in 1.2 s)
    sim.step(c);
    const fd::WalkingObservation o = sim.observe();
    saw_swing = saw_swing || o.in_swing;
    max_z = std::max(max_z, o.left_foot.position.z());
    if (o.in_swing && o.phase_start_time < o.time) {
      EXPECT_FALSE(o.left_contact);
      // single support (after the step in which the foot lifted off, whose CoP was applied in
      // double support): the CoP stays on the right sole
      EXPECT_LE(sim.support().signed_distance(sim.applied_cop()), 1e-12);
    }
  }
  ASSERT_TRUE(saw_swing);
  ASSERT_EQ(sim.touchdowns().size(), 1u);
  const fs::Touchdown& td = sim.touchdowns()[0];
  EXPECT_NEAR(td.time, 0.95, 1e-9);
  EXPECT_NEAR(td.pose.position.x(), 0.36, 1e-9);
  EXPECT_NEAR(td.pose.position.y(), 0.15, 1e-9);
  EXPECT_NEAR(td.pose.position.z(), 0.0, 1e-12);
  EXPECT_GT(max_z, 0.5 * sim.settings().swing_height);
  EXPECT_EQ(sim.observe().steps_completed, 1u);
  EXPECT_FALSE(sim.fallen());
}

TEST(ReducedSim, LandingOutsideTheReachBoxIsAFall) {
  const fd::RobotDescription robot = fd::atlas_like();
  const fd::FootstepPlan plan = walk_plan();
  fs::ReducedSimulator sim(robot, plan, {});
  fd::WalkingCommand c = hold(sim.state().com.head<2>());
  c.step.active = true;
  c.step.index = 0;
  c.step.side = fd::Side::left;
  c.step.target.position = Eigen::Vector3d(0.0, -0.125 + 0.10, 0.0);  // 0.10 m wide < 0.15 min
  c.step.lift_off_time = 0.0;
  c.step.touchdown_time = 0.5;
  while (sim.time() < 0.6 && !sim.fallen()) sim.step(c);
  ASSERT_TRUE(sim.fallen());
  EXPECT_EQ(sim.fall_reason(), fs::FallReason::step_out_of_reach);
  EXPECT_NEAR(sim.fall_time(), 0.5, 1e-9);
}

TEST(ReducedSim, LandingOffTheTerrainIsAFall) {
  const fd::RobotDescription robot = fd::atlas_like();
  fs::ReducedSimulator sim(robot, walk_plan(), {}, {},
                           fmpc::reachability::flat_ground(-0.5, 0.2, -0.5, 0.5));
  fd::WalkingCommand c = hold(sim.state().com.head<2>());
  c.step.active = true;
  c.step.side = fd::Side::left;
  c.step.target.position = Eigen::Vector3d(0.4, 0.125, 0.0);  // beyond x = 0.2
  c.step.lift_off_time = 0.0;
  c.step.touchdown_time = 0.5;
  while (sim.time() < 0.6 && !sim.fallen()) sim.step(c);
  EXPECT_EQ(sim.fall_reason(), fs::FallReason::step_off_terrain);
}

TEST(ReducedSim, HugePushIsDetectedAsUncapturable) {
  const fd::RobotDescription robot = fd::atlas_like();
  const fs::Push push = fs::Push::from_polar(3000.0, 1.5707963267948966, 0.2, 0.1);
  fs::ReducedSimulator sim(robot, walk_plan(), {}, {push});
  const Eigen::Vector2d cop = sim.state().com.head<2>();
  while (sim.time() < 3.0 && !sim.fallen()) sim.step(hold(cop));
  ASSERT_TRUE(sim.fallen());
  EXPECT_EQ(sim.fall_reason(), fs::FallReason::not_capturable);
  EXPECT_GT(sim.fall_time(), 0.2);
  EXPECT_LT(sim.fall_time(), 0.8);
}

TEST(ReducedSim, StandingStillIsAtRest) {
  const fd::RobotDescription robot = fd::atlas_like();
  fs::ReducedSimulator sim(robot, walk_plan(1), {});
  const Eigen::Vector2d cop = sim.state().com.head<2>();
  for (int k = 0; k < 500; ++k) sim.step(hold(cop));
  sim.finish();
  EXPECT_FALSE(sim.fallen());
  // Without taking its step the DCM is still inside; a DCM pushed out of the polygon is not.
  fs::ReducedSimulator off(robot, walk_plan(1), {}, {}, std::nullopt, Eigen::Vector2d(0.0, 0.25));
  off.finish();
  EXPECT_EQ(off.fall_reason(), fs::FallReason::not_at_rest);
}

TEST(ReducedSim, RunsAreBitwiseDeterministic) {
  const fd::RobotDescription robot = fd::atlas_like();
  const auto run = [&] {
    fs::ReducedSimulator sim(robot, walk_plan(), {}, {fs::Push::from_polar(80.0, 1.0, 0.3, 0.1)},
                             std::nullopt, Eigen::Vector2d(0.01, 0.0));
    std::vector<double> out;
    for (int k = 0; k < 800; ++k) {
      fd::WalkingCommand c = hold(Eigen::Vector2d(0.02 * std::sin(0.01 * k), 0.0));
      sim.step(c);
      out.push_back(sim.state().com.x());
      out.push_back(sim.state().com_velocity.y());
    }
    return out;
  };
  const std::vector<double> a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(ReducedSim, BuildsForPlansWhoseHeightKnotsFallOnOmegaSamples) {
  // 3 steps of 0.95 s: knots at multiples of 0.05 s land within rounding of omega's 2 ms samples.
  for (int steps = 1; steps <= 8; ++steps) {
    fs::ReducedSimulator sim(fd::atlas_like(), walk_plan(steps), {});
    EXPECT_NEAR(sim.omega(), std::sqrt(fd::kGravity / 0.95), 1e-9) << steps;
  }
}

TEST(ReducedSim, RefusesBadSettings) {
  fs::ReducedSimSettings st;
  st.dt = 0.0;
  EXPECT_THROW(fs::ReducedSimulator(fd::atlas_like(), walk_plan(), st), std::invalid_argument);
  fs::Push p;
  p.duration = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
